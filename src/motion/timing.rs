//! Time parametrisation (§4): every portion gets its speed profile (Eq. 11
//! for scans, Eq. 12 for links); then corners and tool turns cap the speed
//! (the paper limits only the tangential acceleration) and a forward and a
//! backward sweep re-time the poses so no move between poses asks for more.

use glam::{DQuat, DVec3};

use super::speed::{time_link, time_scan, Timed};
use super::{MotionParams, Portion, Waypoint};
use crate::path::PoseKind;

/// A waypoint with its time (s from the start), speed (mm/s), kind and the
/// portion it belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedWaypoint {
    pub w: Waypoint,
    pub kind: PoseKind,
    pub t: f64,
    pub v: f64,
    pub portion: usize,
}

/// The timed toolpath: waypoints once each (a portion's first waypoint is
/// the previous one's last; a scan point shared with a link belongs to the
/// scan), the paper's profile of each portion (Eqs. 11-12, before the
/// corner caps), and the cycle time (s, the last waypoint's time).
#[derive(Debug, Clone, PartialEq)]
pub struct Timing {
    pub waypoints: Vec<TimedWaypoint>,
    pub portions: Vec<Timed>,
    pub cycle_time: f64,
}

/// Times linked portions under `params.speed`, `params.accel`,
/// `params.alpha` (the paper's profiles) and the corner and orientation
/// limits `params.accel`, `params.max_rot_speed`, `params.max_rot_accel`.
pub fn time(portions: &[Portion], params: &MotionParams) -> Timing {
    let (mut waypoints, timed) = paper_timing(portions, params);
    let cycle_time = if waypoints.len() > 1 {
        let (t, v) = corner_timing(&waypoints, params);
        for (w, (t, v)) in waypoints.iter_mut().zip(t.into_iter().zip(v)) {
            w.t = t;
            w.v = v;
        }
        waypoints.last().map_or(0.0, |w| w.t)
    } else {
        timed.iter().map(|t| t.duration).sum()
    };
    Timing { waypoints, portions: timed, cycle_time }
}

/// Eqs. 11-12 alone: each waypoint at the time and speed of its arc length
/// on its portion's profile.
fn paper_timing(portions: &[Portion], params: &MotionParams) -> (Vec<TimedWaypoint>, Vec<Timed>) {
    let mut waypoints: Vec<TimedWaypoint> = Vec::new();
    let mut timed = Vec::with_capacity(portions.len());
    let mut start = 0.0;
    for (k, portion) in portions.iter().enumerate() {
        let length = portion.length();
        let t = match portion.kind {
            PoseKind::Scan => time_scan(length, params.speed, params.accel, params.alpha),
            PoseKind::Link => time_link(length, params.speed, params.accel),
        };
        let mut s = 0.0;
        for (i, w) in portion.waypoints.iter().enumerate() {
            if i > 0 {
                s += portion.waypoints[i - 1].p.distance(w.p);
            }
            if i == 0 && k > 0 {
                // The shared waypoint is kept once; a scan claims it from
                // the link before it, so the pass starts at its first point.
                if portion.kind == PoseKind::Scan {
                    if let Some(last) = waypoints.last_mut() {
                        last.portion = k;
                    }
                }
                continue;
            }
            let (dt, v) = t.at_length(s);
            let kind = if w.source.is_some() { PoseKind::Scan } else { portion.kind };
            waypoints.push(TimedWaypoint { w: *w, kind, t: start + dt, v, portion: k });
        }
        // The portion ends at rest (its profile's ψ(1) = 0, here without
        // the rounding of the arc length).
        if let Some(last) = waypoints.last_mut() {
            last.v = 0.0;
        }
        start += t.duration;
        timed.push(t);
    }
    (waypoints, timed)
}

/// The geometry between consecutive poses: TCP step (mm) and orientation
/// step (rotation vector, deg, in the part frame).
struct Steps {
    dp: Vec<DVec3>,
    dr: Vec<DVec3>,
}

impl Steps {
    fn new(w: &[TimedWaypoint]) -> Steps {
        let q: Vec<DQuat> = w.iter().map(|x| DQuat::from_mat3(&x.w.r)).collect();
        let dr = q
            .windows(2)
            .map(|p| {
                let d = p[1] * p[0].inverse();
                let d = if d.w < 0.0 { -d } else { d };
                d.to_scaled_axis() * 180.0 / std::f64::consts::PI
            })
            .collect();
        Steps { dp: w.windows(2).map(|p| p[1].w.p - p[0].w.p).collect(), dr }
    }
}

/// Speeds and times of the poses with the corner and orientation limits.
///
/// Corner cap: at pose i, where the path turns by Δθ between steps of
/// ds₁, ds₂ mm, the velocity vector changes by |Δc| = v·|u₂ − u₁| =
/// 2v·sin(Δθ/2) (u the unit step directions) within at least
/// h = min(ds₁, ds₂)/v seconds, so
///
///   v ≤ sqrt(a · min(ds₁, ds₂) / (2 sin(Δθ/2)))
///
/// bounds that change per time (the second difference of position over
/// time) by `accel`. The same with the orientation rate per mm w (deg/mm)
/// in place of u bounds the orientation acceleration by `max_rot_accel`,
/// and v ≤ ω_max · ds/|Δr| on both sides the orientation rate. Sweeps both
/// ways keep the speed change between poses within a (and within
/// α·ds/|Δr| for the orientation). The path is then checked as the bridge
/// streams it: a C1 cubic between poses with the parabola tangents
/// m_i = (h₁c₀ + h₀c₁)/(h₀ + h₁) of the chord velocities c, whose
/// acceleration on step k is (6c_k − 4m_k − 2m_{k+1})/h_k at its start and
/// (−6c_k + 2m_k + 4m_{k+1})/h_k at its end, linear between (up to 3|Δc|/h
/// on a zig-zag); where that is over a limit the caps around the step are
/// lowered by √(limit/acceleration) and the sweeps run again. Steps no cap
/// touches keep the paper's times.
fn corner_timing(w: &[TimedWaypoint], params: &MotionParams) -> (Vec<f64>, Vec<f64>) {
    let n = w.len();
    let st = Steps::new(w);
    let ds: Vec<f64> = st.dp.iter().map(|d| d.length()).collect();
    let paper_v: Vec<f64> = w.iter().map(|x| x.v).collect();
    let paper_dt: Vec<f64> = w.windows(2).map(|p| p[1].t - p[0].t).collect();
    let (a, alpha, omega) = (params.accel, params.max_rot_accel, params.max_rot_speed);
    // Tangential acceleration allowed on each step, with 1/3 kept back:
    // where the sweep starts or ends a uniform acceleration, the
    // interpolated path asks 1.5 times as much for a moment.
    let seg_accel: Vec<f64> = (0..n - 1)
        .map(|k| {
            let turn = st.dr[k].length();
            let lim = if turn > 0.0 && ds[k] > 0.0 { a.min(alpha * ds[k] / turn) } else { a };
            lim / 1.5
        })
        .collect();
    let mut cap = paper_v.clone();
    for i in 1..n - 1 {
        if cap[i] == 0.0 {
            continue; // a stop between portions stays a stop
        }
        let (d1, d2) = (ds[i - 1], ds[i]);
        if d1 <= 0.0 || d2 <= 0.0 {
            continue;
        }
        let dmin = d1.min(d2);
        let du = (st.dp[i] / d2 - st.dp[i - 1] / d1).length(); // 2 sin(Δθ/2)
        if du > 0.0 {
            cap[i] = cap[i].min((a * dmin / du).sqrt());
        }
        let dw = (st.dr[i] / d2 - st.dr[i - 1] / d1).length();
        if dw > 0.0 {
            cap[i] = cap[i].min((alpha * dmin / dw).sqrt());
        }
        for (d, r) in [(d1, st.dr[i - 1].length()), (d2, st.dr[i].length())] {
            if r > 0.0 {
                cap[i] = cap[i].min(omega * d / r);
            }
        }
    }
    // A move between two stops can only be slowed by stretching its time.
    let mut stretch = vec![1.0; n - 1];
    let mut v = sweep(&cap, &ds, &seg_accel);
    let mut t = times(&v, &paper_v, &paper_dt, &ds, &stretch);
    for _ in 0..60 {
        let over = overloaded(&t, &st, a, alpha);
        if over.is_empty() {
            break;
        }
        for (k, ratio) in over {
            let f = 0.97 * ratio.sqrt();
            for i in k.saturating_sub(1)..(k + 3).min(n) {
                cap[i] = cap[i].min(f * v[i]);
            }
            if v[k] == 0.0 && v[k + 1] == 0.0 {
                stretch[k] /= f;
            }
        }
        v = sweep(&cap, &ds, &seg_accel);
        t = times(&v, &paper_v, &paper_dt, &ds, &stretch);
    }
    (t, v)
}

/// The largest speeds under `cap` whose squares change by at most
/// 2·a_k·ds_k between poses (forward, then backward).
fn sweep(cap: &[f64], ds: &[f64], accel: &[f64]) -> Vec<f64> {
    let mut v = cap.to_vec();
    for k in 0..ds.len() {
        v[k + 1] = v[k + 1].min(reachable(v[k], accel[k], ds[k]));
    }
    for k in (0..ds.len()).rev() {
        v[k] = v[k].min(reachable(v[k + 1], accel[k], ds[k]));
    }
    v
}

/// The speed reached from `v` over `ds` at acceleration `a` (a hair more,
/// so rounding does not take a pose off the paper's profile).
fn reachable(v: f64, a: f64, ds: f64) -> f64 {
    (v * v + 2.0 * a * ds).sqrt() * (1.0 + 1e-12)
}

/// Pose times: the paper's where both ends keep their paper speed (times
/// `stretch` between two stops), else uniform acceleration between the two
/// speeds (2·ds / (v₀ + v₁)).
fn times(v: &[f64], paper_v: &[f64], paper_dt: &[f64], ds: &[f64], stretch: &[f64]) -> Vec<f64> {
    let mut t = Vec::with_capacity(v.len());
    t.push(0.0);
    for k in 0..ds.len() {
        let dt = if (v[k] == paper_v[k] && v[k + 1] == paper_v[k + 1]) || v[k] + v[k + 1] <= 0.0 {
            paper_dt[k] * stretch[k]
        } else {
            2.0 * ds[k] / (v[k] + v[k + 1])
        };
        t.push(t[k] + dt);
    }
    t
}

/// Segments whose interpolated acceleration (position or orientation)
/// exceeds its limit, with limit / acceleration.
fn overloaded(t: &[f64], st: &Steps, a: f64, alpha: f64) -> Vec<(usize, f64)> {
    let h: Vec<f64> = t.windows(2).map(|p| p[1] - p[0]).collect();
    let mut out = Vec::new();
    for (steps, limit) in [(&st.dp, a), (&st.dr, alpha)] {
        let m = tangents(&h, steps);
        for k in 0..h.len() {
            if h[k] <= 0.0 {
                continue;
            }
            let c = steps[k] / h[k];
            let peak =
                (6.0 * c - 4.0 * m[k] - 2.0 * m[k + 1]).length().max((2.0 * m[k] + 4.0 * m[k + 1] - 6.0 * c).length())
                    / h[k];
            if peak > limit * (1.0 + 1e-9) {
                out.push((k, limit / peak));
            }
        }
    }
    out
}

/// Rates at the poses as the streamer interpolates them: zero at both ends,
/// else the slope of the parabola through the pose and its neighbours.
fn tangents(h: &[f64], steps: &[DVec3]) -> Vec<DVec3> {
    let n = h.len() + 1;
    (0..n)
        .map(|i| {
            if i == 0 || i == n - 1 || h[i - 1] <= 0.0 || h[i] <= 0.0 {
                return DVec3::ZERO;
            }
            let (c0, c1) = (steps[i - 1] / h[i - 1], steps[i] / h[i]);
            (h[i] * c0 + h[i - 1] * c1) / (h[i - 1] + h[i])
        })
        .collect()
}
