//! Splits the outer boundary loop at its corners into numbered edges.
//!
//! A scan's boundary is ragged, so a corner is judged by the turn over a
//! stretch of boundary (default 1% of the loop length) on each side of a
//! vertex, not by single vertex angles: the angle between the chord arriving
//! over the stretch and the chord leaving over it. Corners are the local
//! maxima of that turn above a threshold. Edges run counter-clockwise seen
//! from the tool side; #1 starts at the corner lowest in x, then y, then z.

use super::boundary::{BoundaryLoop, Edge};
use super::Mesh;
use glam::DVec3;

/// How corners are found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CornerOptions {
    /// The stretch each side of a vertex, as a fraction of the loop length.
    pub stretch: f64,
    /// The least turn (degrees) that makes a corner.
    pub min_turn_deg: f64,
}

impl Default for CornerOptions {
    fn default() -> Self {
        CornerOptions { stretch: 0.01, min_turn_deg: 35.0 }
    }
}

/// Splits `outer` into edges at its corners.
pub fn split_into_edges(mesh: &Mesh, outer: &BoundaryLoop, options: &CornerOptions) -> Vec<Edge> {
    let points: Vec<DVec3> = outer.vertices.iter().map(|&v| mesh.positions[v as usize]).collect();
    let mut corners = find_corners(&points, options);
    let n = points.len();
    if n == 0 {
        return Vec::new();
    }
    if corners.is_empty() {
        corners.push(lowest(&points, 0..n));
    }
    let first = corners.iter().position(|&c| c == lowest(&points, corners.iter().copied())).unwrap_or(0);
    corners.rotate_left(first);
    (0..corners.len())
        .map(|j| {
            let start = corners[j];
            let end = corners[(j + 1) % corners.len()];
            let span = if end > start { end - start } else { end + n - start };
            let vertices: Vec<u32> = (0..=span).map(|i| outer.vertices[(start + i) % n]).collect();
            let half_edges: Vec<u32> = (0..span).map(|i| outer.half_edges[(start + i) % n]).collect();
            let length = (0..span).map(|i| points[(start + i) % n].distance(points[(start + i + 1) % n])).sum();
            Edge { id: j + 1, vertices, half_edges, length, start: points[start], end: points[end] }
        })
        .collect()
}

/// Indices (in loop order) of the corners of a closed polyline.
pub fn find_corners(points: &[DVec3], options: &CornerOptions) -> Vec<usize> {
    let n = points.len();
    if n < 3 {
        return Vec::new();
    }
    let arc = cumulative_length(points);
    let total = arc[n];
    let w = (options.stretch * total).max(1e-12);
    let turn: Vec<f64> = (0..n)
        .map(|i| {
            let back = point_at(points, &arc, arc[i] - w);
            let ahead = point_at(points, &arc, arc[i] + w);
            angle_deg(points[i] - back, ahead - points[i])
        })
        .collect();
    let mut candidates: Vec<usize> = (0..n).filter(|&i| turn[i] >= options.min_turn_deg).collect();
    candidates.sort_by(|&a, &b| turn[b].total_cmp(&turn[a]).then(a.cmp(&b)));
    let mut corners: Vec<usize> = Vec::new();
    for c in candidates {
        let apart = |k: &usize| {
            let d = (arc[c] - arc[*k]).abs();
            d.min(total - d) > w
        };
        if corners.iter().all(apart) {
            corners.push(c);
        }
    }
    corners.sort_unstable();
    corners
}

/// Arc length at each vertex of a closed polyline; the last entry is the total.
fn cumulative_length(points: &[DVec3]) -> Vec<f64> {
    let n = points.len();
    let mut arc = Vec::with_capacity(n + 1);
    arc.push(0.0);
    for i in 0..n {
        arc.push(arc[i] + points[i].distance(points[(i + 1) % n]));
    }
    arc
}

/// The point at arc length `s` (wrapping) along a closed polyline.
fn point_at(points: &[DVec3], arc: &[f64], s: f64) -> DVec3 {
    let n = points.len();
    let total = arc[n];
    let s = s.rem_euclid(total);
    let i = arc.partition_point(|&a| a <= s).saturating_sub(1).min(n - 1);
    let len = arc[i + 1] - arc[i];
    let t = if len > 0.0 { (s - arc[i]) / len } else { 0.0 };
    points[i].lerp(points[(i + 1) % n], t)
}

fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    let (la, lb) = (a.length(), b.length());
    if la == 0.0 || lb == 0.0 {
        return 0.0;
    }
    (a.dot(b) / (la * lb)).clamp(-1.0, 1.0).acos().to_degrees()
}

/// The index among `candidates` of the point lowest in x, then y, then z
/// (ties within a millionth of the polyline's size).
fn lowest(points: &[DVec3], candidates: impl Iterator<Item = usize>) -> usize {
    let (lo, hi) = super::bounding_box(points.iter().copied());
    let eps = 1e-6 * (hi - lo).length();
    let key = |a: f64, b: f64| if (a - b).abs() <= eps { std::cmp::Ordering::Equal } else { a.total_cmp(&b) };
    candidates
        .min_by(|&a, &b| {
            let (p, q) = (points[a], points[b]);
            key(p.x, q.x).then(key(p.y, q.y)).then(key(p.z, q.z)).then(a.cmp(&b))
        })
        .unwrap_or(0)
}

/// The edge nearest a point (by distance to its segments), or None if there are no edges.
pub fn edge_near<'a>(mesh: &Mesh, edges: &'a [Edge], point: DVec3) -> Option<&'a Edge> {
    let distance = |e: &Edge| {
        e.vertices
            .windows(2)
            .map(|w| {
                let (a, b) = (mesh.positions[w[0] as usize], mesh.positions[w[1] as usize]);
                let t = ((point - a).dot(b - a) / (b - a).length_squared().max(1e-300)).clamp(0.0, 1.0);
                point.distance(a.lerp(b, t))
            })
            .fold(f64::INFINITY, f64::min)
    };
    edges.iter().min_by(|a, b| distance(a).total_cmp(&distance(b)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed rectangle polyline w x h with points every `step`, plus noise.
    fn rectangle(w: f64, h: f64, step: f64, noise: f64) -> Vec<DVec3> {
        let mut pts = Vec::new();
        let corners =
            [DVec3::new(0.0, 0.0, 0.0), DVec3::new(w, 0.0, 0.0), DVec3::new(w, h, 0.0), DVec3::new(0.0, h, 0.0)];
        let mut k = 0u64;
        for i in 0..4 {
            let (a, b) = (corners[i], corners[(i + 1) % 4]);
            let m = (a.distance(b) / step).round() as usize;
            for j in 0..m {
                k = k.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let jitter = ((k >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * 2.0 * noise;
                let p = a.lerp(b, j as f64 / m as f64);
                let out = (b - a).cross(DVec3::Z).normalize();
                pts.push(if j == 0 { p } else { p + out * jitter });
            }
        }
        pts
    }

    #[test]
    fn a_ragged_rectangle_has_four_corners() {
        let pts = rectangle(800.0, 500.0, 5.0, 1.5);
        let corners = find_corners(&pts, &CornerOptions::default());
        let at: Vec<DVec3> = corners.iter().map(|&c| pts[c]).collect();
        assert_eq!(corners.len(), 4, "{at:?}");
        for (c, want) in at.iter().zip([(0.0, 0.0), (800.0, 0.0), (800.0, 500.0), (0.0, 500.0)]) {
            assert!(c.distance(DVec3::new(want.0, want.1, 0.0)) < 1e-9, "{c} vs {want:?}");
        }
    }

    #[test]
    fn a_circle_has_no_corner() {
        let pts: Vec<DVec3> = (0..720)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 720.0;
                DVec3::new(300.0 * a.cos(), 300.0 * a.sin(), 0.0)
            })
            .collect();
        assert!(find_corners(&pts, &CornerOptions::default()).is_empty());
    }
}
