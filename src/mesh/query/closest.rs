//! The point of a mesh closest to a given point: a best-first descent of
//! the triangle tree, each leaf's triangles measured with Ericson's
//! closest point on a triangle ([`closest_on_triangle`]).

use glam::DVec3;

use super::bvh::MeshBvh;
use crate::geom::closest_on_triangle;
use crate::mesh::Mesh;

/// The answer of [`MeshBvh::closest_point`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestPoint {
    /// The triangle the point lies on.
    pub face: usize,
    /// The point of the mesh closest to the query point.
    pub point: DVec3,
    /// Its distance from the query point, mm.
    pub distance: f64,
}

impl MeshBvh {
    /// The point of `mesh` closest to `p`, its triangle (the lowest-numbered
    /// of equally near ones) and its distance; `None` for a mesh without
    /// triangles. `mesh` must be the mesh the tree was built on.
    ///
    /// ```
    /// use glam::DVec3;
    /// use mft::mesh::{query::MeshBvh, Mesh};
    /// let plate = Mesh::from_grid(4, 4, |u, v| DVec3::new(100.0 * u, 100.0 * v, 0.0));
    /// let tree = MeshBvh::new(&plate);
    /// let c = tree.closest_point(&plate, DVec3::new(130.0, 40.0, 40.0)).unwrap();
    /// assert_eq!((c.point, c.distance), (DVec3::new(100.0, 40.0, 0.0), 50.0));
    /// ```
    pub fn closest_point(&self, mesh: &Mesh, p: DVec3) -> Option<ClosestPoint> {
        let on = |f: usize| {
            let [a, b, c] = mesh.corners(f);
            closest_on_triangle(p, a, b, c)
        };
        let (face, distance) = self.tree.nearest(p, |f| on(f).distance(p))?;
        Some(ClosestPoint { face, point: on(face), distance })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::query::random;
    use std::f64::consts::PI;

    /// The same as the tree, by trying every triangle.
    fn brute_force(mesh: &Mesh, p: DVec3) -> Option<ClosestPoint> {
        let mut best: Option<ClosestPoint> = None;
        for face in 0..mesh.face_count() {
            let [a, b, c] = mesh.corners(face);
            let point = closest_on_triangle(p, a, b, c);
            let distance = point.distance(p);
            if best.is_none_or(|b| distance < b.distance) {
                best = Some(ClosestPoint { face, point, distance });
            }
        }
        best
    }

    #[test]
    fn above_a_square_the_foot_is_straight_below() {
        // Two triangles over [0, 10]²: face 0 below the diagonal y = x, face 1 above.
        let square = Mesh::from_grid(1, 1, |u, v| DVec3::new(10.0 * u, 10.0 * v, 0.0));
        let tree = MeshBvh::new(&square);
        let c = tree.closest_point(&square, DVec3::new(7.0, 2.0, 5.0)).unwrap();
        assert_eq!(c, ClosestPoint { face: 0, point: DVec3::new(7.0, 2.0, 0.0), distance: 5.0 });
        let c = tree.closest_point(&square, DVec3::new(2.0, 7.0, -3.0)).unwrap();
        assert_eq!(c, ClosestPoint { face: 1, point: DVec3::new(2.0, 7.0, 0.0), distance: 3.0 });
        // Beyond a corner: the corner.
        let c = tree.closest_point(&square, DVec3::new(13.0, 14.0, 0.0)).unwrap();
        assert_eq!((c.point, c.distance), (DVec3::new(10.0, 10.0, 0.0), 5.0));
        // On the diagonal both faces are as near: the lower number.
        assert_eq!(tree.closest_point(&square, DVec3::new(4.0, 4.0, 1.0)).unwrap().face, 0);
    }

    #[test]
    fn agrees_with_brute_force_on_a_cylinder() {
        let mesh = Mesh::from_grid(40, 30, |u, v| {
            let t = -PI / 3.0 + 2.0 * PI / 3.0 * u;
            DVec3::new(400.0 * t.sin(), 1000.0 * v, 400.0 * t.cos())
        });
        let tree = MeshBvh::new(&mesh);
        let mut rnd = random(12345);
        for _ in 0..500 {
            let p = DVec3::new(rnd() * 1200.0 - 600.0, rnd() * 1400.0 - 200.0, rnd() * 900.0 - 300.0);
            let (got, want) = (tree.closest_point(&mesh, p).unwrap(), brute_force(&mesh, p).unwrap());
            assert_eq!(got.distance, want.distance, "at {p}");
            assert!(got.point.distance(want.point) < 1e-9, "at {p}: {got:?} {want:?}");
        }
    }

    #[test]
    fn an_empty_mesh_has_no_closest_point() {
        let empty = Mesh::from_triangles(Vec::new(), Vec::new());
        assert_eq!(MeshBvh::new(&empty).closest_point(&empty, DVec3::ONE), None);
    }
}
