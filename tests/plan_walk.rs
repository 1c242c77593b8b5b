//! The plane-section walk on meshes of known shape.
mod common;

use common::*;
use glam::DVec3;
use mft::geom::Plane;
use mft::mesh::Mesh;
use mft::plan::walk::{walk_distance, walk_section, SectionEnd, WalkEnd, WalkStart};
use mft::plan::{Location, Surface};

/// A start on the middle of boundary half-edge `h`, cutting perpendicular to it, walking inward.
fn start_on_edge(mesh: &Mesh, h: u32) -> WalkStart {
    let (a, b) = mesh.half_edge_vertices(h as usize);
    let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
    let f = h / 3;
    WalkStart {
        p: 0.5 * (pa + pb),
        at: Location::Face(f),
        plane: Plane::bisecting(pa, pb).unwrap(),
        toward: mesh.normals[f as usize].cross(pb - pa),
    }
}

#[test]
fn walk_on_a_cylinder_lands_at_the_surface_distance_from_the_edge() {
    let (mesh, b, edge) = cylinder_and_minus_60_edge();
    let s = Surface { mesh: &mesh, boundary: &b };
    assert_eq!(edge.len(), 50);
    for &h in &edge {
        for d in [14.7, 100.0, 300.0] {
            let WalkEnd::Reached(l) = walk_distance(s, &start_on_edge(&mesh, h), d, true) else { panic!("no point") };
            let theta = l.p.x.atan2(l.p.z);
            let arc = 400.0 * (theta + std::f64::consts::FRAC_PI_3);
            // Measured on the smooth surface the vertices sample (not on the
            // inscribed facets, whose chords are shorter than the arc).
            assert!((arc - d).abs() < 1e-3 * d, "d {d} arc {arc}");
            let Location::Face(f) = l.at else { panic!("in a hole") };
            assert!(distance_to_face(&mesh, f as usize, l.p) < 1e-6);
            assert_eq!(l.n, mesh.normals[f as usize]);
        }
    }
}

#[test]
fn walk_on_a_plate_is_exact_and_reports_the_far_boundary() {
    let mesh = plate(400.0, 300.0, 23, 17, |_, _| true);
    let b = boundary(&mesh);
    let s = Surface { mesh: &mesh, boundary: &b };
    let edge = edge_where(&mesh, &b, |p| p.x < 1e-9);
    for &h in &edge {
        let st = start_on_edge(&mesh, h);
        let WalkEnd::Reached(l) = walk_distance(s, &st, 123.4, true) else { panic!() };
        assert!((l.p.x - 123.4).abs() < 1e-9 && (l.p.y - st.p.y).abs() < 1e-9);
        assert!((l.dir - DVec3::X).length() < 1e-9);
        match walk_distance(s, &st, 500.0, true) {
            WalkEnd::Boundary { at, length, .. } => {
                assert!((at.x - 400.0).abs() < 1e-9);
                assert!((length - 400.0).abs() < 1e-9);
            }
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn walk_through_vertices_and_along_edges_neither_stalls_nor_branches() {
    // An unjittered grid: a cut along x through a row of vertices runs along edges.
    let mesh = grid((0.0, 100.0, 10), (0.0, 100.0, 10), 0.0, |_, _| true, |u, v| DVec3::new(u, v, 0.0));
    let b = boundary(&mesh);
    let s = Surface { mesh: &mesh, boundary: &b };
    for y in [0.0, 30.0, 50.0, 100.0] {
        // Start at the vertex (0, y) or on the boundary; plane y = const.
        let f = (0..mesh.face_count()).find(|&f| distance_to_face(&mesh, f, DVec3::new(0.0, y, 0.0)) < 1e-12).unwrap();
        let st = WalkStart {
            p: DVec3::new(0.0, y, 0.0),
            at: Location::Face(f as u32),
            plane: Plane::through(DVec3::new(0.0, y, 0.0), DVec3::Y).unwrap(),
            toward: DVec3::X,
        };
        let WalkEnd::Reached(l) = walk_distance(s, &st, 77.0, true) else { panic!("y {y}") };
        assert!(l.p.distance(DVec3::new(77.0, y, 0.0)) < 1e-9, "y {y}: {:?}", l.p);
        // The diagonal cut x = y passes through every diagonal vertex.
        let mut total = 0.0;
        let end = walk_section(
            s,
            &WalkStart {
                p: DVec3::ZERO,
                at: Location::Face(0),
                plane: Plane::through(DVec3::ZERO, DVec3::new(1.0, -1.0, 0.0)).unwrap(),
                toward: DVec3::new(1.0, 1.0, 0.0),
            },
            true,
            |c| {
                total += c.len;
                true
            },
        );
        assert!(matches!(end, SectionEnd::Boundary { .. }));
        assert!((total - 100.0 * 2f64.sqrt()).abs() < 1e-9, "total {total}");
    }
}

#[test]
fn walk_bridges_a_hole_in_line_and_counts_the_gap_as_a_chord() {
    // Hole 100..200 x 100..200 in a 300 x 300 plate.
    let hole = |u: f64, v: f64| !((100.0..200.0).contains(&u) && (100.0..200.0).contains(&v));
    let mesh = grid((0.0, 300.0, 30), (0.0, 300.0, 30), 0.0, hole, |u, v| DVec3::new(u, v, 0.0));
    let b = boundary(&mesh);
    assert_eq!(b.loops.len(), 2);
    let s = Surface { mesh: &mesh, boundary: &b };
    let y = 151.3;
    let f = (0..mesh.face_count()).find(|&f| distance_to_face(&mesh, f, DVec3::new(50.0, y, 0.0)) < 1e-12).unwrap();
    let st = WalkStart {
        p: DVec3::new(50.0, y, 0.0),
        at: Location::Face(f as u32),
        plane: Plane::through(DVec3::new(50.0, y, 0.0), DVec3::Y).unwrap(),
        toward: DVec3::X,
    };
    let WalkEnd::Reached(l) = walk_distance(s, &st, 200.0, true) else { panic!() };
    assert!(l.p.distance(DVec3::new(250.0, y, 0.0)) < 1e-9);
    assert!(matches!(l.at, Location::Face(_)));
    let WalkEnd::Reached(l) = walk_distance(s, &st, 100.0, true) else { panic!() };
    assert!(matches!(l.at, Location::Hole(_)) && l.p.distance(DVec3::new(150.0, y, 0.0)) < 1e-9);
    // Without bridging the hole edge is a boundary.
    let WalkEnd::Boundary { at, .. } = walk_distance(s, &st, 200.0, false) else { panic!() };
    assert!((at.x - 100.0).abs() < 1e-9);
    // Starting inside the hole.
    let st =
        WalkStart { p: DVec3::new(150.0, y, 0.0), at: Location::Hole(l_hole(&b)), plane: st.plane, toward: DVec3::X };
    let WalkEnd::Reached(l) = walk_distance(s, &st, 80.0, true) else { panic!() };
    assert!(l.p.distance(DVec3::new(230.0, y, 0.0)) < 1e-9);
}

fn l_hole(b: &mft::mesh::boundary::Boundary) -> u32 {
    b.loops.iter().position(|l| l.kind == mft::mesh::boundary::LoopKind::Hole).unwrap() as u32
}

#[test]
fn walk_on_a_sphere_follows_a_great_circle_from_a_great_circle_edge() {
    let mesh = sphere(44);
    let b = boundary(&mesh);
    let s = Surface { mesh: &mesh, boundary: &b };
    let t = 35f64.to_radians().tan();
    // Edge x = -t z: plane normal n = (1, 0, t)/|..| through the origin.
    let n = DVec3::new(1.0, 0.0, t).normalize();
    let edge = edge_where(&mesh, &b, |p| (p.x / p.z + t).abs() < 1e-9);
    assert!(!edge.is_empty());
    for &h in &edge {
        for d in [29.4, 250.0] {
            let WalkEnd::Reached(l) = walk_distance(s, &start_on_edge(&mesh, h), d, true) else { panic!() };
            let dist = 600.0 * (n.dot(l.p).abs() / 600.0).asin();
            assert!((dist - d).abs() < 0.5, "d {d} got {dist}");
        }
    }
}
