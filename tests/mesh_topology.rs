//! Import, repair and topology on the test surfaces, whose shapes are known
//! (tests/data/README.md). The real scans' are in tests/real_scans.rs.
mod common;

use common::meshes::{load, mesh_path};
use common::{assert_consistent, holes};
use glam::DVec3;
use mft::mesh::{load_file, LoadOptions, ToolSide};

#[test]
fn winglet_holes_has_one_outer_loop_three_holes_four_edges() {
    let part = load("winglet_holes.stl");
    assert_eq!(part.components.len(), 1);
    assert_eq!(holes(&part), 3);
    assert_eq!(part.boundary.loops.len(), 4);
    assert_eq!(part.boundary.edges.len(), 4);
    let area_m2 = part.mesh.area() / 1e6;
    assert!((area_m2 - 1.6155).abs() < 1.6155e-3, "area {area_m2} m²");
    assert_consistent(&part);
    // Normals toward +z (the tool side of the test surfaces).
    assert!(mft::mesh::boundary::mean_normal(&part.mesh).z > 0.5);
    // Edge lengths add up to the outer loop and edges chain corner to corner.
    let outer = &part.boundary.loops[part.boundary.outer.unwrap()];
    let sum: f64 = part.boundary.edges.iter().map(|e| e.length).sum();
    assert!((sum - outer.length).abs() < 1e-6);
    let e = &part.boundary.edges;
    for i in 0..e.len() {
        assert_eq!(e[i].end, e[(i + 1) % e.len()].start);
        assert_eq!(e[i].id, i + 1);
    }
}

#[test]
fn edge_one_starts_at_the_lowest_corner_and_edges_run_counter_clockwise() {
    let part = load("plate_holes.stl");
    let e = &part.boundary.edges;
    assert_eq!(e.len(), 4);
    let corners: Vec<DVec3> = e.iter().map(|e| e.start).collect();
    let want = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(800.0, 0.0, 0.0),
        DVec3::new(800.0, 500.0, 0.0),
        DVec3::new(0.0, 500.0, 0.0),
    ];
    for (c, w) in corners.iter().zip(want) {
        assert!(c.distance(w) < 1e-3, "corner {c} expected {w}");
    }
    for (edge, len) in e.iter().zip([800.0, 500.0, 800.0, 500.0]) {
        assert!((edge.length - len).abs() < 1e-3, "edge #{} is {} mm", edge.id, edge.length);
    }
    assert_eq!(holes(&part), 2);
}

#[test]
fn scan_gives_the_same_topology_and_says_what_it_repaired() {
    let clean = load("winglet_holes.stl");
    let scan = load("winglet_scan.stl");
    assert_eq!(scan.mesh.face_count(), clean.mesh.face_count());
    assert_eq!(scan.mesh.positions.len(), clean.mesh.positions.len());
    assert_eq!(holes(&scan), 3);
    assert_eq!(scan.boundary.edges.len(), 4);
    assert_eq!(scan.components.len(), 5, "the part and four debris facets");
    assert!(scan.components.iter().filter(|c| c.kept).all(|c| c.id == 1));
    assert_consistent(&scan);
    let said = scan.repairs.join("; ");
    for word in ["welded", "zero-area", "flipped 3", "kept component 1 of 5"] {
        assert!(said.contains(word), "repairs should mention {word:?}: {said}");
    }
    for (a, b) in scan.boundary.edges.iter().zip(&clean.boundary.edges) {
        assert!(a.start.distance(b.start) < 1.0, "edge #{} starts at {} vs {}", a.id, a.start, b.start);
        assert!((a.length - b.length).abs() < 1.0);
    }
}

#[test]
fn known_surfaces_have_their_known_edges() {
    let cyl = load("cylinder_patch.stl");
    assert_eq!(cyl.boundary.edges.len(), 4);
    let arc = 400.0 * 2.0 * std::f64::consts::FRAC_PI_3; // θ from -60° to 60° at r = 400
    let mut lengths: Vec<f64> = cyl.boundary.edges.iter().map(|e| e.length).collect();
    lengths.sort_by(f64::total_cmp);
    assert!((lengths[0] - arc).abs() < 0.5 && (lengths[1] - arc).abs() < 0.5, "{lengths:?}");
    assert!((lengths[3] - 1000.0).abs() < 1e-3);

    let ell = load("quarter_ellipsoid.stl");
    assert_eq!(ell.boundary.edges.len(), 2, "two half-ellipses meeting at the tips");
    assert!(ell.boundary.edges[0].start.distance(DVec3::new(-1000.0, 0.0, 0.0)) < 1.0);

    let sphere = load("sphere_patch.stl");
    assert_eq!(sphere.boundary.edges.len(), 4);
    for e in &sphere.boundary.edges {
        for &v in &e.vertices {
            let r = sphere.mesh.positions[v as usize].length();
            assert!((r - 600.0).abs() < 1e-3);
        }
    }
}

#[test]
fn tool_side_turns_the_normals() {
    let down = LoadOptions { tool_side: ToolSide::Toward(-DVec3::Z), ..LoadOptions::default() };
    let part = load_file(&mesh_path("plate_holes.stl"), &down).unwrap();
    assert!(part.mesh.normals.iter().all(|n| n.z < -0.999));
    assert!(part.repairs.iter().any(|r| r.contains("reversed")));
    // Edges still run counter-clockwise seen from the (new) tool side.
    let e = &part.boundary.edges;
    let turn = (e[0].end - e[0].start).cross(e[1].end - e[1].start);
    assert!(turn.z < 0.0);
}

#[test]
fn choosing_a_component_that_does_not_exist_is_an_error() {
    let opts = LoadOptions { component: Some(9), ..LoadOptions::default() };
    let err = load_file(&mesh_path("winglet_scan.stl"), &opts).unwrap_err().to_string();
    assert!(err.contains("component") && err.contains("5 components"), "{err}");
    let small = LoadOptions { component: Some(2), ..LoadOptions::default() };
    let debris = load_file(&mesh_path("winglet_scan.stl"), &small).unwrap();
    assert_eq!(debris.mesh.face_count(), 1);
}
