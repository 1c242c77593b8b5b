//! Linking (§4): the passes become one sequence of portions, scans joined by
//! connecting moves. Passes go in snake order by default; a link that would
//! cut through the part, or crosses a hole between segments of one pass, is
//! lifted by `retract` along the normals (doubling up to 8× if needed).

use glam::{DMat3, DQuat, DVec3};

use super::smooth::smooth_normals;
use super::{MotionError, MotionParams, Order, Portion, Source, Waypoint};
use crate::geom::frames::{tool_rotations, Twist};
use crate::geom::triangle::line_crosses_triangle;
use crate::mesh::Mesh;
use crate::path::{Path, PoseKind};

/// Scan portions at standoff joined by link portions, in travel order.
/// `mesh` (the part, in the path's frame) is what links must not cut; with
/// `None`, the path's own points and normals stand in for the surface.
pub fn link(path: &Path, mesh: Option<&Mesh>, params: &MotionParams) -> Result<Vec<Portion>, MotionError> {
    params.validate()?;
    let scans = scan_portions(path, params)?;
    if scans.is_empty() {
        return Err(MotionError::EmptyPath);
    }
    let obstacle = match mesh {
        Some(m) => Obstacle::Mesh(m),
        None => Obstacle::Points {
            pts: path.points().map(|q| (q.p, q.n)).collect(),
            reach: (2.0 * params.standoff).clamp(20.0, 100.0),
        },
    };
    let clearance = 0.5 * params.standoff;
    let mut out = Vec::with_capacity(2 * scans.len());
    let mut prev: Option<(Portion, usize)> = None;
    for (scan, pass) in scans {
        if let Some((last, last_pass)) = &prev {
            let a = *last.waypoints.last().expect("scan portions are not empty");
            let b = scan.waypoints[0];
            let force = *last_pass == pass; // a hole lies between segments of one pass
            let from = path.passes[*last_pass].index;
            let to = path.passes[pass].index;
            out.push(connect(&a, &b, force, &obstacle, clearance, params).ok_or(MotionError::LinkBlocked {
                from,
                to,
                lift: 8.0 * params.retract,
            })?);
        }
        out.push(scan.clone());
        prev = Some((scan, pass));
    }
    Ok(out)
}

/// A point of a segment: its index, position and normal.
type RunPoint = (usize, DVec3, DVec3);

/// One scan portion per non-empty segment, in travel order, with the pass
/// position it belongs to.
fn scan_portions(path: &Path, params: &MotionParams) -> Result<Vec<(Portion, usize)>, MotionError> {
    let mut out = Vec::new();
    let mut seed: Option<DVec3> = None;
    let mut travelled = 0usize;
    for (k, pass) in path.passes.iter().enumerate() {
        let mut segments: Vec<(usize, Vec<RunPoint>)> = pass
            .segments
            .iter()
            .enumerate()
            .filter(|(_, s)| !s.points.is_empty())
            .map(|(j, s)| (j, s.points.iter().enumerate().map(|(i, q)| (i, q.p, q.n)).collect()))
            .collect();
        if segments.is_empty() {
            continue;
        }
        for (_, pts) in &segments {
            for &(i, p, n) in pts {
                if !p.is_finite() || !n.is_finite() || (n.length() - 1.0).abs() > 1e-6 {
                    return Err(MotionError::BadNormal { pass: pass.index, point: i });
                }
            }
        }
        if params.order == Order::Snake && travelled % 2 == 1 {
            segments.reverse();
            segments.iter_mut().for_each(|(_, pts)| pts.reverse());
        }
        travelled += 1;
        for (j, pts) in segments {
            let ps: Vec<DVec3> = pts.iter().map(|q| q.1).collect();
            let ns = smooth_normals(&ps, &pts.iter().map(|q| q.2).collect::<Vec<_>>(), params.smooth_normals);
            // The steady frame; the robot program turns it about the tool axis
            // as its spin asks (`robot::spin`).
            let rs = tool_rotations(&ps, &ns, Twist::Minimal, seed);
            seed = rs.last().map(|r| r.x_axis);
            let waypoints = pts
                .iter()
                .zip(rs)
                .zip(&ns)
                .map(|((&(i, p, _), r), &n)| Waypoint {
                    p: p + n * params.standoff,
                    r,
                    source: Some(Source { pass: k, segment: j, point: i }),
                })
                .collect();
            out.push((Portion { kind: PoseKind::Scan, waypoints }, k));
        }
    }
    Ok(out)
}

/// The link from `a` to `b`: straight if that is clear (and not `force`d
/// up), else lifted by 1, 2, 4, 8 × retract. `None` if all cut.
fn connect(
    a: &Waypoint,
    b: &Waypoint,
    force: bool,
    obstacle: &Obstacle,
    clearance: f64,
    params: &MotionParams,
) -> Option<Portion> {
    let (na, nb) = (-a.r.z_axis, -b.r.z_axis);
    let lifts = [0.0, 1.0, 2.0, 4.0, 8.0].map(|k| k * params.retract);
    for &h in lifts.iter().skip(force as usize) {
        let corners = if h == 0.0 { vec![a.p, b.p] } else { vec![a.p, a.p + na * h, b.p + nb * h, b.p] };
        let clear = corners.windows(2).all(|w| {
            let down = toward_surface(w[0], w[1], a.p, b.p, na, nb);
            !obstacle.cuts(w[0] - down * clearance, w[1] - down * clearance)
        });
        if clear {
            return Some(Portion { kind: PoseKind::Link, waypoints: sample(a, b, &corners, params.link_spacing) });
        }
    }
    None
}

/// The surface normal to shift a chord by: at `a` for the lift, at `b` for
/// the descent, their mean across.
fn toward_surface(p: DVec3, q: DVec3, a: DVec3, b: DVec3, na: DVec3, nb: DVec3) -> DVec3 {
    if p == a && q != b {
        na
    } else if q == b && p != a {
        nb
    } else {
        (na + nb).try_normalize().unwrap_or(na)
    }
}

/// Waypoints along the link polyline, at most `spacing` apart; the
/// orientation is held on the lift and descent and slerped across.
fn sample(a: &Waypoint, b: &Waypoint, corners: &[DVec3], spacing: f64) -> Vec<Waypoint> {
    let (qa, qb) = (DQuat::from_mat3(&a.r), DQuat::from_mat3(&b.r));
    let lifted = corners.len() == 4;
    let mut out = vec![*a];
    for (c, w) in corners.windows(2).enumerate() {
        let steps = ((w[0].distance(w[1]) / spacing).ceil() as usize).max(1);
        for i in 1..=steps {
            let f = i as f64 / steps as f64;
            let u = if !lifted { f } else { [0.0, f, 1.0][c] };
            let r = if u == 0.0 {
                a.r
            } else if u == 1.0 {
                b.r
            } else {
                DMat3::from_quat(qa.slerp(qb, u))
            };
            out.push(Waypoint { p: w[0].lerp(w[1], f), r, source: None });
        }
    }
    out.pop();
    out.push(*b);
    out
}

/// What a link must not cut: the mesh, or (without one) the path's points
/// with their normals as local tangent planes.
enum Obstacle<'a> {
    Mesh(&'a Mesh),
    /// Points with normals; a sample below the tangent plane of a point
    /// within `reach` counts as inside the part.
    Points {
        pts: Vec<(DVec3, DVec3)>,
        reach: f64,
    },
}

impl Obstacle<'_> {
    /// Whether the segment `p`–`q` passes through the surface.
    fn cuts(&self, p: DVec3, q: DVec3) -> bool {
        match self {
            Obstacle::Mesh(m) => (0..m.face_count()).any(|f| segment_hits_triangle(p, q, m.corners(f))),
            Obstacle::Points { pts, reach } => {
                let len = p.distance(q);
                let steps = (len / 2.0).ceil().max(1.0) as usize;
                (0..=steps).any(|i| {
                    let s = p.lerp(q, i as f64 / steps as f64);
                    pts.iter().any(|&(c, n)| s.distance_squared(c) < reach * reach && (s - c).dot(n) < 0.0)
                })
            }
        }
    }
}

/// Segment–triangle intersection (Möller–Trumbore), ends excluded.
pub fn segment_hits_triangle(p: DVec3, q: DVec3, [a, b, c]: [DVec3; 3]) -> bool {
    let lo = a.min(b).min(c);
    let hi = a.max(b).max(c);
    if p.max(q).cmplt(lo).any() || p.min(q).cmpgt(hi).any() {
        return false;
    }
    line_crosses_triangle(p, q - p, [a, b, c], 1e-14).is_some_and(|t| t > 1e-9 && t < 1.0 - 1e-9)
}
