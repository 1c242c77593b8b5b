//! Points of the facets lifted onto the smooth surface the mesh samples
//! ([`Smooth`]), for measuring lengths on it ([`super::measure`]) rather
//! than on the facets.
//!
//! A point with barycentric coordinates `w` in a facet rises by
//! `Σ w_i w_j h_ij` over the facet's edges (`h` their bulges) along the
//! interpolated vertex normal: on a sphere this lies on the sphere to
//! second order. It is the quadratic part of a PN triangle (Vlachos et al.
//! 2001). A point on an edge depends only on that edge's two vertices, so
//! neighbouring facets agree.

use crate::geom::barycentric;
use crate::mesh::smooth::Smooth;
use crate::mesh::Mesh;
use glam::DVec3;

/// The point of the smooth surface over `p`, a point of facet `face`.
pub fn in_facet(mesh: &Mesh, smooth: &Smooth, face: usize, p: DVec3) -> DVec3 {
    let bulge = [0, 1, 2].map(|k| smooth.bulges[3 * face + k] as f64);
    if bulge == [0.0; 3] {
        return p;
    }
    let t = mesh.triangles[face];
    let w = barycentric(p, t.map(|v| mesh.positions[v as usize]));
    let n = t.map(|v| smooth.normals[v as usize]);
    // Half-edge k runs from corner k to corner k + 1.
    let rise = w[0] * w[1] * bulge[0] + w[1] * w[2] * bulge[1] + w[2] * w[0] * bulge[2];
    p + (n[0] * w[0] + n[1] * w[1] + n[2] * w[2]).normalize_or_zero() * rise
}

/// The point of the smooth surface over `p`, a point of half-edge `h`
/// (the same as [`in_facet`] there, with less arithmetic).
pub fn on_edge(mesh: &Mesh, smooth: &Smooth, h: usize, p: DVec3) -> DVec3 {
    let bulge = smooth.bulges[h] as f64;
    if bulge == 0.0 {
        return p;
    }
    let (u, w) = mesh.half_edge_vertices(h);
    let (a, b) = (mesh.positions[u as usize], mesh.positions[w as usize]);
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
    let up = smooth.normals[u as usize].lerp(smooth.normals[w as usize], t).normalize_or_zero();
    p + up * (t * (1.0 - t) * bulge)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A coarse cap of a sphere of radius 200 (facets sag up to ~1 mm),
    /// with its exact normals.
    fn cap() -> (Mesh, Smooth) {
        let mesh = Mesh::from_grid(6, 6, |u, v| DVec3::new((u - 0.5) * 0.8, (v - 0.5) * 0.8, 1.0).normalize() * 200.0);
        let normals = mesh.positions.iter().map(|p| p.normalize()).collect();
        let smooth = Smooth::with_normals(&mesh, normals, &vec![true; mesh.positions.len()]);
        (mesh, smooth)
    }

    #[test]
    fn facet_points_lift_onto_the_sphere_they_sample() {
        let (mesh, smooth) = cap();
        let (mut sag, mut off) = (0.0f64, 0.0f64);
        for f in 0..mesh.face_count() {
            let [a, b, c] = mesh.corners(f);
            for (wa, wb) in [(1.0 / 3.0, 1.0 / 3.0), (0.5, 0.5), (0.2, 0.1)] {
                let p = a * wa + b * wb + c * (1.0 - wa - wb);
                sag = sag.max(200.0 - p.length());
                off = off.max((in_facet(&mesh, &smooth, f, p).length() - 200.0).abs());
            }
            // On an edge, both ways of lifting agree.
            let p = a.lerp(b, 0.3);
            assert!(in_facet(&mesh, &smooth, f, p).distance(on_edge(&mesh, &smooth, 3 * f, p)) < 1e-9);
        }
        assert!(sag > 0.5 && off < 0.03 * sag, "sag {sag}, off {off}");
    }

    #[test]
    fn planes_and_creases_are_not_lifted() {
        // A strip folded by 90° along x = 10: the fold's vertex normals
        // differ by 45° from their neighbours'.
        let mesh = Mesh::from_grid(4, 2, |u, v| {
            let x = 20.0 * u;
            if x <= 10.0 {
                DVec3::new(x, 10.0 * v, 0.0)
            } else {
                DVec3::new(10.0, 10.0 * v, x - 10.0)
            }
        });
        let smooth = mesh.smooth();
        for f in 0..mesh.face_count() {
            let [a, b, c] = mesh.corners(f);
            let p = (a + b + c) / 3.0;
            assert!(in_facet(&mesh, smooth, f, p).distance(p) < 1e-12, "face {f}");
        }
    }
}
