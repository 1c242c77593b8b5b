//! The toolpath as the bridge streams it: timed poses (planner output, the
//! speed profile of paper Eqs. 11-12 already applied) interpolated in time
//! by cubic Hermite segments (C1: no speed jump at a pose, so sparse poses
//! on a ramp do not ask for spikes of acceleration), with A, B, C unwrapped,
//! and checked against the limits on the controller's cycle grid before a
//! path is accepted. The path passes through every pose at its time.

use super::{lin_norm, rot_norm, sub, Limits, Vec6};
use mft::path::Toolpath;

/// A toolpath ready to stream: times from 0, poses with continuous angles.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    t: Vec<f64>,
    q: Vec<Vec6>,
    /// Rate of change at each pose (per s): zero at the ends (at rest),
    /// else the derivative of the parabola through the pose and its two
    /// neighbours.
    m: Vec<Vec6>,
}

/// Why a toolpath cannot be streamed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    #[error("toolpath has {0} poses; at least 2 are needed")]
    TooFew(usize),
    #[error("toolpath has {n} poses; at most {max} are accepted")]
    TooMany { n: usize, max: usize },
    #[error("pose {0}: a value is not a finite number")]
    NotFinite(usize),
    #[error("pose {index}: time {t} s is not after the previous pose's {prev} s")]
    TimeOrder { index: usize, t: f64, prev: f64 },
    #[error("toolpath lasts {0:.1} s; at most {1:.0} s is accepted")]
    TooLong(f64, f64),
    #[error("at t = {t:.3} s the path needs {what} {value:.1} {unit}, over the limit {limit:.1} {unit}")]
    OverLimit { t: f64, what: &'static str, value: f64, limit: f64, unit: &'static str },
}

/// At most this many poses in one toolpath.
pub const MAX_POSES: usize = 2_000_000;
/// At most this duration (s).
pub const MAX_DURATION: f64 = 24.0 * 3600.0;

impl Trajectory {
    /// Takes the poses of a toolpath; times are shifted to start at 0 and
    /// each angle is moved by whole turns to lie within 180° of the last.
    pub fn from_toolpath(tp: &Toolpath) -> Result<Trajectory, TrajectoryError> {
        let n = tp.poses.len();
        if n < 2 {
            return Err(TrajectoryError::TooFew(n));
        }
        if n > MAX_POSES {
            return Err(TrajectoryError::TooMany { n, max: MAX_POSES });
        }
        let mut t = Vec::with_capacity(n);
        let mut q: Vec<Vec6> = Vec::with_capacity(n);
        for (i, pose) in tp.poses.iter().enumerate() {
            let raw = [pose.p[0], pose.p[1], pose.p[2], pose.abc[0], pose.abc[1], pose.abc[2]];
            if !pose.t.is_finite() || raw.iter().any(|x| !x.is_finite()) {
                return Err(TrajectoryError::NotFinite(i));
            }
            let mut p = raw;
            if let Some(prev) = q.last() {
                for k in 3..6 {
                    p[k] = prev[k] + super::wrap_deg(raw[k] - prev[k]);
                }
                let prev_t = tp.poses[i - 1].t;
                if pose.t <= prev_t {
                    return Err(TrajectoryError::TimeOrder { index: i, t: pose.t, prev: prev_t });
                }
            }
            t.push(pose.t - tp.poses[0].t);
            q.push(p);
        }
        let m = tangents(&t, &q);
        let traj = Trajectory { t, q, m };
        if traj.duration() > MAX_DURATION {
            return Err(TrajectoryError::TooLong(traj.duration(), MAX_DURATION));
        }
        Ok(traj)
    }

    /// Duration (s).
    pub fn duration(&self) -> f64 {
        *self.t.last().expect("a trajectory has at least 2 poses")
    }

    /// First pose.
    pub fn start(&self) -> Vec6 {
        self.q[0]
    }

    /// Number of poses.
    pub fn len(&self) -> usize {
        self.q.len()
    }

    /// Always false: a trajectory has at least two poses.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The pose at time `tau` (clamped to the path): cubic Hermite between
    /// the two poses around it.
    pub fn sample(&self, tau: f64) -> Vec6 {
        let tau = tau.clamp(0.0, self.duration());
        let i = self.t.partition_point(|&x| x <= tau).clamp(1, self.t.len() - 1);
        let (t0, t1) = (self.t[i - 1], self.t[i]);
        let h = t1 - t0;
        let u = (tau - t0) / h;
        let (u2, u3) = (u * u, u * u * u);
        let (h00, h10, h01, h11) = (2.0 * u3 - 3.0 * u2 + 1.0, u3 - 2.0 * u2 + u, -2.0 * u3 + 3.0 * u2, u3 - u2);
        let (a, b, ma, mb) = (&self.q[i - 1], &self.q[i], &self.m[i - 1], &self.m[i]);
        std::array::from_fn(|k| h00 * a[k] + h10 * h * ma[k] + h01 * b[k] + h11 * h * mb[k])
    }

    /// Checks that streaming this path at cycle `dt`, starting and ending at
    /// rest, keeps every step within the speed limit and every change of
    /// step within the acceleration limit.
    pub fn check_limits(&self, limits: &Limits, dt: f64) -> Result<(), TrajectoryError> {
        let slack = 1e-6;
        let mut prev = self.sample(0.0);
        let mut d_prev = [0.0; 6];
        let mut k = 0u64;
        loop {
            k += 1;
            let tau = (k as f64 * dt).min(self.duration());
            let done = tau >= self.duration();
            let next = self.sample(tau);
            let d = sub(&next, &prev);
            over_limit(limits, &d, &d_prev, dt, slack, tau)?;
            prev = next;
            d_prev = d;
            if done {
                return over_limit(limits, &[0.0; 6], &d_prev, dt, slack, tau);
            }
        }
    }
}

/// Rates at the poses: zero at both ends, else the slope of the parabola
/// through three consecutive poses (exact for quadratic motion).
fn tangents(t: &[f64], q: &[Vec6]) -> Vec<Vec6> {
    let n = q.len();
    (0..n)
        .map(|i| {
            if i == 0 || i == n - 1 {
                return [0.0; 6];
            }
            let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
            std::array::from_fn(|k| {
                let (d0, d1) = ((q[i][k] - q[i - 1][k]) / h0, (q[i + 1][k] - q[i][k]) / h1);
                (h1 * d0 + h0 * d1) / (h0 + h1)
            })
        })
        .collect()
}

fn over_limit(l: &Limits, d: &Vec6, d_prev: &Vec6, dt: f64, slack: f64, t: f64) -> Result<(), TrajectoryError> {
    let dd = sub(d, d_prev);
    let checks = [
        ("speed", lin_norm(d) / dt, l.v_lin, "mm/s"),
        ("orientation speed", rot_norm(d) / dt, l.v_rot, "deg/s"),
        ("acceleration", lin_norm(&dd) / (dt * dt), l.a_lin, "mm/s²"),
        ("orientation acceleration", rot_norm(&dd) / (dt * dt), l.a_rot, "deg/s²"),
    ];
    for (what, value, limit, unit) in checks {
        if value > limit * (1.0 + slack) {
            return Err(TrajectoryError::OverLimit { t, what, value, limit, unit });
        }
    }
    Ok(())
}

/// A straight move from `from` by `delta` with the smooth-step profile
/// `s(u) = 3u² − 2u³`: peak speed `1.5·|delta|/T`, peak acceleration
/// `6·|delta|/T²`; `T` is the shortest that keeps speeds `v_lin`, `v_rot`
/// and the accelerations of `limits` (with 25 % margin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    pub from: Vec6,
    pub delta: Vec6,
    pub duration: f64,
}

impl Line {
    pub fn new(from: Vec6, delta: Vec6, v_lin: f64, v_rot: f64, limits: &Limits, dt: f64) -> Line {
        let (dl, dr) = (lin_norm(&delta), rot_norm(&delta));
        let t = [
            1.5 * dl / v_lin,
            1.5 * dr / v_rot,
            (6.0 * dl / limits.a_lin).sqrt(),
            (6.0 * dr / limits.a_rot).sqrt(),
            dt,
        ]
        .into_iter()
        .fold(0.0, f64::max);
        Line { from, delta, duration: 1.25 * t }
    }

    pub fn sample(&self, tau: f64) -> Vec6 {
        if self.duration <= 0.0 {
            return std::array::from_fn(|k| self.from[k] + self.delta[k]);
        }
        let u = (tau / self.duration).clamp(0.0, 1.0);
        let s = u * u * (3.0 - 2.0 * u);
        std::array::from_fn(|k| self.from[k] + self.delta[k] * s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mft::path::{Pose, PoseKind};

    fn pose(t: f64, x: f64, a: f64) -> Pose {
        Pose { p: [x, 0.0, 0.0], abc: [a, 0.0, 180.0], t, v: 0.0, kind: PoseKind::Scan }
    }

    #[test]
    fn passes_every_pose_and_unwraps_angles() {
        let tp = Toolpath { poses: vec![pose(1.0, 0.0, 170.0), pose(2.0, 10.0, -170.0), pose(3.0, 10.0, -150.0)] };
        let tr = Trajectory::from_toolpath(&tp).unwrap();
        assert_eq!(tr.duration(), 2.0);
        let q = tr.sample(1.0);
        assert!((q[0] - 10.0).abs() < 1e-12);
        assert!((q[3] - 190.0).abs() < 1e-12, "A crosses ±180 the short way: {}", q[3]);
        assert!((tr.sample(2.0)[3] - 210.0).abs() < 1e-12);
        assert_eq!(tr.sample(-1.0), tr.start());
    }

    #[test]
    fn reproduces_quadratic_motion_and_has_no_speed_jump_at_a_pose() {
        // x = 3 t², sampled unevenly: the parabola tangents make the
        // interpolation exact inside (the ends are at rest by design).
        let times = [0.0, 0.3, 0.45, 1.0, 1.2, 2.0];
        let poses = times.iter().map(|&t| pose(t, 3.0 * t * t, 0.0)).collect();
        let tr = Trajectory::from_toolpath(&Toolpath { poses }).unwrap();
        for t in [0.35, 0.5, 0.8, 1.1] {
            assert!((tr.sample(t)[0] - 3.0 * t * t).abs() < 1e-9, "t {t}");
        }
        let e = 1e-7;
        for t in [0.45, 1.0, 1.2] {
            let left = (tr.sample(t)[0] - tr.sample(t - e)[0]) / e;
            let right = (tr.sample(t + e)[0] - tr.sample(t)[0]) / e;
            assert!((left - right).abs() < 1e-4, "speed continuous at {t}: {left} vs {right}");
        }
    }

    #[test]
    fn refuses_bad_toolpaths() {
        let one = Toolpath { poses: vec![pose(0.0, 0.0, 0.0)] };
        assert_eq!(Trajectory::from_toolpath(&one), Err(TrajectoryError::TooFew(1)));
        let back = Toolpath { poses: vec![pose(0.0, 0.0, 0.0), pose(0.0, 1.0, 0.0)] };
        assert!(matches!(Trajectory::from_toolpath(&back), Err(TrajectoryError::TimeOrder { index: 1, .. })));
        let nan = Toolpath { poses: vec![pose(0.0, 0.0, 0.0), pose(1.0, f64::NAN, 0.0)] };
        assert_eq!(Trajectory::from_toolpath(&nan), Err(TrajectoryError::NotFinite(1)));
    }

    #[test]
    fn limit_check_finds_a_jump_and_passes_a_smooth_move() {
        let limits = Limits::default();
        let dt = 0.004;
        // 10 mm in 4 ms from rest: far over every limit.
        let jump = Toolpath { poses: vec![pose(0.0, 0.0, 0.0), pose(0.004, 10.0, 0.0), pose(1.0, 10.0, 0.0)] };
        let err = Trajectory::from_toolpath(&jump).unwrap().check_limits(&limits, dt).unwrap_err();
        assert!(matches!(err, TrajectoryError::OverLimit { what: "speed", .. }), "{err}");
        // The same 10 mm as a smooth line sampled every 2 ms keeps the limits.
        let line = Line::new([0.0; 6], [10.0, 0.0, 0.0, 0.0, 0.0, 0.0], 100.0, 30.0, &limits, dt);
        let n = (line.duration / 0.002).ceil() as usize;
        let poses = (0..=n)
            .map(|i| {
                let t = line.duration * i as f64 / n as f64;
                pose(t, line.sample(t)[0], 0.0)
            })
            .collect();
        let tr = Trajectory::from_toolpath(&Toolpath { poses }).unwrap();
        tr.check_limits(&limits, dt).unwrap();
        assert!((tr.sample(tr.duration())[0] - 10.0).abs() < 1e-12);
    }
}
