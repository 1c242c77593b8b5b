//! Errors from reading and repairing a mesh. Each message names the file
//! (or the parameter) and says what is wrong, in one line.

/// A mesh could not be read or made into a usable surface.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The file could not be opened or read.
    #[error("{file}: cannot read: {reason}")]
    Io { file: String, reason: String },
    /// The bytes are not a mesh in a format we read, or are malformed.
    /// `reason` says where and what (line, byte offset, element).
    #[error("{file}: {reason}")]
    Malformed { file: String, reason: String },
    /// The file parsed but left no triangle with non-zero area.
    #[error("{file}: no usable triangle (all {facets} facets are degenerate or missing)")]
    NoTriangles { file: String, facets: usize },
    /// The file has no bytes at all.
    #[error("{file}: empty file")]
    Empty { file: String },
    /// The bytes end before the data the file itself announced is complete.
    #[error("{file}: truncated: {reason}")]
    Truncated { file: String, reason: String },
    /// The header's counts (facets, vertices, faces) cannot fit in, or do
    /// not add up to, the bytes the file has. Checked before allocating.
    #[error("{file}: header does not match the file size: {reason}")]
    HeaderMismatch { file: String, reason: String },
    /// A vertex coordinate is NaN or infinite. `at` names the place.
    #[error("{file}: NaN or infinite coordinate at {at}")]
    NonFinite { file: String, at: String },
    /// A face refers to a vertex the file does not have.
    #[error("{file}: vertex index {index} at {at} is out of range (the file has {vertices} vertices)")]
    IndexOutOfRange { file: String, at: String, index: i64, vertices: usize },
    /// Neither the extension nor the content says STL, PLY or OBJ.
    #[error("{file}: unknown mesh format: {reason}")]
    UnknownFormat { file: String, reason: String },
    /// A bad option value (units, tolerance, component, tool side, ...).
    #[error("{field}: {reason}")]
    Parameter { field: String, reason: String },
}
