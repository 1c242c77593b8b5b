//! Small pure geometric functions: planes (paper Eqs. 1–3), the closest
//! points of two skew lines (Eqs. 4–9), closest points on triangles, and
//! tool frames with their Euler angles (Eqs. 13–17).

pub mod frames;
pub mod plane;
pub mod skew;
pub mod triangle;

pub use plane::Plane;
pub use skew::{closest_on_segments, closest_points, SkewClosest};
pub use triangle::{barycentric, closest_on_triangle};
