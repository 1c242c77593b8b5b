//! Shared test meshes loaded with `mft::mesh::load_file`, and reference
//! edges picked by their known shape.
#![allow(dead_code)]

use glam::DVec3;
use mft::mesh::{load_file, LoadOptions, Part};

/// Path of a shared test mesh.
pub fn shared(name: &str) -> std::path::PathBuf {
    std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/meshes")).join(name)
}

/// Loads a shared mesh with the default options.
pub fn load(name: &str) -> Part {
    load_file(&shared(name), &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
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
