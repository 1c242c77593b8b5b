//! Configuration choice (§4: "selecting the most suitable kinematic
//! configuration to the execution of the whole robot task"): one status S
//! for every pose, per pose the solution of that S nearest the previous
//! joints (A1/A4/A6 may take ±360° where the limits allow), away from the
//! wrist singularity and the joint limits.

use glam::DAffine3;

use super::kinematics::{Joints, Robot};
use crate::geom::frames::Spin;

/// Configuration request, shared by the CLI and the wasm surface.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(default, deny_unknown_fields)]
pub struct ConfigParams {
    /// Smallest allowed |A5|, degrees (the wrist singularity is A5 = 0).
    pub singularity_margin: f64,
    /// A step of any axis between consecutive poses above this (degrees) is reported.
    pub max_step: f64,
    /// Force this status S (0..7) instead of choosing the best.
    pub status: Option<u8>,
    /// The tool's rotation about its axis (free: chosen to keep the wrist
    /// clear; see [`Spin`]).
    pub spin: Spin,
}

impl Default for ConfigParams {
    fn default() -> Self {
        ConfigParams { singularity_margin: 5.0, max_step: 10.0, status: None, spin: Spin::Free }
    }
}

impl ConfigParams {
    /// Checks the margin lies in [0, 90) degrees, a forced status is one of
    /// 0..7 and a fixed spin is a finite angle.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(0.0..90.0).contains(&self.singularity_margin) {
            return Err(ConfigError::BadMargin(self.singularity_margin));
        }
        if let Spin::Fixed(deg) = self.spin {
            if !deg.is_finite() {
                return Err(ConfigError::BadSpin(deg));
            }
        }
        match self.status {
            Some(s) if s > 7 => Err(ConfigError::BadStatus(s)),
            _ => Ok(()),
        }
    }
}

/// Joint values of every pose in one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    pub status: u8,
    pub joints: Vec<Joints>,
    /// Steps over `max_step` between pose `index − 1` and `index`.
    pub jumps: Vec<Jump>,
}

/// A large joint step into pose `index` on axis `axis` (0 = A1), degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jump {
    pub index: usize,
    pub axis: usize,
    pub step: f64,
}

/// Why a pose cannot be taken in a configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Obstruction {
    /// The wrist centre is out of the arm's reach; `beyond` mm too far
    /// (negative: too close).
    OutOfReach { beyond: f64 },
    /// Axis `axis` (0 = A1) needs `value` degrees, outside its limits.
    Limit { axis: usize, value: f64 },
    /// |A5| = `a5` is inside the singularity margin.
    Singular { a5: f64 },
}

/// Errors choosing a configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    #[error("no poses to solve")]
    NoPoses,
    #[error("status {0} is not a configuration (S is 0..7)")]
    BadStatus(u8),
    #[error("singularity_margin {0}° must lie in [0, 90)")]
    BadMargin(f64),
    #[error("spin fixed:{0} is not a finite angle")]
    BadSpin(f64),
    /// Pose `index` fails in every configuration; `status` is the one that
    /// got furthest and `why` what stops it there.
    #[error("pose {index} cannot be reached (best configuration S={status}: {why:?})")]
    Unreachable { index: usize, status: u8, why: Obstruction },
}

/// Largest joint steps closer than this (degrees) are a tie.
const STEP_TIE_DEG: f64 = 1e-6;

/// Solves every flange pose in one configuration: the forced one, or the
/// one reaching all poses with the smallest largest joint step (the lower
/// S on a tie).
pub fn choose(robot: &Robot, flanges: &[DAffine3], params: &ConfigParams) -> Result<Solution, ConfigError> {
    if flanges.is_empty() {
        return Err(ConfigError::NoPoses);
    }
    params.validate()?;
    let candidates: Vec<u8> = match params.status {
        Some(s) => vec![s],
        None => (0..8).collect(),
    };
    let mut best: Option<(Solution, f64)> = None;
    let mut furthest: Option<(usize, u8, Obstruction)> = None;
    for s in candidates {
        match follow(robot, flanges, s, params) {
            Ok(sol) => {
                let worst = largest_step(&sol.joints);
                // Wrist-flipped twins (S and S ^ 4) step alike to rounding:
                // a tie keeps the lower S, so every platform chooses the same.
                if best.as_ref().is_none_or(|(_, w)| worst < *w - STEP_TIE_DEG) {
                    best = Some((sol, worst));
                }
            }
            Err((index, why)) => {
                if furthest.is_none_or(|(i, _, _)| index > i) {
                    furthest = Some((index, s, why));
                }
            }
        }
    }
    match (best, furthest) {
        (Some((mut sol, _)), _) => {
            sol.jumps = jumps(&sol.joints, params.max_step);
            Ok(sol)
        }
        (None, Some((index, status, why))) => Err(ConfigError::Unreachable { index, status, why }),
        (None, None) => unreachable!("at least one configuration was tried"),
    }
}

/// Walks all poses in status `s`, each time taking the candidate nearest
/// the previous joints; the first pose starts nearest the home position.
fn follow(robot: &Robot, flanges: &[DAffine3], s: u8, params: &ConfigParams) -> Result<Solution, (usize, Obstruction)> {
    let home: Joints = [0.0, -90.0, 90.0, 0.0, 0.0, 0.0];
    let mut joints: Vec<Joints> = Vec::with_capacity(flanges.len());
    for (i, f) in flanges.iter().enumerate() {
        let Some(q) = robot.opw.inverse(f)[s as usize] else {
            return Err((i, Obstruction::OutOfReach { beyond: reach_excess(robot, f) }));
        };
        if q[4].abs() < params.singularity_margin {
            return Err((i, Obstruction::Singular { a5: q[4] }));
        }
        let prev = joints.last().copied().unwrap_or(home);
        let pick = turns(robot, &q).into_iter().min_by(|a, b| distance(a, &prev).total_cmp(&distance(b, &prev)));
        match pick {
            Some(q) => joints.push(q),
            None => {
                let axis = (0..6).find(|&k| !(robot.limits[k].0..=robot.limits[k].1).contains(&q[k])).unwrap_or(0);
                return Err((i, Obstruction::Limit { axis, value: q[axis] }));
            }
        }
    }
    Ok(Solution { status: s, joints, jumps: Vec::new() })
}

/// The variants of `q` with A1, A4, A6 shifted by ±360° that lie within
/// every limit.
fn turns(robot: &Robot, q: &Joints) -> Vec<Joints> {
    let mut out = Vec::new();
    for d1 in [0.0, -360.0, 360.0] {
        for d4 in [0.0, -360.0, 360.0] {
            for d6 in [0.0, -360.0, 360.0] {
                let mut v = *q;
                v[0] += d1;
                v[3] += d4;
                v[5] += d6;
                if robot.within_limits(&v) {
                    out.push(v);
                }
            }
        }
    }
    out
}

fn distance(a: &Joints, b: &Joints) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

fn largest_step(joints: &[Joints]) -> f64 {
    joints.windows(2).flat_map(|w| (0..6).map(move |k| (w[1][k] - w[0][k]).abs())).fold(0.0, f64::max)
}

fn jumps(joints: &[Joints], max_step: f64) -> Vec<Jump> {
    let mut out = Vec::new();
    for (i, w) in joints.windows(2).enumerate() {
        for (axis, (b, a)) in w[1].iter().zip(&w[0]).enumerate() {
            let step = (b - a).abs();
            if step > max_step {
                out.push(Jump { index: i + 1, axis, step });
            }
        }
    }
    out
}

/// How far (mm) the wrist centre of `flange` lies beyond the arm's reach
/// from A2 (negative: inside the inner limit of the folded arm).
fn reach_excess(robot: &Robot, flange: &DAffine3) -> f64 {
    let o = &robot.opw;
    let c = flange.translation - flange.matrix3.z_axis * o.c4;
    let radial = (c.x * c.x + c.y * c.y - o.b * o.b).max(0.0).sqrt();
    let d = (radial - o.a1).hypot(c.z - o.c1).min((radial + o.a1).hypot(c.z - o.c1));
    let k = o.a2.hypot(o.c3);
    if d > o.c2 + k {
        d - (o.c2 + k)
    } else {
        d - (o.c2 - k).abs()
    }
}
