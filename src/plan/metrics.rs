//! Quality metrics for a planned raster: distance to the mesh, spacing
//! between neighbouring passes, surface coverage and chord departure. They
//! check the paper's aims (§3): every point on the mesh, passes at the set
//! distance `d` apart, and 100 % coverage of the surface (Fig. 8c).

mod grid;

use glam::DVec3;

use crate::mesh::query::MeshBvh;
use crate::mesh::Mesh;
use crate::path::{Pass, PassKind};
use grid::Grid;

/// The point of triangle `abc` closest to `p` (kept under this name for
/// the metrics' callers; the one implementation is in `geom`).
pub use crate::geom::closest_on_triangle as closest_point_on_triangle;

/// Parameter `t` in [0, 1] of the point of segment `a`→`b` closest to `p`.
pub fn closest_parameter_on_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 <= 0.0 {
        return 0.0;
    }
    ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
}

/// Distance from `p` to the mesh surface, by testing every triangle.
/// For many queries build a [`MeshIndex`] once instead.
pub fn point_to_mesh_distance(mesh: &Mesh, p: DVec3) -> f64 {
    (0..mesh.face_count())
        .map(|f| {
            let [a, b, c] = mesh.corners(f);
            closest_point_on_triangle(p, a, b, c).distance(p)
        })
        .fold(f64::INFINITY, f64::min)
}

/// A mesh with the tree of its triangles ([`MeshBvh`]), for distances to
/// the surface.
#[derive(Debug, Clone)]
pub struct MeshIndex<'a> {
    mesh: &'a Mesh,
    tree: MeshBvh,
}

impl<'a> MeshIndex<'a> {
    /// Builds the tree of triangle boxes.
    pub fn new(mesh: &'a Mesh) -> MeshIndex<'a> {
        MeshIndex { mesh, tree: MeshBvh::new(mesh) }
    }

    /// The mesh this index was built on.
    pub fn mesh(&self) -> &'a Mesh {
        self.mesh
    }

    /// The point of the mesh closest to `p`, its triangle and its distance
    /// ([`MeshBvh::closest_point`]). An empty mesh answers `(p, usize::MAX, ∞)`.
    pub fn closest_point(&self, p: DVec3) -> (DVec3, usize, f64) {
        match self.tree.closest_point(self.mesh, p) {
            Some(c) => (c.point, c.face, c.distance),
            None => (p, usize::MAX, f64::INFINITY),
        }
    }

    /// Distance from `p` to the mesh surface.
    pub fn distance(&self, p: DVec3) -> f64 {
        self.closest_point(p).2
    }

    /// How far the straight segment `a`→`b` leaves the mesh: the largest
    /// distance to the surface over samples at most a quarter of the mean
    /// edge length apart (at least 16), refined around the worst sample.
    pub fn max_departure(&self, a: DVec3, b: DVec3) -> f64 {
        let spacing = 0.25 * mean_edge_length(self.mesh);
        let n = ((a.distance(b) / spacing.max(1e-12)).ceil() as usize).clamp(16, 100_000);
        let at = |t: f64| self.distance(a.lerp(b, t));
        let (mut best_t, mut best) = (0.0, at(0.0));
        for i in 1..=n {
            let t = i as f64 / n as f64;
            let d = at(t);
            if d > best {
                (best_t, best) = (t, d);
            }
        }
        // Golden-section refinement on the two sample intervals around the worst sample.
        let h = 1.0 / n as f64;
        let refined = golden_max(&at, (best_t - h).max(0.0), (best_t + h).min(1.0), 40);
        best.max(refined)
    }
}

/// Largest value of `f` found by golden-section search on `[lo, hi]`.
fn golden_max(f: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, iterations: usize) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    let mut best = f1.max(f2);
    for _ in 0..iterations {
        if f1 > f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
        best = best.max(f1).max(f2);
    }
    best
}

/// How far the straight segment `a`→`b` leaves the mesh (see
/// [`MeshIndex::max_departure`]); builds an index for this one query.
pub fn max_departure(mesh: &Mesh, a: DVec3, b: DVec3) -> f64 {
    MeshIndex::new(mesh).max_departure(a, b)
}

/// Mean length of the triangle edges (each interior edge counted twice).
pub fn mean_edge_length(mesh: &Mesh) -> f64 {
    if mesh.face_count() == 0 {
        return 0.0;
    }
    let total: f64 = (0..mesh.face_count())
        .map(|f| {
            let [a, b, c] = mesh.corners(f);
            a.distance(b) + b.distance(c) + c.distance(a)
        })
        .sum();
    total / (3 * mesh.face_count()) as f64
}

/// The straight pieces of some passes: consecutive points of each segment
/// (a one-point segment is a piece of zero length).
#[derive(Debug, Clone)]
struct Pieces {
    ends: Vec<(DVec3, DVec3)>,
    /// Whether the piece's start / end is the first / last point of its segment.
    open_start: Vec<bool>,
    open_end: Vec<bool>,
    grid: Grid,
}

impl Pieces {
    fn new<'p>(passes: impl Iterator<Item = &'p Pass>, cell: f64) -> Pieces {
        let (mut ends, mut open_start, mut open_end) = (Vec::new(), Vec::new(), Vec::new());
        for segment in passes.flat_map(|p| p.segments.iter()) {
            let pts = &segment.points;
            match pts.len() {
                0 => {}
                1 => {
                    ends.push((pts[0].p, pts[0].p));
                    open_start.push(true);
                    open_end.push(true);
                }
                n => {
                    for i in 0..n - 1 {
                        ends.push((pts[i].p, pts[i + 1].p));
                        open_start.push(i == 0);
                        open_end.push(i + 2 == n);
                    }
                }
            }
        }
        let boxes: Vec<_> = ends.iter().map(|(a, b)| (a.min(*b), a.max(*b))).collect();
        let grid = Grid::build(&boxes, cell, 4 * boxes.len() + 4096);
        Pieces { ends, open_start, open_end, grid }
    }

    fn distance(&self, i: usize, p: DVec3) -> f64 {
        let (a, b) = self.ends[i];
        a.lerp(b, closest_parameter_on_segment(p, a, b)).distance(p)
    }

    /// The nearest piece within `max_dist` and its distance.
    fn nearest(&self, p: DVec3, max_dist: f64) -> Option<(usize, f64)> {
        self.grid.nearest(p, max_dist, |i| self.distance(i, p))
    }

    /// Whether the point of piece `i` closest to `p` is an end of its segment.
    fn closest_is_segment_end(&self, i: usize, p: DVec3) -> bool {
        let (a, b) = self.ends[i];
        let t = closest_parameter_on_segment(p, a, b);
        (t <= 0.0 && self.open_start[i]) || (t >= 1.0 && self.open_end[i])
    }
}

/// One spacing sample: a point of pass `pass` and its distance to pass `pass - 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpacingSample {
    /// Index in the slice of passes of the pass the point belongs to.
    pub pass: usize,
    pub point: DVec3,
    /// Distance to the previous pass's polyline, mm.
    pub distance: f64,
    /// `distance - step`, mm.
    pub error: f64,
}

/// Spacing between neighbouring passes against the target step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpacingStats {
    /// Number of points measured.
    pub count: usize,
    /// Largest |distance − step|, mm.
    pub max_abs_error: f64,
    /// Mean of distance − step (signed), mm.
    pub mean_error: f64,
    /// Mean of |distance − step|, mm.
    pub mean_abs_error: f64,
    /// The point with the largest |error|.
    pub worst: Option<SpacingSample>,
}

/// Measures, for every point of pass k+1, the 3D distance to the polyline
/// of pass k and its error against `step`. Points whose closest location on
/// pass k is the first or last point of one of its segments (no
/// perpendicular foot, e.g. beyond its end or at a hole) are skipped.
/// A raster's fill and closing passes are left out: each regular pass is
/// measured against the regular pass before it.
pub fn spacing_samples(passes: &[Pass], step: f64) -> Vec<SpacingSample> {
    let regular: Vec<usize> =
        (0..passes.len()).filter(|&k| passes[k].kind.is_none_or(|kind| kind == PassKind::Regular)).collect();
    let mut samples = Vec::new();
    for w in regular.windows(2) {
        let k = w[1];
        let previous = Pieces::new(std::iter::once(&passes[w[0]]), step.abs().max(1e-6));
        for q in passes[k].segments.iter().flat_map(|s| s.points.iter()) {
            let Some((i, d)) = previous.nearest(q.p, f64::INFINITY) else {
                continue;
            };
            if previous.closest_is_segment_end(i, q.p) {
                continue;
            }
            samples.push(SpacingSample { pass: k, point: q.p, distance: d, error: d - step });
        }
    }
    samples
}

/// Statistics of [`spacing_samples`].
///
/// ```
/// use glam::DVec3;
/// use mft::path::{Pass, PathPoint, Segment};
/// use mft::plan::metrics::spacing_errors;
/// // Two straight passes 30 mm apart, the second bent 5 mm further at x = 50.
/// let pass = |y: &dyn Fn(f64) -> f64| {
///     let points = (0..=10)
///         .map(|i| PathPoint { p: DVec3::new(10.0 * i as f64, y(10.0 * i as f64), 0.0), n: DVec3::Z, face: 0 })
///         .collect();
///     Pass { kind: None, index: 0, segments: vec![Segment { points }] }
/// };
/// let passes = [pass(&|_| 0.0), pass(&|x| if x == 50.0 { 35.0 } else { 30.0 })];
/// let stats = spacing_errors(&passes, 30.0);
/// assert_eq!(stats.count, 9); // the two end points have no perpendicular foot
/// assert!((stats.max_abs_error - 5.0).abs() < 1e-12);
/// assert_eq!(stats.worst.unwrap().point, DVec3::new(50.0, 35.0, 0.0));
/// ```
pub fn spacing_errors(passes: &[Pass], step: f64) -> SpacingStats {
    spacing_stats(&spacing_samples(passes, step))
}

/// Count, max |error|, mean error, mean |error| and worst sample of some samples.
pub fn spacing_stats(samples: &[SpacingSample]) -> SpacingStats {
    let mut stats = SpacingStats { count: samples.len(), ..SpacingStats::default() };
    if samples.is_empty() {
        return stats;
    }
    let n = samples.len() as f64;
    stats.mean_error = samples.iter().map(|s| s.error).sum::<f64>() / n;
    stats.mean_abs_error = samples.iter().map(|s| s.error.abs()).sum::<f64>() / n;
    let worst = samples.iter().max_by(|a, b| a.error.abs().total_cmp(&b.error.abs())).copied();
    stats.max_abs_error = worst.map_or(0.0, |w| w.error.abs());
    stats.worst = worst;
    stats
}

/// Fraction of the mesh's area within `radius` (3D distance) of some pass.
///
/// Each triangle is split into n² equal sub-triangles, n chosen so their
/// edges are at most `radius / 4`; a sub-triangle counts as covered when
/// its centroid is within `radius` of a pass polyline. Returns 0 for a mesh
/// of zero area or a radius that is not positive.
pub fn coverage(mesh: &Mesh, passes: &[Pass], radius: f64) -> f64 {
    let total = mesh.area();
    if radius.is_nan() || radius <= 0.0 || total <= 0.0 {
        return 0.0;
    }
    let pieces = Pieces::new(passes.iter(), radius);
    if pieces.ends.is_empty() {
        return 0.0;
    }
    let spacing = radius / 4.0;
    let covered: f64 = (0..mesh.face_count())
        .map(|f| {
            let [a, b, c] = mesh.corners(f);
            let longest = a.distance(b).max(b.distance(c)).max(c.distance(a));
            let n = ((longest / spacing).ceil() as usize).clamp(1, 4096);
            let weight = mesh.face_area(f) / (n * n) as f64;
            let hits = sub_triangle_centroids(a, b, c, n).filter(|p| pieces.nearest(*p, radius).is_some()).count();
            weight * hits as f64
        })
        .sum();
    covered / total
}

/// Centroids of the n² sub-triangles of a regular split of `abc`.
fn sub_triangle_centroids(a: DVec3, b: DVec3, c: DVec3, n: usize) -> impl Iterator<Item = DVec3> {
    let (u, v) = ((b - a) / n as f64, (c - a) / n as f64);
    (0..n).flat_map(move |i| {
        (0..n - i).flat_map(move |j| {
            let base = a + u * i as f64 + v * j as f64;
            let up = base + (u + v) / 3.0;
            let down = (i + j + 1 < n).then_some(base + (u + v) * (2.0 / 3.0));
            std::iter::once(up).chain(down)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::{PathPoint, Segment};
    use std::f64::consts::PI;

    /// A flat grid mesh z = 0 over [0, w] x [0, h] with `nx` x `ny` cells.
    fn plane(w: f64, h: f64, nx: usize, ny: usize) -> Mesh {
        Mesh::from_grid(nx, ny, |u, v| DVec3::new(u * w, v * h, 0.0))
    }

    /// Cylinder radius `r` about y: (r sin θ, y, r cos θ), |θ| ≤ `half`, 0 ≤ y ≤ `len`.
    fn cylinder(r: f64, half: f64, len: f64, nx: usize, ny: usize) -> Mesh {
        Mesh::from_grid(nx, ny, |u, v| {
            let t = -half + 2.0 * half * u;
            DVec3::new(r * t.sin(), v * len, r * t.cos())
        })
    }

    fn pass(index: usize, pts: impl IntoIterator<Item = DVec3>) -> Pass {
        let points = pts.into_iter().map(|p| PathPoint { p, n: DVec3::Z, face: 0 }).collect();
        Pass { kind: None, index, segments: vec![Segment { points }] }
    }

    /// Lines y = c on the plane, from x = 0 to x = w, points `dx` apart.
    fn lines(ys: &[f64], w: f64, dx: f64) -> Vec<Pass> {
        let n = (w / dx).round() as usize;
        ys.iter().enumerate().map(|(k, &y)| pass(k, (0..=n).map(|i| DVec3::new(i as f64 * dx, y, 0.0)))).collect()
    }

    #[test]
    fn closest_point_on_triangle_regions() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let inside = closest_point_on_triangle(DVec3::new(0.2, 0.2, 3.0), a, b, c);
        assert!(inside.distance(DVec3::new(0.2, 0.2, 0.0)) < 1e-15);
        assert_eq!(closest_point_on_triangle(DVec3::new(-1.0, -1.0, 0.0), a, b, c), a);
        assert_eq!(closest_point_on_triangle(DVec3::new(0.5, -2.0, 1.0), a, b, c), DVec3::new(0.5, 0.0, 0.0));
        let hyp = closest_point_on_triangle(DVec3::new(1.0, 1.0, 0.0), a, b, c);
        assert!(hyp.distance(DVec3::new(0.5, 0.5, 0.0)) < 1e-15);
    }

    #[test]
    fn index_agrees_with_brute_force_on_cylinder() {
        let mesh = cylinder(400.0, PI / 3.0, 1000.0, 40, 30);
        let index = MeshIndex::new(&mesh);
        let mut seed = 12345u64;
        let mut rnd = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..300 {
            let p = DVec3::new(rnd() * 1200.0 - 600.0, rnd() * 1400.0 - 200.0, rnd() * 900.0 - 300.0);
            let (q, f, d) = index.closest_point(p);
            let brute = point_to_mesh_distance(&mesh, p);
            assert!((d - brute).abs() < 1e-9, "index {d} brute {brute} at {p}");
            assert!((q.distance(p) - d).abs() < 1e-9);
            let [a, b, c] = mesh.corners(f);
            assert!(closest_point_on_triangle(q, a, b, c).distance(q) < 1e-9);
        }
    }

    #[test]
    fn distance_to_cylinder_is_radial_inside_the_patch() {
        // Off the surface along the radius, the distance is |ρ - r| up to the chord sag.
        let (r, n) = (400.0, 120);
        let mesh = cylinder(r, PI / 3.0, 1000.0, n, 10);
        let index = MeshIndex::new(&mesh);
        let sag = r * (1.0 - (PI / 3.0 / n as f64).cos());
        for &(theta, rho) in &[(0.3f64, 450.0), (-0.9, 380.0), (0.01, 300.0)] {
            let p = DVec3::new(rho * theta.sin(), 500.0, rho * theta.cos());
            let d = index.distance(p);
            assert!((d - (rho - r).abs()).abs() <= sag + 1e-9, "θ {theta} ρ {rho}: {d}");
        }
    }

    #[test]
    fn spacing_on_parallel_lines_is_exact() {
        let passes = lines(&[10.0, 40.0, 70.0, 100.0], 300.0, 7.5);
        let stats = spacing_errors(&passes, 30.0);
        // Every point of passes 1..3 has a perpendicular foot except the two line ends.
        assert_eq!(stats.count, 3 * (41 - 2));
        assert!(stats.max_abs_error < 1e-12);
        let wide = spacing_errors(&passes, 25.0);
        assert!((wide.mean_error - 5.0).abs() < 1e-12 && (wide.max_abs_error - 5.0).abs() < 1e-12);
    }

    #[test]
    fn spacing_finds_a_pass_far_beyond_the_step() {
        // Passes 300 mm apart judged against a 30 mm step: the search must
        // leave the grid cells near the point to find the previous pass.
        let mut passes = lines(&[0.0, 300.0], 200.0, 10.0);
        for q in &mut passes[1].segments[0].points {
            q.p.z = 40.0;
        }
        let stats = spacing_errors(&passes, 30.0);
        assert_eq!(stats.count, 19);
        let expected = (300.0f64.powi(2) + 40.0f64.powi(2)).sqrt() - 30.0;
        assert!((stats.max_abs_error - expected).abs() < 1e-9 && (stats.mean_error - expected).abs() < 1e-9);
    }

    #[test]
    fn spacing_finds_the_worst_point_of_a_bent_pass() {
        let mut passes = lines(&[0.0, 30.0], 300.0, 10.0);
        // Bend one interior point of the second pass 12 mm further away.
        passes[1].segments[0].points[15].p.y += 12.0;
        let stats = spacing_errors(&passes, 30.0);
        let worst = stats.worst.unwrap();
        assert_eq!(worst.point, DVec3::new(150.0, 42.0, 0.0));
        assert!((stats.max_abs_error - 12.0).abs() < 1e-12);
    }

    #[test]
    fn coverage_of_a_plane_is_the_swept_strip() {
        // Lines at y = 15, 45, ..., 285 on a 310 mm wide plate, radius 15:
        // the strip 0..300 is covered, 300..310 is not.
        let mesh = plane(400.0, 310.0, 20, 31);
        let ys: Vec<f64> = (0..10).map(|k| 15.0 + 30.0 * k as f64).collect();
        let passes = lines(&ys, 400.0, 20.0);
        let c = coverage(&mesh, &passes, 15.0);
        assert!((c - 300.0 / 310.0).abs() < 2e-3, "coverage {c}");
        // Twice the radius covers all of it; half the passes leave gaps.
        assert!(coverage(&mesh, &passes, 30.0) > 0.999);
        let sparse: Vec<Pass> = passes.iter().step_by(2).cloned().collect();
        let c = coverage(&mesh, &sparse, 15.0);
        assert!((c - 150.0 / 310.0).abs() < 2e-3, "sparse coverage {c}");
    }

    #[test]
    fn chord_departure_on_cylinder_is_the_sagitta() {
        // A chord between two points of the circle θ = ±α leaves the
        // cylinder by r (1 - cos α) at its middle.
        let r = 400.0;
        let mesh = cylinder(r, PI / 3.0, 1000.0, 360, 4);
        let alpha = 0.5f64;
        let a = DVec3::new(-r * alpha.sin(), 500.0, r * alpha.cos());
        let b = DVec3::new(r * alpha.sin(), 500.0, r * alpha.cos());
        let expected = r * (1.0 - alpha.cos());
        let facet_sag = r * (1.0 - (PI / 3.0 / 360.0).cos());
        let d = max_departure(&mesh, a, b);
        assert!((d - expected).abs() <= facet_sag + 1e-6, "departure {d}, expected {expected}");
        // A segment lying on a flat mesh does not leave it.
        let flat = plane(100.0, 100.0, 7, 9);
        assert!(max_departure(&flat, DVec3::new(3.0, 5.0, 0.0), DVec3::new(97.0, 91.0, 0.0)) < 1e-12);
    }
}
