//! The tool's spin about its own axis (issue 14, item 3): each waypoint's
//! steady frame (`motion::link`) turned about its z by the angle the
//! [`Spin`] asks for. A free spin is chosen by dynamic programming over
//! 5° steps, one configuration S for the whole task.

use glam::{DAffine3, DMat3, DVec3};

use super::config::ConfigParams;
use super::kinematics::{wrap180, Joints, Robot};
use crate::geom::frames::{angle_about, travel_directions, Spin};
use crate::motion::{MotionParams, Portion};
use crate::path::PoseKind;

/// Grid step of a free spin, degrees.
const STEP_DEG: f64 = 5.0;
/// Spin angles tried at each pose (a whole turn in [`STEP_DEG`] steps).
const STATES: usize = 72;
/// Share of the orientation-rate limit a free spin may take.
const SPIN_SHARE: f64 = 0.25;
/// |A5| this far above the singularity margin costs nothing.
const A5_COMFORT_DEG: f64 = 20.0;
/// A joint this far from its limits costs nothing.
const LIMIT_COMFORT_DEG: f64 = 15.0;
/// A joint below this share of its rated speed costs nothing.
const RATE_COMFORT: f64 = 0.5;
/// The cost of a pose no configuration S takes at a spin angle: more than
/// any detour, so the least cost reaches the most poses.
const UNREACHABLE: f64 = 1e6;

/// The spin angle (radians, about the tool z) of every waypoint of
/// `portions` in order (a portion's first waypoint repeats the previous
/// portion's last), and the configuration S a free spin was chosen for.
pub fn spin_angles(
    portions: &[Portion],
    robot: &Robot,
    place: DAffine3,
    tool_inv: DAffine3,
    motion: &MotionParams,
    config: &ConfigParams,
) -> (Vec<f64>, Option<u8>) {
    match config.spin {
        Spin::Fixed(deg) => (vec![deg.to_radians(); count(portions)], None),
        Spin::Follow => (follow_angles(portions), None),
        Spin::Free => {
            let tcps: Vec<DAffine3> = portions
                .iter()
                .flat_map(|p| &p.waypoints)
                .map(|w| place * DAffine3 { matrix3: w.r, translation: w.p })
                .collect();
            let (angles, status) = free_angles(robot, &tcps, tool_inv, motion, config);
            (angles, Some(status))
        }
    }
}

/// Turns every waypoint of `portions` about its tool z by its angle of `angles`.
pub fn turn_waypoints(portions: &mut [Portion], angles: &[f64]) {
    let waypoints = portions.iter_mut().flat_map(|p| &mut p.waypoints);
    for (w, &a) in waypoints.zip(angles) {
        w.r *= DMat3::from_rotation_z(a);
    }
}

fn count(portions: &[Portion]) -> usize {
    portions.iter().map(|p| p.waypoints.len()).sum()
}

/// Tool x along the travel direction of the TCP on scans (Eq. 13); on a
/// link, the angle goes from the scan before to the scan after along its
/// length, the shorter way round.
fn follow_angles(portions: &[Portion]) -> Vec<f64> {
    let per: Vec<Option<Vec<f64>>> = portions
        .iter()
        .map(|p| {
            (p.kind == PoseKind::Scan).then(|| {
                let ps: Vec<DVec3> = p.waypoints.iter().map(|w| w.p).collect();
                let travel = travel_directions(&ps);
                p.waypoints.iter().zip(travel).map(|(w, t)| angle_about(w.r.z_axis, w.r.x_axis, t)).collect()
            })
        })
        .collect();
    let mut out = Vec::with_capacity(count(portions));
    for (k, p) in portions.iter().enumerate() {
        match &per[k] {
            Some(a) => out.extend(a),
            None => {
                let from = per[..k].iter().rev().flatten().next().and_then(|a| a.last().copied()).unwrap_or(0.0);
                let to = per[k + 1..].iter().flatten().next().and_then(|a| a.first().copied()).unwrap_or(from);
                let turn = wrap180((to - from).to_degrees()).to_radians();
                let length = p.length();
                let mut s = 0.0;
                for (i, w) in p.waypoints.iter().enumerate() {
                    if i > 0 {
                        s += w.p.distance(p.waypoints[i - 1].p);
                    }
                    let f = if length > 0.0 { s / length } else { 0.0 };
                    out.push(from + turn * f);
                }
            }
        }
    }
    out
}

/// A free spin: the angles, on a grid of [`STEP_DEG`], held between
/// stations and turned one step from station to station at most (stations
/// [`STEP_DEG`] / ([`SPIN_SHARE`] · `max_rot_speed`) apart in time at the
/// set speed), linear in between. For each S the least cost is found; the
/// cost of a pose grows as |A5| nears the singularity margin, a joint its
/// limit, a joint's speed its rated speed, and is [`UNREACHABLE`] where S
/// does not take it; each step of spin costs its degrees. The S of least
/// cost wins (the lower on a tie, or the forced one).
fn free_angles(
    robot: &Robot,
    tcps: &[DAffine3],
    tool_inv: DAffine3,
    motion: &MotionParams,
    config: &ConfigParams,
) -> (Vec<f64>, u8) {
    let n = tcps.len();
    if n == 0 {
        return (Vec::new(), config.status.unwrap_or(0));
    }
    let turns: Vec<DMat3> = (0..STATES).map(|k| DMat3::from_rotation_z(angle_of(k))).collect();
    let station_time = STEP_DEG / (SPIN_SHARE * motion.max_rot_speed);
    let allowed = |s: usize| config.status.is_none_or(|f| f as usize == s);
    // DP over stations: `best[s][k]` the least cost to the last station at state k.
    let mut best = [[f64::INFINITY; STATES]; 8];
    let mut seg = [[0.0f64; STATES]; 8];
    let mut prev: [[Option<Joints>; STATES]; 8] = [[None; STATES]; 8];
    let mut back: Vec<[[i8; STATES]; 8]> = Vec::new();
    let mut stations: Vec<usize> = Vec::new();
    let mut clock = 0.0;
    for i in 0..n {
        let dt = if i == 0 { 0.0 } else { tcps[i].translation.distance(tcps[i - 1].translation) / motion.speed };
        for (k, turn) in turns.iter().enumerate() {
            let tcp = DAffine3 { matrix3: tcps[i].matrix3 * *turn, translation: tcps[i].translation };
            let solutions = robot.opw.inverse(&(tcp * tool_inv));
            for s in (0..8).filter(|&s| allowed(s)) {
                // A1, A4 and A6 turn on from the track's previous pose (their
                // limits pass ±180°), as the configuration choice takes them.
                let q = solutions[s].map(|q| match prev[s][k] {
                    Some(p) => wound(q, &p),
                    None => q,
                });
                seg[s][k] += pose_cost(robot, q, prev[s][k], dt, config);
                prev[s][k] = q;
            }
        }
        clock += dt;
        let last = i + 1 == n;
        if i == 0 {
            for s in (0..8).filter(|&s| allowed(s)) {
                for k in 0..STATES {
                    // A hair of cost for turning away from the steady frame, so a tie keeps it.
                    best[s][k] = seg[s][k] + 1e-3 * wrap180(angle_of(k).to_degrees()).abs();
                }
            }
            seg = [[0.0; STATES]; 8];
            stations.push(0);
        } else if clock >= station_time || last {
            let mut step = [[0i8; STATES]; 8];
            let mut next = [[f64::INFINITY; STATES]; 8];
            let mut wound_prev = prev;
            for s in (0..8).filter(|&s| allowed(s)) {
                for b in 0..STATES {
                    for d in [0i8, -1, 1] {
                        let a = (b as isize - d as isize).rem_euclid(STATES as isize) as usize;
                        let cost = best[s][a] + d.abs() as f64 * STEP_DEG + 0.5 * (seg[s][a] + seg[s][b]);
                        if cost < next[s][b] {
                            next[s][b] = cost;
                            step[s][b] = d;
                        }
                    }
                    // The track of b goes on with the turns of its best predecessor.
                    let a = (b as isize - step[s][b] as isize).rem_euclid(STATES as isize) as usize;
                    if let (Some(qb), Some(qa)) = (prev[s][b], prev[s][a]) {
                        wound_prev[s][b] = Some(wound(qb, &qa));
                    }
                }
            }
            prev = wound_prev;
            best = next;
            back.push(step);
            seg = [[0.0; STATES]; 8];
            stations.push(i);
            clock = 0.0;
        }
    }
    // The least cost over S and the final state (lower S, then lower state, on a tie).
    let (mut s_best, mut k_best) = (0, 0);
    for s in 0..8 {
        for k in 0..STATES {
            if best[s][k] < best[s_best][k_best] {
                (s_best, k_best) = (s, k);
            }
        }
    }
    // Back from the last station: the state at each, unwrapped.
    let mut states = vec![k_best as isize; stations.len()];
    for j in (1..stations.len()).rev() {
        let d = back[j - 1][s_best][states[j].rem_euclid(STATES as isize) as usize];
        states[j - 1] = states[j] - d as isize;
    }
    let base = states[0].rem_euclid(STATES as isize) - states[0];
    let station_angle = |j: usize| angle_of_unwrapped(states[j] + base);
    // Linear in length between stations (in time at the set speed).
    let mut angles = vec![0.0; n];
    angles[0] = station_angle(0);
    for j in 1..stations.len() {
        let (i0, i1) = (stations[j - 1], stations[j]);
        let steps: Vec<f64> = (i0 + 1..=i1).map(|i| tcps[i].translation.distance(tcps[i - 1].translation)).collect();
        let total: f64 = steps.iter().sum();
        let (a0, a1) = (station_angle(j - 1), station_angle(j));
        let mut acc = 0.0;
        for (i, t) in (i0 + 1..=i1).zip(steps) {
            acc += t;
            let f = if total > 0.0 { acc / total } else { 1.0 };
            angles[i] = a0 + (a1 - a0) * f;
        }
    }
    let window = motion.speed * station_time;
    (averaged(tcps, &angles, window), s_best as u8)
}

/// `angles` (a function of the length along `tcps`, linear between
/// stations, so its rate jumps at each) averaged over `window` mm around
/// each pose (held at the ends): the rate then changes evenly over the
/// window, so the spin's angular acceleration is bounded (the rate's jump
/// over the window's time) instead of a kink the pose-to-pose stream takes
/// at once. The average stays within half a window's turn of the search's
/// angles; the reach of every pose is judged on the averaged ones.
fn averaged(tcps: &[DAffine3], angles: &[f64], window: f64) -> Vec<f64> {
    let n = angles.len();
    if n < 2 || window <= 0.0 {
        return angles.to_vec();
    }
    let mut s = vec![0.0; n];
    for i in 1..n {
        s[i] = s[i - 1] + tcps[i].translation.distance(tcps[i - 1].translation);
    }
    // The integral of the angle over the length up to each pose (trapezoids).
    let mut area = vec![0.0; n];
    for i in 1..n {
        area[i] = area[i - 1] + 0.5 * (angles[i] + angles[i - 1]) * (s[i] - s[i - 1]);
    }
    // The integral up to length x, the angle held before the first and after the last pose.
    let integral = |x: f64| -> f64 {
        if x <= s[0] {
            return angles[0] * (x - s[0]);
        }
        if x >= s[n - 1] {
            return area[n - 1] + angles[n - 1] * (x - s[n - 1]);
        }
        let j = s.partition_point(|&y| y <= x).clamp(1, n - 1);
        let (l, f) = (s[j] - s[j - 1], x - s[j - 1]);
        let at = if l > 0.0 { angles[j - 1] + (angles[j] - angles[j - 1]) * f / l } else { angles[j] };
        area[j - 1] + 0.5 * (angles[j - 1] + at) * f
    };
    (0..n).map(|i| (integral(s[i] + 0.5 * window) - integral(s[i] - 0.5 * window)) / window).collect()
}

/// Angle (radians) of grid state `k`.
fn angle_of(k: usize) -> f64 {
    angle_of_unwrapped(k as isize)
}

fn angle_of_unwrapped(k: isize) -> f64 {
    (k as f64 * STEP_DEG).to_radians()
}

/// `q` with A1, A4 and A6 taken by whole turns nearest `prev`.
fn wound(mut q: Joints, prev: &Joints) -> Joints {
    for a in [0, 3, 5] {
        q[a] = prev[a] + wrap180(q[a] - prev[a]);
    }
    q
}

/// The cost of a pose solved as `q` (none: S does not reach it), after
/// `prev` at `dt` s before.
fn pose_cost(robot: &Robot, q: Option<Joints>, prev: Option<Joints>, dt: f64, config: &ConfigParams) -> f64 {
    let Some(q) = q else { return UNREACHABLE };
    let a5 = q[4].abs();
    if a5 < config.singularity_margin || !robot.within_limits(&q) {
        return UNREACHABLE;
    }
    let square = |x: f64| x.max(0.0) * x.max(0.0);
    let mut cost = square((config.singularity_margin + A5_COMFORT_DEG - a5) / A5_COMFORT_DEG);
    for (a, (lo, hi)) in q.iter().zip(&robot.limits) {
        cost += square((LIMIT_COMFORT_DEG - (a - lo).min(hi - a)) / LIMIT_COMFORT_DEG);
    }
    if let (Some(p), true) = (prev, dt > 0.0) {
        let step: Joints = std::array::from_fn(|a| wrap180(q[a] - p[a]).abs());
        let rate = (0..6).map(|a| step[a] / dt / robot.speeds[a]).fold(0.0, f64::max);
        cost += square((rate - RATE_COMFORT) / (1.0 - RATE_COMFORT));
        // A step over the reported joint step (a jump) costs as much as a
        // detour of a whole turn.
        let largest = step.iter().fold(0.0f64, |m, &x| m.max(x));
        cost += square((largest - RATE_COMFORT * config.max_step) / (RATE_COMFORT * config.max_step)) * 360.0;
    }
    cost
}
