//! Correction modes: how a commanded Cartesian pose becomes the correction
//! the controller adds. RKorr: Cartesian, relative to the pose at RSI start.
//! AKorr ([`akorr`]): axis angles through the robot's inverse kinematics
//! (`mft::robot`), relative to the axes at RSI start.

pub mod akorr;

pub use akorr::AKorr;

use crate::motion::{pose_diff, Vec6};
use crate::rsi::{CorrTag, RobTelegram};

/// Why a correction cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CorrectionError {
    #[error("the controller telegram has no {0}, needed for {1:?} corrections")]
    Missing(&'static str, CorrTag),
    #[error("at RSI start the robot model's TCP is {mm:.2} mm from the controller's RIst (limit {limit} mm): check --cell (robot, base, tool) against $BASE/$TOOL")]
    ModelMismatch { mm: f64, limit: f64 },
    #[error("commanded pose out of reach of the robot (no configuration within the joint limits)")]
    Unreachable,
    #[error("commanded pose needs A{axis} to turn {deg:.2}° in one cycle, over its rated speed (configuration change or singularity)")]
    JointJump { axis: usize, deg: f64 },
    #[error("cell: {0}")]
    Cell(String),
}

/// A correction mode. `begin` captures the reference at RSI start (the
/// first telegram of a session); `correct` gives the six values for the
/// `<RKorr>` or `<AKorr>` element of each answer. Called in the RSI loop:
/// no allocation, no blocking.
pub trait Correction: Send {
    fn tag(&self) -> CorrTag;
    fn begin(&mut self, rob: &RobTelegram) -> Result<(), CorrectionError>;
    fn correct(&mut self, commanded: &Vec6) -> Result<Vec6, CorrectionError>;
}

/// Absolute Cartesian correction (`RSI_ON(#ABSOLUTE)`, POSCORR in BASE):
/// `RKorr = commanded − pose at RSI start`, X, Y, Z in mm and A, B, C in
/// degrees each wrapped to (−180°, 180°].
#[derive(Debug, Clone, Default)]
pub struct RKorr {
    start: Vec6,
}

impl Correction for RKorr {
    fn tag(&self) -> CorrTag {
        CorrTag::RKorr
    }

    fn begin(&mut self, rob: &RobTelegram) -> Result<(), CorrectionError> {
        self.start = rob.rist.ok_or(CorrectionError::Missing("RIst", CorrTag::RKorr))?;
        Ok(())
    }

    fn correct(&mut self, commanded: &Vec6) -> Result<Vec6, CorrectionError> {
        Ok(pose_diff(commanded, &self.start))
    }
}

/// Which correction mode the bridge uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CorrectionKind {
    Rkorr,
    Akorr,
}

/// The correction of a given kind; AKorr uses the robot, base and tool of
/// `cell` and the axis speeds at cycle `dt` (s).
pub fn make(
    kind: CorrectionKind,
    cell: &mft::robot::cell::Cell,
    dt: f64,
) -> Result<Box<dyn Correction>, CorrectionError> {
    match kind {
        CorrectionKind::Rkorr => Ok(Box::new(RKorr::default())),
        CorrectionKind::Akorr => Ok(Box::new(AKorr::from_cell(cell)?.with_cycle(dt))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rkorr_is_relative_to_the_session_start_and_wraps_angles() {
        let mut c = RKorr::default();
        let rob = RobTelegram { rist: Some([100.0, 0.0, 50.0, 179.0, 0.0, -179.0]), aipos: None, delay: None, ipoc: 1 };
        c.begin(&rob).unwrap();
        let k = c.correct(&[101.5, -2.0, 50.0, 181.0, 3.0, 179.0]).unwrap();
        let want = [1.5, -2.0, 0.0, 2.0, 3.0, -2.0];
        for (a, b) in k.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{k:?}");
        }
        let none = RobTelegram { rist: None, ..rob };
        assert!(c.begin(&none).is_err());
    }
}
