//! Queries on a mesh: the tree of its triangles ([`MeshBvh`]) with the
//! point of the mesh closest to a point and the first triangle hit by a
//! ray, and the buffers a view draws of it ([`display_mesh`]).

mod bvh;
mod closest;
mod display;
mod ray;

pub(crate) use bvh::box_distance;
pub use bvh::MeshBvh;
pub use closest::ClosestPoint;
pub use display::{display_mesh, DisplayMesh};
pub use ray::RayHit;

/// Numbers in [0, 1) from a fixed seed (a 64-bit LCG): the random queries
/// of the tests, the same on every run.
#[cfg(test)]
fn random(seed: u64) -> impl FnMut() -> f64 {
    let mut seed = seed;
    move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}
