//! AKorr: axis corrections. Each commanded TCP pose goes through the inverse
//! kinematics of the robot (`mft::robot`, OPW, 8 configurations); the
//! solution nearest the last joints is kept, and AKorr = joints − joints at
//! RSI start. The model is checked against the controller at RSI start.

use super::{Correction, CorrectionError};
use crate::motion::Vec6;
use crate::rsi::{CorrTag, RobTelegram};
use glam::{DAffine3, DVec3};
use mft::geom::frames::matrix_from_abc;
use mft::robot::cell::Cell;
use mft::robot::kinematics::{Joints, Robot};

/// A TCP pose X, Y, Z (mm), A, B, C (deg) as a transform.
pub fn pose_affine(p: &Vec6) -> DAffine3 {
    DAffine3::from_mat3_translation(matrix_from_abc([p[3], p[4], p[5]]), DVec3::new(p[0], p[1], p[2]))
}

/// Axis correction for `robot` carrying a tool whose TCP is `tool` in the
/// flange frame; poses are in the base frame `base` (seen from the robot's
/// root, as `$BASE`).
#[derive(Debug, Clone)]
pub struct AKorr {
    robot: Robot,
    base: DAffine3,
    base_inv: DAffine3,
    tool: DAffine3,
    tool_inv: DAffine3,
    start: Joints,
    last: Joints,
    /// Largest change of each joint accepted from one cycle to the next
    /// (deg): the rated axis speeds times the cycle, once `with_cycle` is set.
    pub max_step_deg: [f64; 6],
    /// Largest disagreement accepted at RSI start between the model's TCP
    /// (forward kinematics of AIPos) and the controller's RIst (mm).
    pub max_model_error_mm: f64,
}

impl AKorr {
    pub fn new(robot: Robot, base: &Vec6, tool: &Vec6) -> AKorr {
        let (base, tool) = (pose_affine(base), pose_affine(tool));
        AKorr {
            robot,
            base,
            base_inv: base.inverse(),
            tool,
            tool_inv: tool.inverse(),
            start: [0.0; 6],
            last: [0.0; 6],
            max_step_deg: [2.0; 6],
            max_model_error_mm: 1.0,
        }
    }

    /// Limits each joint's change per cycle `dt` (s) to its rated speed.
    pub fn with_cycle(mut self, dt: f64) -> AKorr {
        self.max_step_deg = std::array::from_fn(|i| self.robot.speeds[i] * dt);
        self
    }

    /// Checks, before a path is accepted, that it can be followed in at
    /// least one configuration: from each inverse-kinematics solution of the
    /// first pose, every cycle's pose must be reachable within the joint
    /// limits and the axis speeds. Returns the path time and the reason of
    /// the configuration that got farthest otherwise.
    pub fn check_trajectory(&self, traj: &crate::motion::Trajectory, dt: f64) -> Result<(), (f64, CorrectionError)> {
        let first = self.base * pose_affine(&traj.start()) * self.tool_inv;
        let mut best: (f64, CorrectionError) = (0.0, CorrectionError::Unreachable);
        for q0 in self.robot.opw.inverse(&first).into_iter().flatten().filter(|q| self.robot.within_limits(q)) {
            let mut c = self.clone();
            c.start = q0;
            c.last = q0;
            let mut k = 0u64;
            let failed = loop {
                let t = (k as f64 * dt).min(traj.duration());
                if let Err(e) = c.correct(&traj.sample(t)) {
                    break Some((t, e));
                }
                if t >= traj.duration() {
                    break None;
                }
                k += 1;
            };
            match failed {
                None => return Ok(()),
                Some((t, e)) if t >= best.0 => best = (t, e),
                Some(_) => {}
            }
        }
        Err(best)
    }

    /// The robot, base and tool of a cell.
    pub fn from_cell(cell: &Cell) -> Result<AKorr, CorrectionError> {
        let robot = cell.robot_model("cell").map_err(|e| CorrectionError::Cell(e.to_string()))?;
        Ok(AKorr::new(robot, &cell.base, &cell.tool))
    }

    /// The TCP of joints `q` in the base frame (forward kinematics, tool).
    pub fn tcp(&self, q: &Joints) -> DAffine3 {
        self.base_inv * self.robot.opw.forward(q) * self.tool
    }
}

/// `q` with each joint moved by whole turns to lie nearest `near`.
fn unwrap_near(mut q: Joints, near: &Joints) -> Joints {
    for (a, n) in q.iter_mut().zip(near) {
        *a += 360.0 * ((n - *a) / 360.0).round();
    }
    q
}

fn largest_change(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

impl Correction for AKorr {
    fn tag(&self) -> CorrTag {
        CorrTag::AKorr
    }

    fn begin(&mut self, rob: &RobTelegram) -> Result<(), CorrectionError> {
        let q = rob.aipos.ok_or(CorrectionError::Missing("AIPos", CorrTag::AKorr))?;
        if let Some(r) = rob.rist {
            let mm = (self.tcp(&q).translation - DVec3::new(r[0], r[1], r[2])).length();
            if mm > self.max_model_error_mm {
                return Err(CorrectionError::ModelMismatch { mm, limit: self.max_model_error_mm });
            }
        }
        self.start = q;
        self.last = q;
        Ok(())
    }

    fn correct(&mut self, commanded: &Vec6) -> Result<Vec6, CorrectionError> {
        let flange = self.base * pose_affine(commanded) * self.tool_inv;
        let last = self.last;
        let best = self
            .robot
            .opw
            .inverse(&flange)
            .into_iter()
            .flatten()
            .map(|q| unwrap_near(q, &last))
            .filter(|q| self.robot.within_limits(q))
            .min_by(|a, b| largest_change(a, &last).total_cmp(&largest_change(b, &last)))
            .ok_or(CorrectionError::Unreachable)?;
        if let Some(i) = (0..6).find(|&i| (best[i] - last[i]).abs() > self.max_step_deg[i]) {
            return Err(CorrectionError::JointJump { axis: i + 1, deg: (best[i] - last[i]).abs() });
        }
        self.last = best;
        Ok(std::array::from_fn(|i| best[i] - self.start[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mft::robot::kinematics::kr16_l6_2;

    const TOOL: Vec6 = [75.0, 0.0, 129.904, 0.0, 30.0, 0.0];
    const BASE: Vec6 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];

    fn telegram(c: &AKorr, q: Joints) -> RobTelegram {
        let t = c.tcp(&q);
        let abc = mft::geom::frames::abc_from_matrix(&t.matrix3);
        RobTelegram {
            rist: Some([t.translation.x, t.translation.y, t.translation.z, abc[0], abc[1], abc[2]]),
            aipos: Some(q),
            delay: None,
            ipoc: 1,
        }
    }

    #[test]
    fn zero_at_the_start_pose_and_round_trips_through_forward_kinematics() {
        let mut c = AKorr::new(kr16_l6_2(), &BASE, &TOOL);
        let q0 = [10.0, -80.0, 100.0, 5.0, 40.0, -20.0];
        let rob = telegram(&c, q0);
        c.begin(&rob).unwrap();
        let k = c.correct(&rob.rist.unwrap()).unwrap();
        assert!(k.iter().all(|x| x.abs() < 1e-6), "{k:?}");
        // 1 mm along X: the new joints put the TCP there.
        let mut p = rob.rist.unwrap();
        p[0] += 1.0;
        let k = c.correct(&p).unwrap();
        let q: Joints = std::array::from_fn(|i| q0[i] + k[i]);
        let tcp = c.tcp(&q).translation;
        assert!((tcp - DVec3::new(p[0], p[1], p[2])).length() < 1e-6);
    }

    #[test]
    fn refuses_a_model_that_disagrees_and_a_jump() {
        let mut c = AKorr::new(kr16_l6_2(), &BASE, &TOOL);
        let q0 = [10.0, -80.0, 100.0, 5.0, 40.0, -20.0];
        let mut rob = telegram(&c, q0);
        rob.rist.as_mut().unwrap()[2] += 5.0;
        assert!(matches!(c.begin(&rob), Err(CorrectionError::ModelMismatch { .. })));
        let rob = telegram(&c, q0);
        c.begin(&rob).unwrap();
        let mut far = rob.rist.unwrap();
        far[1] += 200.0;
        assert!(matches!(c.correct(&far), Err(CorrectionError::JointJump { .. })));
    }
}
