//! The reach of every pose of a robot program (issue 14, item 4): `ok`,
//! near the wrist singularity, near a joint limit, or unreachable, with
//! the margin left, so a front end can show where a task is marginal.

use serde::Serialize;

use super::kinematics::{Joints, Robot};
use crate::motion::Source;

/// Degrees above the singularity margin, or from a joint limit, within
/// which a pose is reported near them.
pub const NEAR_DEG: f64 = 10.0;

/// How well a pose is reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "snake_case")]
pub enum ReachStatus {
    /// Clear of the singularity margin and the joint limits by [`NEAR_DEG`].
    Ok,
    /// |A5| less than [`NEAR_DEG`] above the singularity margin.
    NearSingularity,
    /// A joint less than [`NEAR_DEG`] from a limit.
    NearLimit,
    /// Out of the arm's reach, inside the singularity margin or beyond a limit.
    Unreachable,
}

impl ReachStatus {
    /// The status as a number (0 ok, 1 near singularity, 2 near limit, 3 unreachable).
    pub fn code(self) -> u32 {
        self as u32
    }
}

/// The reach of one pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseReach {
    pub status: ReachStatus,
    /// Degrees left before the pose stops being reachable: |A5| above the
    /// singularity margin or a joint from its nearest limit, whichever is
    /// less (negative: that far inside or beyond). `None` when the wrist
    /// centre is out of the arm's reach.
    pub margin: Option<f64>,
    /// The axis (1 = A1) the margin is of; `None` out of reach.
    pub axis: Option<u8>,
}

/// The reach of the pose with joints `q` (`None`: out of the arm's reach)
/// under the singularity margin `singularity_margin` (degrees).
pub fn pose_reach(robot: &Robot, q: Option<&Joints>, singularity_margin: f64) -> PoseReach {
    let Some(q) = q else {
        return PoseReach { status: ReachStatus::Unreachable, margin: None, axis: None };
    };
    let a5 = q[4].abs() - singularity_margin;
    let (limit, limit_axis) = q
        .iter()
        .zip(&robot.limits)
        .enumerate()
        .map(|(k, (a, (lo, hi)))| ((a - lo).min(hi - a), k as u8 + 1))
        .fold((f64::INFINITY, 0), |m, d| if d.0 < m.0 { d } else { m });
    let (margin, axis) = if a5 <= limit { (a5, 5) } else { (limit, limit_axis) };
    let status = if margin < 0.0 {
        ReachStatus::Unreachable
    } else if a5 < NEAR_DEG {
        ReachStatus::NearSingularity
    } else if limit < NEAR_DEG {
        ReachStatus::NearLimit
    } else {
        ReachStatus::Ok
    };
    PoseReach { status, margin: Some(margin), axis: Some(axis) }
}

/// Counts of each status and the least margin over the poses.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct ReachSummary {
    pub ok: usize,
    pub near_singularity: usize,
    pub near_limit: usize,
    pub unreachable: usize,
    /// The least margin (degrees) of a pose in reach of the arm.
    pub least_margin: Option<f64>,
}

impl ReachSummary {
    /// The summary of `poses`.
    pub fn of(poses: &[PoseReach]) -> ReachSummary {
        let mut s = ReachSummary::default();
        for p in poses {
            match p.status {
                ReachStatus::Ok => s.ok += 1,
                ReachStatus::NearSingularity => s.near_singularity += 1,
                ReachStatus::NearLimit => s.near_limit += 1,
                ReachStatus::Unreachable => s.unreachable += 1,
            }
            if let Some(m) = p.margin {
                s.least_margin = Some(s.least_margin.map_or(m, |l: f64| l.min(m)));
            }
        }
        s
    }
}

/// The reach of every pose of a task in configuration `status`, with the
/// pass point each scans (`None` on links).
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    pub status: u8,
    pub poses: Vec<PoseReach>,
    pub sources: Vec<Option<Source>>,
}

impl Reach {
    /// The counts and least margin.
    pub fn summary(&self) -> ReachSummary {
        ReachSummary::of(&self.poses)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::kinematics::kr16_l6_2;

    #[test]
    fn the_binding_margin_names_its_axis() {
        let r = kr16_l6_2();
        let p = pose_reach(&r, Some(&[0.0, -90.0, 90.0, 0.0, 40.0, 0.0]), 5.0);
        assert_eq!(p, PoseReach { status: ReachStatus::Ok, margin: Some(35.0), axis: Some(5) });
        let p = pose_reach(&r, Some(&[0.0, -90.0, 90.0, 0.0, 12.0, 0.0]), 5.0);
        assert_eq!((p.status, p.margin, p.axis), (ReachStatus::NearSingularity, Some(7.0), Some(5)));
        let p = pose_reach(&r, Some(&[180.0, -90.0, 90.0, 0.0, 40.0, 0.0]), 5.0);
        assert_eq!((p.status, p.margin, p.axis), (ReachStatus::NearLimit, Some(5.0), Some(1)));
        let p = pose_reach(&r, Some(&[0.0, -90.0, 90.0, 0.0, 3.0, 0.0]), 5.0);
        assert_eq!((p.status, p.margin, p.axis), (ReachStatus::Unreachable, Some(-2.0), Some(5)));
        let p = pose_reach(&r, None, 5.0);
        assert_eq!((p.status, p.margin), (ReachStatus::Unreachable, None));
        let s = ReachSummary::of(&[p, pose_reach(&r, Some(&[0.0, -90.0, 90.0, 0.0, 12.0, 0.0]), 5.0)]);
        assert_eq!((s.unreachable, s.near_singularity, s.ok, s.least_margin), (1, 1, 0, Some(7.0)));
    }
}
