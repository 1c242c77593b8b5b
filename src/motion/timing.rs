//! Time parametrisation (§4): every portion gets its speed profile (Eq. 11
//! for scans, Eq. 12 for links); then the corners, rounded within the
//! blending distance as the controller's approximate positioning (KRL
//! `C_DIS`) rounds them, and the tool's turns cap the speed (the paper
//! limits only the tangential acceleration), and a forward and a backward
//! sweep re-time the poses so no move between poses asks for more.

use glam::{DQuat, DVec3};

use super::speed::{time_scan, Timed};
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

/// Times linked portions under `params.speed`, `params.alpha` and
/// [`ALONG`]·`params.accel` (the paper's profiles), and the limits of the
/// path blended within `params.blend`: `params.accel` on the velocity
/// vector, `params.max_rot_speed` and `params.max_rot_accel` on the tool's
/// orientation.
pub fn time(portions: &[Portion], params: &MotionParams) -> Timing {
    let (mut waypoints, timed) = paper_timing(portions, params);
    let cycle_time = if waypoints.len() > 1 {
        let (t, v) = blend_timing(&waypoints, params);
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
        // Eq. 11 for every portion long enough to reach the speed, the
        // Eq. 12 bump for the others (§4: "not long enough to allow
        // reaching of the regime speed").
        let t = time_scan(length, params.speed, ALONG * params.accel, params.alpha);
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
        // The portion ends at rest at the end of its profile (ψ(1) = 0,
        // here without the rounding of the arc length, which the flat end
        // of the profile would turn into microseconds).
        if let Some(last) = waypoints.last_mut() {
            last.v = 0.0;
            last.t = start + t.duration;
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

/// Speeds and times of the poses on the blended path.
///
/// The controller rounds every corner it passes without stopping: the
/// travel direction turns evenly over the path within `d = params.blend`
/// before and after the pose (so a corner's turn Δθ bends the path by
/// Δθ / 2d per mm, and corners closer than 2d add up), and so does the
/// tool's rate of turn per mm w (deg/mm). On each step the largest of those
/// blended curvatures κ (1/mm) and ρ (deg/mm²) within reach caps the speed
/// at both of its poses,
///
///   v ≤ √(0.6·a / κ),  v ≤ √(0.5·α / ρ),  v ≤ ω / |w|,
///
/// with a = `accel`, α = `max_rot_accel`, ω = `max_rot_speed`; a sweep
/// each way then keeps the change of speed along the path within 0.8·a
/// (and within 0.5·α/|w|). So the velocity vector's change is within
/// √(0.8² + 0.6²)·a = a, and the orientation's within α. At a sharp
/// corner (over [`SHARP`]) the speed is also capped for the stream through
/// the poses unrounded, as the bridge interpolates them: the velocity
/// turns by v·|Δu| within the shorter step ds (at least [`PASS_STEP`]), so
/// v ≤ √(a·ds / (2|Δu|)). Every corner is also capped as taken pose to
/// pose over the mean step ds̄ of its two (v ≤ √(a·ds̄ / |Δu|),
/// v ≤ √(0.5·α·ds̄ / |Δw|)), so a stream that does not round keeps the
/// limits too. Steps no cap touches keep the paper's times.
fn blend_timing(w: &[TimedWaypoint], params: &MotionParams) -> (Vec<f64>, Vec<f64>) {
    let n = w.len();
    let st = Steps::new(w);
    let ds: Vec<f64> = st.dp.iter().map(|d| d.length()).collect();
    let paper_v: Vec<f64> = w.iter().map(|x| x.v).collect();
    let paper_dt: Vec<f64> = w.windows(2).map(|p| p[1].t - p[0].t).collect();
    let (a, alpha, omega, d) = (params.accel, params.max_rot_accel, params.max_rot_speed, params.blend);
    let mut s = vec![0.0; n];
    for k in 0..n - 1 {
        s[k + 1] = s[k] + ds[k];
    }
    let rate: Vec<DVec3> = st.dr.iter().zip(&ds).map(|(r, &l)| if l > 0.0 { *r / l } else { DVec3::ZERO }).collect();
    // The corners: the turn of the travel direction (rad) and the change of
    // the turn rate (deg/mm) at each pose passed without a stop.
    let (mut turn, mut twist) = (vec![0.0; n], vec![0.0; n]);
    let mut dir: Option<DVec3> = None;
    for i in 0..n - 1 {
        let here = (ds[i] > 0.0).then(|| st.dp[i] / ds[i]);
        if i > 0 && paper_v[i] > 0.0 {
            if let (Some(u0), Some(u1)) = (dir, here) {
                turn[i] = u0.angle_between(u1);
            }
            twist[i] = (rate[i] - rate[i - 1]).length();
        }
        dir = here.or(dir);
    }
    let running_sum = |x: &[f64]| {
        let mut out = vec![0.0; x.len() + 1];
        for (i, v) in x.iter().enumerate() {
            out[i + 1] = out[i] + v;
        }
        out
    };
    let (turn_sum, twist_sum) = (running_sum(&turn), running_sum(&twist));
    // The stops at or before each pose, and at or after it.
    let is_stop = |i: usize| i == 0 || i == n - 1 || paper_v[i] == 0.0;
    let mut stop = vec![0; n];
    for i in 1..n {
        stop[i] = if is_stop(i) { i } else { stop[i - 1] };
    }
    let mut stop_after = vec![n - 1; n];
    for i in (0..n - 1).rev() {
        stop_after[i] = if is_stop(i) { i } else { stop_after[i + 1] };
    }
    let mut cap = paper_v.clone();
    for i in 1..n - 1 {
        // At a sharp corner the stream through the poses (the bridge's,
        // which passes through every pose unrounded) turns the velocity
        // within the shorter step, and its interpolation asks up to twice
        // that change per step time.
        if turn[i] > SHARP {
            let du = 2.0 * (0.5 * turn[i]).sin();
            let dmin = ds[i - 1].min(ds[i]).max(PASS_STEP);
            cap[i] = cap[i].min((a * dmin / (2.0 * du)).sqrt());
        }
        // Every corner, sharp or not, taken pose to pose: the velocity
        // turns by v·|Δu| and the tool's rate of turn changes by v²·Δw
        // over the mean step: within a (on a scan at speed nothing else
        // asks for acceleration) and within the share of α the blends have.
        // The caps hold at the corner's pose and its two neighbours, whose
        // speeds time the two steps.
        let mean = 0.5 * (ds[i - 1] + ds[i]);
        let du = 2.0 * (0.5 * turn[i]).sin();
        let mut c = f64::INFINITY;
        if mean > 0.0 && du > 0.0 {
            c = c.min((a * mean / du).sqrt());
        }
        if mean > 0.0 && twist[i] > 0.0 {
            c = c.min((0.5 * alpha * mean / twist[i]).sqrt());
        }
        for v in &mut cap[i - 1..=i + 1] {
            *v = v.min(c);
        }
    }
    let mut seg_accel = vec![ALONG * a; n - 1];
    for k in 0..n - 1 {
        // The poses whose blends reach into this step, up to the stops
        // around it.
        let (first, last) = (stop[k], stop_after[k + 1]);
        let lo = s.partition_point(|&x| x < s[k] - d).max(first);
        let hi = s.partition_point(|&x| x <= s[k + 1] + d).min(last + 1);
        let kappa = window_peak(&s, &turn_sum, (lo, hi), (s[k], s[k + 1]), d);
        let rho = window_peak(&s, &twist_sum, (lo, hi), (s[k], s[k + 1]), d);
        let steps = lo.saturating_sub(1).max(first)..hi.min(last);
        let w_max = rate[steps].iter().map(|r| r.length()).fold(0.0, f64::max);
        let mut c = f64::INFINITY;
        if kappa > 0.0 {
            c = c.min((ACROSS * a / kappa).sqrt());
        }
        if rho > 0.0 {
            c = c.min((0.5 * alpha / rho).sqrt());
        }
        if w_max > 0.0 {
            c = c.min(omega / w_max);
            seg_accel[k] = seg_accel[k].min(0.5 * alpha / w_max);
        }
        cap[k] = cap[k].min(c);
        cap[k + 1] = cap[k + 1].min(c);
    }
    let v = sweep(&cap, &ds, &seg_accel);
    let t = times(&v, &paper_v, &paper_dt, &ds);
    (t, v)
}

/// Share of `accel` the speed changes along the path may use; the rest,
/// [`ACROSS`], is left for the turns of the blends (0.8² + 0.6² = 1).
pub const ALONG: f64 = 0.8;
/// Share of `accel` the blends' turns may use across the path.
pub const ACROSS: f64 = 0.6;
/// Corners turning more than this (rad, 1°) are sharp: the speed there is
/// also capped for the stream through the poses.
const SHARP: f64 = 1.0 * std::f64::consts::PI / 180.0;
/// Steps shorter than this (mm) count as this long at a sharp corner.
const PASS_STEP: f64 = 1.0;

/// The largest blended curvature over the path from `from` to `to`: the
/// sum of the corners (sizes summed in `prefix`, `prefix[i]` over the poses
/// before i) at arc lengths `s[lo..hi]` within `d` of a point, over 2d.
/// The sum changes only where a corner enters or leaves, so the ends and
/// the points d from a corner are the candidates.
fn window_peak(s: &[f64], prefix: &[f64], (lo, hi): (usize, usize), (from, to): (f64, f64), d: f64) -> f64 {
    if prefix[hi] == prefix[lo] {
        return 0.0;
    }
    let reach = d * (1.0 + 1e-12);
    let index = |x: f64, inclusive: bool| {
        let i = if inclusive { s.partition_point(|&y| y <= x) } else { s.partition_point(|&y| y < x) };
        i.clamp(lo, hi)
    };
    let sum = |x: f64| prefix[index(x + reach, true)] - prefix[index(x - reach, false)];
    // Corners whose window edge c − d or c + d falls inside [from, to].
    let near = |a: f64, b: f64| s[index(a, false)..index(b, true)].iter().copied();
    let edges = near(from + d, to + d).map(|c| c - d).chain(near(from - d, to - d).map(|c| c + d));
    [from, to].into_iter().chain(edges.map(|x| x.clamp(from, to))).map(sum).fold(0.0, f64::max) / (2.0 * d)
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

/// Pose times: the paper's where both ends keep their paper speed, else
/// uniform acceleration between the two speeds (2·ds / (v₀ + v₁)), but
/// never sooner than the paper's on a step from or to a stop.
fn times(v: &[f64], paper_v: &[f64], paper_dt: &[f64], ds: &[f64]) -> Vec<f64> {
    let mut t = Vec::with_capacity(v.len());
    t.push(0.0);
    for k in 0..ds.len() {
        let dt = if (v[k] == paper_v[k] && v[k + 1] == paper_v[k + 1]) || v[k] + v[k + 1] <= 0.0 {
            paper_dt[k]
        } else if v[k] == 0.0 || v[k + 1] == 0.0 {
            // Leaving or reaching a stop: never sooner than the paper's
            // ramp, so the portion starts and ends as Eqs. 11-12 do.
            paper_dt[k].max(2.0 * ds[k] / (v[k] + v[k + 1]))
        } else {
            2.0 * ds[k] / (v[k] + v[k + 1])
        };
        t.push(t[k] + dt);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_corner_bends_the_path_by_its_turn_over_twice_the_blend_and_close_ones_add_up() {
        // Poses at 0, 10, 13, 20 mm; corners of 0.1 and 0.2 rad at 10 and 13.
        let s = [0.0, 10.0, 13.0, 20.0];
        let prefix = [0.0, 0.0, 0.1, 0.3, 0.3];
        let d = 2.0;
        let peak = |from: f64, to: f64| window_peak(&s, &prefix, (0, 4), (from, to), d);
        assert!((peak(0.0, 7.0) - 0.0).abs() < 1e-15, "no corner within 2 mm");
        assert!((peak(0.0, 10.0) - 0.1 / 4.0).abs() < 1e-15);
        // From 11 to 12 mm both corners are within 2 mm: their turns add.
        assert!((peak(10.0, 13.0) - 0.3 / 4.0).abs() < 1e-15);
        assert!((peak(16.0, 20.0) - 0.0).abs() < 1e-15);
        // Corners outside the poses given (the stops around) are not seen.
        assert!((window_peak(&s, &prefix, (2, 4), (10.0, 13.0), d) - 0.2 / 4.0).abs() < 1e-15);
    }
}
