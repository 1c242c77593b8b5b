//! Triangle meshes: import (STL, PLY, OBJ), repair, topology, and queries
//! (closest point, ray cast, display buffers: [`query`]).
//!
//! [`Mesh`] is the clean surface every planner works on: welded vertices,
//! no zero-area facets, consistently oriented triangles whose unit normals
//! point to the tool side, and an implicit half-edge structure
//! (`opposite`) giving the neighbour across each triangle edge.

pub mod boundary;
pub mod edges;
mod error;
mod fast_hash;
pub mod import;
mod load;
mod orient;
pub mod query;
pub mod smooth;
mod split;
mod weld;

pub use load::{from_raw, load_bytes, load_file, Component, LoadOptions, Units, AUTO_METRES_BELOW};
mod topology;

pub use error::MeshError;

pub use topology::NO_HALF_EDGE;

use glam::DVec3;

/// A triangle mesh with face adjacency.
///
/// Half-edge `h = 3 * f + k` of triangle `f` runs from vertex
/// `triangles[f][k]` to `triangles[f][(k + 1) % 3]`. `opposite[h]` is the
/// half-edge running the other way in the neighbouring triangle, or
/// [`NO_HALF_EDGE`] on the boundary.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Vertex positions, mm.
    pub positions: Vec<DVec3>,
    /// Vertex indices of each triangle, counter-clockwise seen from the tool side.
    pub triangles: Vec<[u32; 3]>,
    /// Unit normal of each triangle, toward the tool side.
    pub normals: Vec<DVec3>,
    /// Twin of each half-edge, or [`NO_HALF_EDGE`].
    pub opposite: Vec<u32>,
    /// [`Mesh::smooth`], fitted on first use (clear it with
    /// `Default::default()` after changing `positions`).
    pub fitted: std::sync::OnceLock<smooth::Smooth>,
}

impl Mesh {
    /// Builds a mesh from welded, manifold, consistently oriented triangles.
    /// Computes normals and adjacency; edges shared by more than two
    /// triangles are left unpaired (boundary).
    pub fn from_triangles(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Mesh {
        let normals = triangles.iter().map(|t| face_normal(&positions, t)).collect();
        let opposite = topology::pair_half_edges(positions.len(), &triangles);
        Mesh { positions, triangles, normals, opposite, fitted: Default::default() }
    }

    /// The smooth surface the mesh samples (vertex normals, edge bulges:
    /// [`smooth::Smooth`]), fitted on the first call.
    pub fn smooth(&self) -> &smooth::Smooth {
        self.fitted.get_or_init(|| smooth::Smooth::fit(self))
    }

    /// An `nx` x `ny` grid of quads mapped by `at(u, v)` with u, v in
    /// [0, 1], two triangles a quad, counter-clockwise in (u, v): a surface
    /// of known shape for tests, examples and benchmarks.
    ///
    /// ```
    /// let plate = mft::mesh::Mesh::from_grid(4, 2, |u, v| glam::DVec3::new(400.0 * u, 200.0 * v, 0.0));
    /// assert_eq!(plate.face_count(), 16);
    /// assert!((plate.area() - 80_000.0).abs() < 1e-9);
    /// ```
    pub fn from_grid(nx: usize, ny: usize, at: impl Fn(f64, f64) -> DVec3) -> Mesh {
        let mut positions = Vec::with_capacity((nx + 1) * (ny + 1));
        for j in 0..=ny {
            for i in 0..=nx {
                positions.push(at(i as f64 / nx as f64, j as f64 / ny as f64));
            }
        }
        let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
        let mut triangles = Vec::with_capacity(2 * nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Mesh::from_triangles(positions, triangles)
    }

    /// Number of triangles.
    pub fn face_count(&self) -> usize {
        self.triangles.len()
    }

    /// The three corner positions of triangle `f`.
    pub fn corners(&self, f: usize) -> [DVec3; 3] {
        let t = self.triangles[f];
        [self.positions[t[0] as usize], self.positions[t[1] as usize], self.positions[t[2] as usize]]
    }

    /// Start and end vertex of half-edge `h`.
    pub fn half_edge_vertices(&self, h: usize) -> (u32, u32) {
        let t = self.triangles[h / 3];
        (t[h % 3], t[(h % 3 + 1) % 3])
    }

    /// The triangle across edge `k` (from corner `k` to corner `k+1`) of
    /// triangle `f`, or `None` on the boundary.
    pub fn neighbour(&self, f: usize, k: usize) -> Option<usize> {
        let o = self.opposite[3 * f + k];
        (o != NO_HALF_EDGE).then_some(o as usize / 3)
    }

    /// Area of triangle `f`, mm².
    pub fn face_area(&self, f: usize) -> f64 {
        let [a, b, c] = self.corners(f);
        0.5 * (b - a).cross(c - a).length()
    }

    /// Total area, mm².
    pub fn area(&self) -> f64 {
        (0..self.face_count()).map(|f| self.face_area(f)).sum()
    }

    /// Axis-aligned bounding box (min, max) of the vertices used by triangles.
    pub fn bounding_box(&self) -> (DVec3, DVec3) {
        bounding_box(self.positions.iter().copied())
    }
}

/// Unit normal of a triangle by the right-hand rule (zero for a degenerate one).
pub fn face_normal(positions: &[DVec3], t: &[u32; 3]) -> DVec3 {
    let a = positions[t[0] as usize];
    let b = positions[t[1] as usize];
    let c = positions[t[2] as usize];
    (b - a).cross(c - a).normalize_or_zero()
}

/// Min and max corners of a set of points; (0, 0) for none.
pub fn bounding_box(points: impl Iterator<Item = DVec3>) -> (DVec3, DVec3) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in points {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    if lo.x > hi.x {
        (DVec3::ZERO, DVec3::ZERO)
    } else {
        (lo, hi)
    }
}

/// Where the tool is: the side of the surface the normals point to.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub enum ToolSide {
    /// The side the area-weighted mean normal already points to.
    MeanNormal,
    /// Normals get a non-negative component along this direction.
    Toward(#[cfg_attr(target_arch = "wasm32", tsify(type = "[number, number, number]"))] DVec3),
}

/// A repaired surface ready for planning: the mesh, its boundary, and what
/// was done to get there.
#[derive(Debug, Clone)]
pub struct Part {
    /// A name for messages and the path file (usually the file name).
    pub name: String,
    pub mesh: Mesh,
    pub boundary: boundary::Boundary,
    /// The file's connected components, largest first, one of them kept.
    pub components: Vec<Component>,
    /// Edges of the file shared by more than two facets (cut open, or gone
    /// with the degenerate facets that made them).
    pub non_manifold_edges: usize,
    /// Repairs made, one sentence each ("welded 27,640 vertices into 4,799").
    pub repairs: Vec<String>,
    /// Things the user should know ("bounding box 1.6 units across: probably metres").
    pub warnings: Vec<String>,
    /// The unit the file was read in (never [`Units::Auto`]).
    pub units: Units,
    /// When [`Units::Auto`] chose metres, the one line that says so.
    pub units_notice: Option<String>,
}
