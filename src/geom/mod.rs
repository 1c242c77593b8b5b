//! Small pure geometric functions: planes (paper Eqs. 1–3), the closest
//! points of two skew lines (Eqs. 4–9), closest points on segments and
//! triangles, the zero of a function along a segment, polyline
//! simplification, and tool frames with their Euler angles (Eqs. 13–17).

pub mod frames;
pub mod plane;
pub mod root;
pub mod segment;
pub mod simplify;
pub mod skew;
pub mod triangle;

pub use plane::Plane;
pub use root::root_on_segment;
pub use segment::{closest_on_segment, distance_to_segment};
pub use simplify::simplify;
pub use skew::{closest_on_segments, closest_points, SkewClosest};
pub use triangle::{barycentric, closest_on_triangle};
