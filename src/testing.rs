//! Small parts for the unit tests.

use crate::mesh::{from_raw, import::RawMesh, LoadOptions, Mesh, Part};
use glam::DVec3;

/// A 200 x 120 mm plate in z = 0 of 10 mm squares, and the id of its
/// edge along y = 0 and of the edge along x = 0.
pub fn plate() -> (Part, usize, usize) {
    let grid = Mesh::from_grid(20, 12, |u, v| DVec3::new(200.0 * u, 120.0 * v, 0.0));
    let raw = RawMesh { positions: grid.positions, triangles: grid.triangles };
    let part = from_raw(&raw, "plate", &LoadOptions::default()).unwrap();
    let id = |f: &dyn Fn(DVec3) -> bool| part.boundary.edges.iter().find(|e| f(e.start) && f(e.end)).unwrap().id;
    let (bottom, left) = (id(&|p| p.y == 0.0), id(&|p| p.x == 0.0));
    (part, bottom, left)
}
