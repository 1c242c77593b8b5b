//! The plane-slicer raster, the usual baseline: parallel planes equally
//! spaced in space cut the mesh into polylines, one pass per plane. Unlike
//! the MFT (paper §3, Eqs. 1–3) the spacing is set in space, not along the
//! surface, so it stretches where the surface turns away from the planes.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::BaselineError;
use crate::mesh::Mesh;
use crate::path::{Pass, PathPoint, Segment};

/// How to place the slicing planes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SlicerParams {
    /// Distance between neighbouring planes, mm (> 0).
    pub step: f64,
    /// Distance of the first plane from the reference, mm; `step / 2` if absent.
    #[serde(default)]
    pub first: Option<f64>,
    /// Plane normal, pointing from the reference into the part; if absent,
    /// the direction across the reference in the part's best-fit plane.
    #[serde(default)]
    pub direction: Option<DVec3>,
}

/// Unit normal of the plane fitted to the surface: the least principal
/// axis of its second moment of area (each triangle as a uniform sheet),
/// turned toward the mean face normal.
pub fn best_fit_normal(mesh: &Mesh) -> Result<DVec3, BaselineError> {
    let (centre, total) = area_centroid(mesh)?;
    let outer = |v: DVec3| {
        let v = nalgebra::Vector3::new(v.x, v.y, v.z);
        v * v.transpose()
    };
    let mut moment = nalgebra::Matrix3::<f64>::zeros();
    let mut mean_normal = DVec3::ZERO;
    for f in 0..mesh.face_count() {
        let [a, b, c] = mesh.corners(f).map(|v| v - centre);
        let w = mesh.face_area(f) / total;
        // Second moment of a uniform triangle: (Σ vᵢvᵢᵀ + s sᵀ) / 12, s = a + b + c.
        moment += (outer(a) + outer(b) + outer(c) + outer(a + b + c)) * (w / 12.0);
        mean_normal += mesh.normals[f] * w;
    }
    let eigen = moment.symmetric_eigen();
    let i = eigen.eigenvalues.imin();
    let v = eigen.eigenvectors.column(i);
    let n = DVec3::new(v[0], v[1], v[2]).normalize();
    Ok(if n.dot(mean_normal) < 0.0 { -n } else { n })
}

/// Area-weighted centroid of the triangles and the total area.
fn area_centroid(mesh: &Mesh) -> Result<(DVec3, f64), BaselineError> {
    let mut sum = DVec3::ZERO;
    let mut total = 0.0;
    for f in 0..mesh.face_count() {
        let [a, b, c] = mesh.corners(f);
        let w = mesh.face_area(f);
        sum += (a + b + c) / 3.0 * w;
        total += w;
    }
    if total.is_nan() || total <= 0.0 {
        return Err(BaselineError::EmptyMesh);
    }
    Ok((sum / total, total))
}

/// The direction across the reference polyline in the best-fit plane:
/// best-fit normal × reference chord, turned to point into the part
/// (toward its area centroid).
pub fn across_direction(mesh: &Mesh, reference: &[DVec3]) -> Result<DVec3, BaselineError> {
    let (centre, _) = area_centroid(mesh)?;
    let chord = match (reference.first(), reference.last()) {
        (Some(a), Some(b)) => *b - *a,
        _ => DVec3::ZERO,
    };
    let across = best_fit_normal(mesh)?.cross(chord);
    if across.length().is_nan() || across.length() <= 1e-9 * chord.length().max(1.0) {
        return Err(BaselineError::Parameter {
            field: "reference",
            reason: "needs two distinct end points not along the best-fit normal".into(),
        });
    }
    let across = across.normalize();
    let middle = reference.iter().copied().sum::<DVec3>() / reference.len() as f64;
    Ok(if (centre - middle).dot(across) < 0.0 { -across } else { across })
}

/// Slices `mesh` with planes `n·x = c0 + first + k·step`, k = 0, 1, ...
/// while the plane still cuts the part. `c0` is the smallest `n·p` over the
/// reference points (over the mesh vertices if `reference` is empty). Each
/// plane with a non-empty section gives one pass; its polylines are its
/// segments, run and ordered the way the reference runs.
///
/// ```
/// use glam::DVec3;
/// use mft::baseline::slicer::{slice_raster, SlicerParams};
/// use mft::mesh::Mesh;
/// // A 100 x 60 mm plate of two triangles; the reference is its edge y = 0.
/// let corners = [(0.0, 0.0), (100.0, 0.0), (100.0, 60.0), (0.0, 60.0)];
/// let positions = corners.iter().map(|&(x, y)| DVec3::new(x, y, 0.0)).collect();
/// let mesh = Mesh::from_triangles(positions, vec![[0, 1, 2], [0, 2, 3]]);
/// let params = SlicerParams { step: 20.0, first: None, direction: None };
/// let passes = slice_raster(&mesh, &[DVec3::ZERO, DVec3::new(100.0, 0.0, 0.0)], &params).unwrap();
/// // Planes y = 10, 30, 50, each cutting the plate from x = 0 to x = 100.
/// assert_eq!(passes.len(), 3);
/// let pass = &passes[1].segments[0].points;
/// assert!((pass[0].p - DVec3::new(0.0, 30.0, 0.0)).length() < 1e-12);
/// assert!((pass[pass.len() - 1].p - DVec3::new(100.0, 30.0, 0.0)).length() < 1e-12);
/// ```
pub fn slice_raster(mesh: &Mesh, reference: &[DVec3], params: &SlicerParams) -> Result<Vec<Pass>, BaselineError> {
    let step = params.step;
    if !(step.is_finite() && step > 0.0) {
        return Err(BaselineError::Parameter {
            field: "step",
            reason: format!("must be a positive length, got {step}"),
        });
    }
    let first = params.first.unwrap_or(step / 2.0);
    if !(first.is_finite() && first >= 0.0) {
        return Err(BaselineError::Parameter {
            field: "first", reason: format!("must be a length ≥ 0, got {first}")
        });
    }
    let n = match params.direction {
        Some(d) if d.is_finite() && d.length() > 0.0 => d.normalize(),
        Some(d) => {
            return Err(BaselineError::Parameter {
                field: "direction",
                reason: format!("must be a non-zero vector, got {d}"),
            })
        }
        None => across_direction(mesh, reference)?,
    };
    let travel = travel_direction(mesh, reference, n)?;
    let along = |p: &DVec3| n.dot(*p);
    let c0 = if reference.is_empty() {
        mesh.positions.iter().map(along).fold(f64::INFINITY, f64::min)
    } else {
        reference.iter().map(along).fold(f64::INFINITY, f64::min)
    };
    let c_max = used_vertices(mesh).map(|p| along(&p)).fold(f64::NEG_INFINITY, f64::max);
    let mut passes = Vec::new();
    let mut k = 0usize;
    loop {
        let c = c0 + first + k as f64 * step;
        if c >= c_max || k > 1_000_000 {
            break;
        }
        let mut segments = slice_plane(mesh, n, c);
        orient_along(&mut segments, travel);
        if !segments.is_empty() {
            passes.push(Pass { kind: None, index: passes.len(), segments });
        }
        k += 1;
    }
    Ok(passes)
}

fn used_vertices(mesh: &Mesh) -> impl Iterator<Item = DVec3> + '_ {
    mesh.triangles.iter().flat_map(|t| t.iter().map(|&v| mesh.positions[v as usize]))
}

/// Travel direction along the planes: the way the reference runs (its
/// chord, projected into the planes), else best-fit normal × plane normal,
/// else any direction in the planes.
fn travel_direction(mesh: &Mesh, reference: &[DVec3], n: DVec3) -> Result<DVec3, BaselineError> {
    if let (Some(a), Some(b)) = (reference.first(), reference.last()) {
        let chord = *b - *a;
        let along = chord - n * n.dot(chord);
        if along.length() > 1e-9 * chord.length().max(1.0) {
            return Ok(along.normalize());
        }
    }
    let t = best_fit_normal(mesh)?.cross(n);
    Ok(if t.length() > 1e-9 { t.normalize() } else { n.any_orthonormal_vector() })
}

/// Turns every open polyline to run along `travel` and sorts them by where they start.
fn orient_along(segments: &mut [Segment], travel: DVec3) {
    for s in segments.iter_mut() {
        let (a, b) = (s.points[0].p, s.points[s.points.len() - 1].p);
        if (b - a).dot(travel) < 0.0 {
            s.points.reverse();
        }
    }
    segments.sort_by(|a, b| travel.dot(a.points[0].p).total_cmp(&travel.dot(b.points[0].p)));
}

/// The section of `mesh` by the plane `n·x = c` as polylines: open ones
/// from boundary to boundary, then closed ones (first point repeated at
/// the end). Vertices on the plane count as being on its positive side.
/// Each point lies on a triangle edge; it carries the triangle of the
/// piece that follows it (the last point, the one before it).
pub fn slice_plane(mesh: &Mesh, n: DVec3, c: f64) -> Vec<Segment> {
    let side: Vec<bool> = mesh.positions.iter().map(|p| n.dot(*p) - c >= 0.0).collect();
    let crossed = |f: usize, k: usize| {
        let t = mesh.triangles[f];
        side[t[k] as usize] != side[t[(k + 1) % 3] as usize]
    };
    let cut_faces: Vec<usize> = (0..mesh.face_count()).filter(|&f| (0..3).any(|k| crossed(f, k))).collect();
    let mut visited = vec![false; mesh.face_count()];
    let mut polylines = Vec::new();
    // Open polylines start on a crossed boundary edge.
    for &f in &cut_faces {
        if visited[f] {
            continue;
        }
        if let Some(k) = (0..3).find(|&k| crossed(f, k) && mesh.neighbour(f, k).is_none()) {
            polylines.push(walk_section(mesh, n, c, f, k, &crossed, &mut visited));
        }
    }
    for &f in &cut_faces {
        if !visited[f] {
            let k = (0..3).find(|&k| crossed(f, k)).expect("a cut face has a crossed edge");
            polylines.push(walk_section(mesh, n, c, f, k, &crossed, &mut visited));
        }
    }
    polylines.into_iter().filter(|s| s.points.len() >= 2).collect()
}

/// Follows the section from face `f`, entered through its edge `k`, across
/// neighbours until the boundary or back to the start.
fn walk_section(
    mesh: &Mesh,
    n: DVec3,
    c: f64,
    start: usize,
    k_in: usize,
    crossed: &impl Fn(usize, usize) -> bool,
    visited: &mut [bool],
) -> Segment {
    let mut points = vec![section_point(mesh, n, c, start, k_in)];
    let (mut f, mut k) = (start, k_in);
    loop {
        visited[f] = true;
        let last = points.last_mut().expect("walk starts with a point");
        (last.face, last.n) = (f as u32, mesh.normals[f]);
        let k_out = (0..3).find(|&j| j != k && crossed(f, j)).expect("a cut face has two crossed edges");
        let mut q = section_point(mesh, n, c, f, k_out);
        q.face = f as u32;
        q.n = mesh.normals[f];
        points.push(q);
        let twin = mesh.opposite[3 * f + k_out];
        if twin == crate::mesh::NO_HALF_EDGE {
            break;
        }
        let (g, j) = (twin as usize / 3, twin as usize % 3);
        if visited[g] {
            break;
        }
        (f, k) = (g, j);
    }
    Segment { points }
}

/// Where the plane cuts edge `k` of face `f`, computed from the edge's
/// lower-numbered vertex so both faces of the edge get the same point.
fn section_point(mesh: &Mesh, n: DVec3, c: f64, f: usize, k: usize) -> PathPoint {
    let t = mesh.triangles[f];
    let (i, j) = (t[k].min(t[(k + 1) % 3]) as usize, t[k].max(t[(k + 1) % 3]) as usize);
    let (a, b) = (mesh.positions[i], mesh.positions[j]);
    let (da, db) = (n.dot(a) - c, n.dot(b) - c);
    let s = if da == db { 0.5 } else { da / (da - db) };
    PathPoint { p: a + (b - a) * s, n: mesh.normals[f], face: f as u32 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::metrics::{closest_point_on_triangle, MeshIndex};

    #[test]
    fn plane_section_points_lie_on_their_triangles() {
        let mesh = Mesh::from_grid(13, 11, |u, v| DVec3::new(300.0 * u, 200.0 * v, 10.0 * (u * 3.0).sin()));
        let n = DVec3::new(1.0, 0.3, 0.0).normalize();
        let segments = slice_plane(&mesh, n, 120.0);
        assert_eq!(segments.len(), 1);
        for q in &segments[0].points {
            assert!((n.dot(q.p) - 120.0).abs() < 1e-9);
            let [a, b, c] = mesh.corners(q.face as usize);
            assert!(closest_point_on_triangle(q.p, a, b, c).distance(q.p) < 1e-9);
        }
        // The section runs from the edge y = 0 to the edge y = 200.
        let pts = &segments[0].points;
        let ys = [pts[0].p.y, pts[pts.len() - 1].p.y];
        assert!(ys.contains(&0.0) && ys.iter().any(|y| (y - 200.0).abs() < 1e-9), "{ys:?}");
    }

    #[test]
    fn flat_plate_raster_has_step_spacing() {
        let mesh = Mesh::from_grid(17, 9, |u, v| DVec3::new(400.0 * u, 300.0 * v, 0.0));
        let reference = [DVec3::new(0.0, 0.0, 0.0), DVec3::new(400.0, 0.0, 0.0)];
        let params = SlicerParams { step: 30.0, first: None, direction: None };
        let passes = slice_raster(&mesh, &reference, &params).unwrap();
        // Planes y = 15, 45, ..., 285.
        assert_eq!(passes.len(), 10);
        for (k, pass) in passes.iter().enumerate() {
            for q in pass.segments.iter().flat_map(|s| &s.points) {
                assert!((q.p.y - (15.0 + 30.0 * k as f64)).abs() < 1e-9);
            }
        }
        let index = MeshIndex::new(&mesh);
        assert!(passes.iter().flat_map(|p| &p.segments).flat_map(|s| &s.points).all(|q| index.distance(q.p) < 1e-9));
    }

    #[test]
    fn rejects_bad_parameters() {
        let mesh = Mesh::from_grid(2, 2, |u, v| DVec3::new(u, v, 0.0));
        let r = [DVec3::ZERO, DVec3::X];
        let bad_step = SlicerParams { step: 0.0, first: None, direction: None };
        assert!(matches!(slice_raster(&mesh, &r, &bad_step), Err(BaselineError::Parameter { field: "step", .. })));
        let bad_dir = SlicerParams { step: 1.0, first: None, direction: Some(DVec3::ZERO) };
        assert!(matches!(slice_raster(&mesh, &r, &bad_dir), Err(BaselineError::Parameter { field: "direction", .. })));
        let no_ref = SlicerParams { step: 1.0, first: None, direction: None };
        assert!(matches!(
            slice_raster(&mesh, &[DVec3::X], &no_ref),
            Err(BaselineError::Parameter { field: "reference", .. })
        ));
    }
}
