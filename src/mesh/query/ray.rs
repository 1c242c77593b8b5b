//! The first triangle of a mesh hit by a ray `origin + t·dir`, t ≥ 0 (for
//! picking a point of the part with the mouse): boxes are opened in order
//! of where the ray enters them, triangles met by Möller–Trumbore.

use glam::DVec3;

use super::bvh::MeshBvh;
use crate::geom::triangle::line_crosses_triangle;
use crate::mesh::Mesh;

/// The answer of [`MeshBvh::cast_ray`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// The triangle hit first.
    pub face: usize,
    /// The ray's parameter there (in lengths of `dir`), ≥ 0.
    pub t: f64,
    /// The point hit, `origin + t·dir`.
    pub point: DVec3,
}

/// A triangle whose plane holds the ray to within this share of its edge
/// and direction lengths is not hit (the ray grazes it).
const PARALLEL: f64 = 1e-12;

impl MeshBvh {
    /// The first triangle of `mesh` hit by the ray `origin + t·dir`, t ≥ 0:
    /// its face (the lowest-numbered of those hit at the same `t`, as where
    /// the ray meets an edge), `t` and the point. `None` when the ray misses
    /// the mesh, or `dir` is zero. Triangles the ray only grazes (parallel
    /// to their plane) are not hit. `mesh` must be the mesh the tree was
    /// built on.
    ///
    /// ```
    /// use glam::DVec3;
    /// use mft::mesh::{query::MeshBvh, Mesh};
    /// let plate = Mesh::from_grid(4, 4, |u, v| DVec3::new(100.0 * u, 100.0 * v, 0.0));
    /// let tree = MeshBvh::new(&plate);
    /// let hit = tree.cast_ray(&plate, DVec3::new(30.0, 60.0, 200.0), DVec3::new(0.0, 0.0, -2.0)).unwrap();
    /// assert_eq!((hit.t, hit.point), (100.0, DVec3::new(30.0, 60.0, 0.0)));
    /// assert!(tree.cast_ray(&plate, DVec3::new(30.0, 60.0, 200.0), DVec3::Z).is_none());
    /// ```
    pub fn cast_ray(&self, mesh: &Mesh, origin: DVec3, dir: DVec3) -> Option<RayHit> {
        let (lo, hi) = self.tree.bounds()?;
        // Boxes are widened a little so that rounding cannot drop a triangle
        // the ray meets on a box's face (a flat part has flat boxes).
        let pad = 1e-9 * ((hi - lo).max_element() + (origin - 0.5 * (lo + hi)).length()) + f64::MIN_POSITIVE;
        let (face, t) = self.tree.best_first(
            |lo, hi| entry(origin, dir, lo - DVec3::splat(pad), hi + DVec3::splat(pad)),
            |f| line_crosses_triangle(origin, dir, mesh.corners(f), PARALLEL).filter(|&t| t >= 0.0),
        )?;
        Some(RayHit { face, t, point: origin + dir * t })
    }
}

/// Where the ray `origin + t·dir`, t ≥ 0, enters the box `lo..=hi` (0 from
/// inside), or `None` if it misses the box.
fn entry(origin: DVec3, dir: DVec3, lo: DVec3, hi: DVec3) -> Option<f64> {
    let (mut enter, mut leave) = (0.0f64, f64::INFINITY);
    for a in 0..3 {
        if dir[a] == 0.0 {
            if origin[a] < lo[a] || origin[a] > hi[a] {
                return None;
            }
            continue;
        }
        let (t0, t1) = ((lo[a] - origin[a]) / dir[a], (hi[a] - origin[a]) / dir[a]);
        enter = enter.max(t0.min(t1));
        leave = leave.min(t0.max(t1));
        if enter > leave {
            return None;
        }
    }
    Some(enter)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::query::random;

    /// The same as the tree, by trying every triangle (the page's pick before the tree).
    fn brute_force(mesh: &Mesh, origin: DVec3, dir: DVec3) -> Option<RayHit> {
        let mut best: Option<RayHit> = None;
        for face in 0..mesh.face_count() {
            if let Some(t) = line_crosses_triangle(origin, dir, mesh.corners(face), PARALLEL).filter(|&t| t >= 0.0) {
                if best.is_none_or(|b| t < b.t) {
                    best = Some(RayHit { face, t, point: origin + dir * t });
                }
            }
        }
        best
    }

    /// A wavy sheet over [0, 300] x [0, 200], folded so that rays cross it
    /// several times.
    fn wavy() -> Mesh {
        Mesh::from_grid(30, 20, |u, v| {
            DVec3::new(300.0 * u, 200.0 * v, 60.0 * (7.0 * u).sin() * (5.0 * v).cos() + 30.0 * (3.0 * v).sin())
        })
    }

    #[test]
    fn a_ray_down_onto_a_square_hits_the_face_below() {
        // Two triangles over [0, 10]²: face 0 below the diagonal y = x, face 1 above.
        let square = Mesh::from_grid(1, 1, |u, v| DVec3::new(10.0 * u, 10.0 * v, 0.0));
        let tree = MeshBvh::new(&square);
        let down = DVec3::new(0.0, 0.0, -1.0);
        let hit = tree.cast_ray(&square, DVec3::new(7.0, 2.0, 50.0), down);
        assert_eq!(hit, Some(RayHit { face: 0, t: 50.0, point: DVec3::new(7.0, 2.0, 0.0) }));
        let hit = tree.cast_ray(&square, DVec3::new(2.0, 7.0, 5.0), 0.5 * down);
        assert_eq!(hit, Some(RayHit { face: 1, t: 10.0, point: DVec3::new(2.0, 7.0, 0.0) }));
        // From below, looking up; on the diagonal, the lower face number.
        let hit = tree.cast_ray(&square, DVec3::new(5.0, 5.0, -4.0), DVec3::Z);
        assert_eq!(hit, Some(RayHit { face: 0, t: 4.0, point: DVec3::new(5.0, 5.0, 0.0) }));
        // Pointing away, beside the square, along its plane, or with no direction: no hit.
        assert_eq!(tree.cast_ray(&square, DVec3::new(7.0, 2.0, 50.0), DVec3::Z), None);
        assert_eq!(tree.cast_ray(&square, DVec3::new(17.0, 2.0, 50.0), down), None);
        assert_eq!(tree.cast_ray(&square, DVec3::new(-5.0, 2.0, 0.0), DVec3::X), None);
        assert_eq!(tree.cast_ray(&square, DVec3::new(7.0, 2.0, 50.0), DVec3::ZERO), None);
        // Starting on the surface: t = 0.
        assert_eq!(tree.cast_ray(&square, DVec3::new(7.0, 2.0, 0.0), down).map(|h| h.t), Some(0.0));
    }

    #[test]
    fn the_nearer_of_two_layers_is_hit() {
        // Two plates, z = 0 (faces 0, 1) and z = 10 (faces 2, 3).
        let square = [DVec3::ZERO, DVec3::X, DVec3::X + DVec3::Y, DVec3::Y];
        let positions = square.iter().chain(&square.map(|q| q + 10.0 * DVec3::Z)).copied().collect();
        let two = Mesh::from_triangles(positions, vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]]);
        let tree = MeshBvh::new(&two);
        let hit = |z: f64, dz: f64| {
            tree.cast_ray(&two, DVec3::new(0.25, 0.75, z), DVec3::new(0.0, 0.0, dz)).map(|h| (h.face, h.t))
        };
        assert_eq!(hit(20.0, -1.0), Some((3, 10.0)));
        assert_eq!(hit(-20.0, 1.0), Some((1, 20.0)));
        assert_eq!(hit(5.0, 1.0), Some((3, 5.0)));
        assert_eq!(hit(5.0, -1.0), Some((1, 5.0)));
    }

    #[test]
    fn rays_from_random_origins_agree_with_brute_force() {
        let mesh = wavy();
        let tree = MeshBvh::new(&mesh);
        let mut rnd = random(7);
        let mut hits = 0;
        for _ in 0..2000 {
            let origin = DVec3::new(rnd() * 500.0 - 100.0, rnd() * 400.0 - 100.0, rnd() * 400.0 - 200.0);
            // Aim at a point of the sheet's box, so most rays hit.
            let target = DVec3::new(rnd() * 300.0, rnd() * 200.0, rnd() * 180.0 - 90.0);
            let dir = (target - origin) * (0.1 + 2.0 * rnd());
            let (got, want) = (tree.cast_ray(&mesh, origin, dir), brute_force(&mesh, origin, dir));
            assert_eq!(got, want, "ray {origin} + t {dir}");
            hits += usize::from(got.is_some());
        }
        assert!(hits > 1000, "{hits} hits");
    }

    #[test]
    fn rays_through_vertices_and_edges_agree_with_brute_force() {
        // Straight down and slanted through the grid's vertices and edge
        // middles, where several triangles are hit at the same t (and the
        // boxes of the flat plate are flat: rounding must not lose a hit).
        let plate = Mesh::from_grid(10, 10, |u, v| DVec3::new(100.0 * u, 100.0 * v, 0.0));
        let tree = MeshBvh::new(&plate);
        for i in 0..=20 {
            for j in 0..=20 {
                let at = DVec3::new(5.0 * i as f64, 5.0 * j as f64, 0.0);
                for dir in [
                    DVec3::new(0.0, 0.0, -1.0),
                    DVec3::new(1.0, -2.0, -4.0),
                    DVec3::new(0.0, 3.0, 1.0),
                    DVec3::new(0.3, -0.7, -1.1),
                    DVec3::new(-0.1, 0.0, 0.9),
                ] {
                    let origin = at - 23.7 * dir;
                    let (got, want) = (tree.cast_ray(&plate, origin, dir), brute_force(&plate, origin, dir));
                    assert_eq!(got, want, "ray {origin} + t {dir}");
                    let inside = (1..20).contains(&i) && (1..20).contains(&j);
                    assert!(got.is_some() || !inside, "ray {origin} + t {dir} misses");
                }
            }
        }
    }

    #[test]
    fn an_empty_mesh_is_never_hit() {
        let empty = Mesh::from_triangles(Vec::new(), Vec::new());
        assert_eq!(MeshBvh::new(&empty).cast_ray(&empty, DVec3::Z, -DVec3::Z), None);
    }
}
