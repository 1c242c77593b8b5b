//! The default cell puts the sample winglet in reach of the KR16 L6-2: a
//! raster at 29.4 mm over the winglet's facets, 35 mm standoff, is solved
//! in one configuration with no joint jump and no pose dropped, its links
//! tested against the winglet mesh.

mod common;

use common::meshes::{load, mesh_path};
use glam::DVec3;
use mft::motion::MotionParams;
use mft::path::{MeshRef, Pass, Path, PathKind, PathPoint, Segment};
use mft::robot::cell::Cell;
use mft::robot::config::ConfigParams;
use mft::robot::plan_program;

/// Facet centroids and unit normals of a binary STL (test-only reader).
fn stl_facets(file: &std::path::Path) -> Vec<(DVec3, DVec3)> {
    let bytes = std::fs::read(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    let f = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as f64;
    let v = |at: usize| DVec3::new(f(at), f(at + 4), f(at + 8));
    (0..n)
        .map(|i| {
            let at = 84 + 50 * i;
            let (a, b, c) = (v(at + 12), v(at + 24), v(at + 36));
            let normal = (b - a).cross(c - a).normalize();
            ((a + b + c) / 3.0, normal)
        })
        .collect()
}

/// A raster stand-in until the planners land: facets binned into rows
/// `step` apart across y, each row sorted along x and thinned to points at
/// least `spacing` apart. Points and normals are the facets' own.
fn facet_raster(facets: &[(DVec3, DVec3)], step: f64, spacing: f64) -> Path {
    let y_max = facets.iter().map(|f| f.0.y).fold(f64::MIN, f64::max);
    let rows = (y_max / step).floor() as usize + 1;
    let mut passes = Vec::new();
    for r in 0..rows {
        let y = r as f64 * step;
        let mut row: Vec<&(DVec3, DVec3)> = facets.iter().filter(|f| (f.0.y - y).abs() < 4.0).collect();
        row.sort_by(|a, b| a.0.x.total_cmp(&b.0.x));
        let mut segments: Vec<Segment> = Vec::new();
        let mut points: Vec<PathPoint> = Vec::new();
        for (p, n) in row {
            match points.last() {
                Some(q) if q.p.distance(*p) < spacing => continue,
                // A gap (a hole or the boundary's notch) splits the pass.
                Some(q) if q.p.distance(*p) > 3.0 * spacing => {
                    segments.push(Segment { points: std::mem::take(&mut points) });
                }
                _ => {}
            }
            points.push(PathPoint { p: *p, n: *n, face: 0 });
        }
        segments.push(Segment { points });
        segments.retain(|s| s.points.len() > 1);
        if !segments.is_empty() {
            passes.push(Pass { kind: None, index: passes.len(), segments });
        }
    }
    Path {
        kind: PathKind::Raster,
        mesh: MeshRef { name: "winglet_holes.stl".into(), triangles: facets.len() },
        params: serde_json::json!({"step": step}),
        passes,
        toolpath: None,
    }
}

#[test]
fn default_cell_reaches_the_winglet_raster_in_one_configuration() {
    let facets = stl_facets(&mesh_path("winglet_holes.stl"));
    let path = facet_raster(&facets, 29.4, 20.0);
    assert!(path.passes.len() > 30, "the raster covers the part ({} passes)", path.passes.len());
    let cell = Cell::default_cell();
    // Links are tested against the winglet itself.
    let part = load("winglet_holes.stl");
    let program = plan_program(&path, Some(&part.mesh), &cell, &MotionParams::default(), &ConfigParams::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let scans = program.poses.iter().filter(|q| q.source.is_some()).count();
    assert_eq!(scans, path.points().count(), "every point is a pose");
    assert!(program.jumps.is_empty(), "joint jumps: {:?}", &program.jumps[..program.jumps.len().min(5)]);
    for q in &program.poses {
        assert_eq!(program.robot.status(&q.joints), program.status, "one configuration throughout");
        assert!(q.joints[4].abs() >= 5.0 && program.robot.within_limits(&q.joints));
    }
}

#[test]
fn travel_twist_is_reported_not_dropped() {
    // With x along travel the tool turns 180° between snake passes; whatever
    // the outcome, every pose is either solved or named in the error.
    let facets = stl_facets(&mesh_path("winglet_holes.stl"));
    let path = facet_raster(&facets, 29.4, 20.0);
    let params = MotionParams { twist: mft::geom::frames::Twist::Travel, ..MotionParams::default() };
    match plan_program(&path, None, &Cell::default_cell(), &params, &ConfigParams::default()) {
        Ok(p) => {
            println!("travel twist: S={} jumps={}", p.status, p.jumps.len());
            assert_eq!(p.poses.iter().filter(|q| q.source.is_some()).count(), path.points().count());
        }
        Err(e) => {
            println!("travel twist: {e}");
            assert!(e.to_string().contains("pass "), "{e}");
        }
    }
}
