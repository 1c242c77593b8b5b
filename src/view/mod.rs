//! What a front end shows of the library's results, as plain structs that
//! serialise (and, in the wasm build, come with their TypeScript types):
//! a loaded part, a planned path, a robot program (with the robot and its
//! motion to animate) and a pick on the part.
//! Bulk data (points, normals, triangles) is in flat GPU buffers
//! ([`F32Buffer`], [`U32Buffer`]), which reach JS as typed arrays.

mod buffer;
mod part;
mod path;
mod program;
mod robot;

pub use buffer::{F32Buffer, F64Buffer, U32Buffer};
pub use part::{DisplayView, EdgeView, LoopView, PartView, PickHit, DISPLAY_TRIANGLES};
pub use path::{PassView, PathStats, PathView, SegmentView};
pub use program::{ProgramSummary, ProgramView, ReachFailure, ReachView};
pub use robot::{RobotView, Solid};
