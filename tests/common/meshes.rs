//! The test surfaces of known shape (`tests/data/README.md`): where they
//! are, loaded with `mft::mesh::load_file`, and reference edges picked by
//! their known shape. The one place that knows where the files are, for the
//! tests, the benches, the example and (by `#[path]`) the bridge's tests.
#![allow(dead_code)]

use glam::DVec3;
use mft::mesh::{load_file, LoadOptions, Part};
use std::path::{Path, PathBuf};

/// The test surface that is the bundled sample, `samples/winglet_holes.stl`,
/// rather than a second copy in `tests/data/`.
pub const SAMPLE: &str = "winglet_holes.stl";

/// Path of a test surface: `tests/data/NAME`, or `samples/NAME` for [`SAMPLE`].
pub fn mesh_path(name: &str) -> PathBuf {
    // This file is compiled into the bridge's tests too, whose crate is `bridge/`.
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let repo = if env!("CARGO_PKG_NAME") == "mft-bridge" { crate_dir.join("..") } else { crate_dir.to_path_buf() };
    repo.join(if name == SAMPLE { "samples" } else { "tests/data" }).join(name)
}

/// The bytes of a test surface, built into the test (the wasm tests have no
/// file system): the same files as [`mesh_path`].
#[macro_export]
macro_rules! mesh_bytes {
    ("winglet_holes.stl") => {
        include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/samples/winglet_holes.stl"))
    };
    ($name:literal) => {
        include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/", $name))
    };
}

/// Loads a test surface with the default options.
pub fn load(name: &str) -> Part {
    load_file(&mesh_path(name), &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// The numbered outer edge most of whose vertices satisfy `on_edge`.
pub fn reference_edge(part: &Part, on_edge: impl Fn(DVec3) -> bool) -> &mft::mesh::boundary::Edge {
    let share = |e: &mft::mesh::boundary::Edge| {
        let on = e.vertices.iter().filter(|&&v| on_edge(part.mesh.positions[v as usize])).count();
        on as f64 / e.vertices.len().max(1) as f64
    };
    let best = part.boundary.edges.iter().max_by(|a, b| share(a).total_cmp(&share(b)));
    let edge = best.unwrap_or_else(|| panic!("{}: no numbered edge", part.name));
    assert!(share(edge) > 0.9, "{}: no edge matches the reference", part.name);
    edge
}

/// The vertices, in order, of [`reference_edge`].
pub fn reference(part: &Part, on_edge: impl Fn(DVec3) -> bool) -> Vec<DVec3> {
    reference_edge(part, on_edge).vertices.iter().map(|&v| part.mesh.positions[v as usize]).collect()
}
