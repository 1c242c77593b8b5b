//! Speed and acceleration limits and the per-cycle step limiter: whatever
//! the path, a stop or a bug asks for, no commanded step exceeds `v·dt` and
//! no change of step exceeds `a·dt²` (position and orientation separately).

use super::{lin_norm, rot_norm, Vec6};
use serde::{Deserialize, Serialize};

/// Motion limits of the streamed pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// TCP speed limit (mm/s).
    pub v_lin: f64,
    /// TCP acceleration limit (mm/s²).
    pub a_lin: f64,
    /// Orientation speed limit on (A, B, C) (deg/s).
    pub v_rot: f64,
    /// Orientation acceleration limit on (A, B, C) (deg/s²).
    pub a_rot: f64,
}

impl Default for Limits {
    /// 250 mm/s is KUKA's T1 (manual reduced speed) limit.
    fn default() -> Self {
        Limits { v_lin: 250.0, a_lin: 1000.0, v_rot: 90.0, a_rot: 360.0 }
    }
}

/// A limit that is not positive and finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("limit {name} must be a positive number, got {value}")]
pub struct LimitsError {
    pub name: &'static str,
    pub value: f64,
}

impl Limits {
    pub fn validate(&self) -> Result<(), LimitsError> {
        for (name, value) in [
            ("max-speed", self.v_lin),
            ("max-acc", self.a_lin),
            ("max-rot-speed", self.v_rot),
            ("max-rot-acc", self.a_rot),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(LimitsError { name, value });
            }
        }
        Ok(())
    }

    /// Whether a step `d` after the previous step `d_prev` keeps the limits
    /// at cycle time `dt`, with relative slack `slack` (0 for exact).
    pub fn step_ok(&self, d: &Vec6, d_prev: &Vec6, dt: f64, slack: f64) -> bool {
        let s = 1.0 + slack;
        let dd = super::sub(d, d_prev);
        lin_norm(d) <= self.v_lin * dt * s
            && rot_norm(d) <= self.v_rot * dt * s
            && lin_norm(&dd) <= self.a_lin * dt * dt * s
            && rot_norm(&dd) <= self.a_rot * dt * dt * s
    }

    /// The step nearest to `wanted` that keeps the limits after `d_prev`
    /// (which must itself be within the speed limit): first the change of
    /// step is clamped to `a·dt²`, then the step to `v·dt`. Both clamps are
    /// projections onto balls that contain `d_prev`, so the second keeps the
    /// first.
    pub fn limit_step(&self, wanted: &Vec6, d_prev: &Vec6, dt: f64) -> Vec6 {
        let mut d = *wanted;
        for (o, a, v) in [(0, self.a_lin, self.v_lin), (3, self.a_rot, self.v_rot)] {
            let dd: [f64; 3] = std::array::from_fn(|k| d[o + k] - d_prev[o + k]);
            let n = (dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2]).sqrt();
            let max_dd = a * dt * dt;
            if n > max_dd {
                for k in 0..3 {
                    d[o + k] = d_prev[o + k] + dd[k] * max_dd / n;
                }
            }
            let n = (d[o] * d[o] + d[o + 1] * d[o + 1] + d[o + 2] * d[o + 2]).sqrt();
            let max_d = v * dt;
            if n > max_d {
                for k in 0..3 {
                    d[o + k] *= max_d / n;
                }
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limited_steps_keep_both_limits() {
        let l = Limits::default();
        let dt = 0.004;
        let cases: [(Vec6, Vec6); 4] = [
            ([100.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0; 6]),
            ([-5.0, 3.0, 1.0, 40.0, -2.0, 0.0], [0.9, 0.1, 0.0, 0.3, 0.0, 0.1]),
            ([0.0; 6], [0.99, 0.0, 0.0, 0.0, 0.0, 0.359]),
            ([0.001, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0; 6]),
        ];
        for (wanted, prev) in cases {
            let d = l.limit_step(&wanted, &prev, dt);
            assert!(l.step_ok(&d, &prev, dt, 1e-12), "{d:?} after {prev:?}");
        }
        // A step within the limits passes unchanged.
        let small = [0.001, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(l.limit_step(&small, &[0.0; 6], dt), small);
    }

    #[test]
    fn rejects_non_positive_limits() {
        let l = Limits { a_lin: 0.0, ..Limits::default() };
        assert_eq!(l.validate().unwrap_err().name, "max-acc");
        assert!(Limits::default().validate().is_ok());
    }
}
