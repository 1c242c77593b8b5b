//! Queries on a mesh: the tree of its triangles ([`MeshBvh`]) with the
//! point of the mesh closest to a point and the first triangle hit by a
//! ray.

mod bvh;
mod closest;
mod ray;

pub(crate) use bvh::box_distance;
pub use bvh::MeshBvh;
pub use closest::ClosestPoint;
pub use ray::RayHit;
