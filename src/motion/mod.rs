//! From passes to a timed toolpath (paper §4): tool frames at standoff,
//! passes linked into one path ([`link`]), speed profiles ([`speed`]) and
//! time parametrisation ([`timing`]).

pub mod link;
pub mod smooth;
pub mod speed;
pub mod timing;

use glam::{DMat3, DVec3};

use crate::path::PoseKind;

/// The motion request, shared by the CLI and the wasm surface.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(default, deny_unknown_fields)]
pub struct MotionParams {
    /// Tool centre point distance from the surface along the normal, mm.
    pub standoff: f64,
    /// Regime scan speed, mm/s.
    pub speed: f64,
    /// TCP acceleration limit (of the velocity vector: along the path and
    /// across it at corners), mm/s².
    pub accel: f64,
    /// Tool orientation rate limit, deg/s.
    pub max_rot_speed: f64,
    /// Tool orientation acceleration limit, deg/s².
    pub max_rot_accel: f64,
    /// Blending distance, mm: the controller rounds each corner of the TCP
    /// polyline within this distance of it (KRL's approximate positioning,
    /// `C_DIS`; the `.src` sets `$APO.CDIS` to it), and the timing limits
    /// the speed by the curvature of that rounding ([`timing`]).
    pub blend: f64,
    /// Smallest ramp fraction α of Eq. 11 (the acceleration limit may ask more).
    pub alpha: f64,
    /// Lift along the normals for links that would cut the part or cross a hole, mm.
    pub retract: f64,
    /// Link poses are spaced at most this far apart, mm.
    pub link_spacing: f64,
    /// Pass order.
    pub order: Order,
    /// Tool axes averaged along each scan over this many mm (0: the normals
    /// of the path, as planned: `params.normals`). See [`smooth`].
    pub smooth_normals: f64,
}

impl Default for MotionParams {
    fn default() -> Self {
        MotionParams {
            standoff: 35.0,
            speed: 100.0,
            accel: 500.0,
            max_rot_speed: 60.0,
            max_rot_accel: 240.0,
            blend: 5.0,
            alpha: 0.05,
            retract: 50.0,
            link_spacing: 20.0,
            order: Order::Snake,
            smooth_normals: 0.0,
        }
    }
}

/// In which direction successive passes are travelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "lowercase")]
pub enum Order {
    /// Every other pass reversed (boustrophedon).
    Snake,
    /// Every pass in its own direction, linked back across the part.
    Same,
}

/// Where a scan waypoint came from: pass index (position in `Path::passes`),
/// segment and point within the segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Source {
    pub pass: usize,
    pub segment: usize,
    pub point: usize,
}

/// A tool pose: TCP position (mm) and tool rotation (columns x, y, z; z
/// toward the surface), in the part frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    pub p: DVec3,
    pub r: DMat3,
    pub source: Option<Source>,
}

/// A continuous portion: a scan (one segment of a pass) or a link. Each
/// portion starts where the previous one ends (the shared waypoint is
/// repeated).
#[derive(Debug, Clone, PartialEq)]
pub struct Portion {
    pub kind: PoseKind,
    pub waypoints: Vec<Waypoint>,
}

impl Portion {
    /// Arc length of the TCP polyline, mm.
    pub fn length(&self) -> f64 {
        self.waypoints.windows(2).map(|w| w[0].p.distance(w[1].p)).sum()
    }
}

/// Errors turning passes into motion.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MotionError {
    #[error("the path has no points")]
    EmptyPath,
    #[error("parameter {name} = {value}: {what}")]
    BadParameter { name: &'static str, value: f64, what: &'static str },
    #[error("pass {pass} point {point}: normal is not a unit vector")]
    BadNormal { pass: usize, point: usize },
    #[error("link from pass {from} to pass {to} cuts the part even lifted by {lift} mm; raise --retract")]
    LinkBlocked { from: usize, to: usize, lift: f64 },
}

impl MotionParams {
    /// Checks every number is finite and in range.
    pub fn validate(&self) -> Result<(), MotionError> {
        let check = |name, value: f64, ok: bool, what| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(MotionError::BadParameter { name, value, what })
            }
        };
        check("standoff", self.standoff, self.standoff >= 0.0, "must be a distance ≥ 0 mm")?;
        check("speed", self.speed, self.speed > 0.0, "must be > 0 mm/s")?;
        check("accel", self.accel, self.accel > 0.0, "must be > 0 mm/s²")?;
        check("max_rot_speed", self.max_rot_speed, self.max_rot_speed > 0.0, "must be > 0 deg/s")?;
        check("max_rot_accel", self.max_rot_accel, self.max_rot_accel > 0.0, "must be > 0 deg/s²")?;
        check("blend", self.blend, self.blend > 0.0, "must be a distance > 0 mm")?;
        check("alpha", self.alpha, self.alpha > 0.0 && self.alpha <= 0.5, "must lie in (0, 0.5]")?;
        check("retract", self.retract, self.retract > 0.0, "must be > 0 mm")?;
        check("link_spacing", self.link_spacing, self.link_spacing > 0.0, "must be > 0 mm")?;
        check("smooth_normals", self.smooth_normals, self.smooth_normals >= 0.0, "must be a length ≥ 0 mm")
    }
}
