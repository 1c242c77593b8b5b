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
