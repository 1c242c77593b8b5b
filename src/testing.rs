//! Small parts for the unit tests.

use crate::mesh::{from_raw, import::RawMesh, LoadOptions, Part};
use glam::DVec3;

/// A 200 x 120 mm plate in z = 0 of 10 mm squares, and the id of its
/// edge along y = 0 and of the edge along x = 0.
pub fn plate() -> (Part, usize, usize) {
    let mut positions = Vec::new();
    for j in 0..=12 {
        for i in 0..=20 {
            positions.push(DVec3::new(10.0 * i as f64, 10.0 * j as f64, 0.0));
        }
    }
    let mut triangles = Vec::new();
    for j in 0..12u32 {
        for i in 0..20u32 {
            let a = j * 21 + i;
            triangles.push([a, a + 1, a + 22]);
            triangles.push([a, a + 22, a + 21]);
        }
    }
    let part = from_raw(&RawMesh { positions, triangles }, "plate", &LoadOptions::default()).unwrap();
    let id = |f: &dyn Fn(DVec3) -> bool| part.boundary.edges.iter().find(|e| f(e.start) && f(e.end)).unwrap().id;
    let (bottom, left) = (id(&|p| p.y == 0.0), id(&|p| p.x == 0.0));
    (part, bottom, left)
}
