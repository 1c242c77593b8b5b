//! Robot side timings: OPW inverse kinematics (8 solutions), and the whole
//! `plan_program` (link, time, solve in one configuration) plus KRL writing
//! on a 29.4 mm raster over the winglet's facets with the default cell.

mod common;
#[path = "../tests/common/meshes.rs"]
mod meshes;

use glam::DVec3;
use mft::export::krl::{write_krl, KrlOptions};
use mft::motion::MotionParams;
use mft::path::{MeshRef, Pass, Path, PathKind, PathPoint, Segment};
use mft::robot::cell::Cell;
use mft::robot::config::ConfigParams;
use mft::robot::kinematics::kr16_l6_2;
use mft::robot::plan_program;

/// Facet centroids binned into rows 29.4 mm apart (a raster stand-in),
/// split at gaps, points ≥ 10 mm apart.
fn winglet_raster() -> Path {
    let bytes = std::fs::read(meshes::mesh_path("winglet_holes.stl")).expect("winglet mesh");
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    let f = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as f64;
    let v = |at: usize| DVec3::new(f(at), f(at + 4), f(at + 8));
    let facets: Vec<(DVec3, DVec3)> = (0..n)
        .map(|i| {
            let at = 84 + 50 * i;
            let (a, b, c) = (v(at + 12), v(at + 24), v(at + 36));
            ((a + b + c) / 3.0, (b - a).cross(c - a).normalize())
        })
        .collect();
    let mut passes = Vec::new();
    for r in 0..35 {
        let y = 29.4 * r as f64;
        let mut row: Vec<&(DVec3, DVec3)> = facets.iter().filter(|q| (q.0.y - y).abs() < 4.0).collect();
        row.sort_by(|a, b| a.0.x.total_cmp(&b.0.x));
        let mut segments = vec![Segment::default()];
        for (p, n) in row {
            let last = segments.last().unwrap().points.last().map(|q: &PathPoint| q.p.distance(*p));
            match last {
                Some(d) if d < 10.0 => continue,
                Some(d) if d > 30.0 => segments.push(Segment::default()),
                _ => {}
            }
            segments.last_mut().unwrap().points.push(PathPoint { p: *p, n: *n, face: 0 });
        }
        segments.retain(|s| s.points.len() > 1);
        if !segments.is_empty() {
            passes.push(Pass { kind: None, index: passes.len(), segments });
        }
    }
    Path {
        kind: PathKind::Raster,
        mesh: MeshRef { name: "winglet_holes.stl".into(), triangles: n },
        params: serde_json::json!({}),
        passes,
        toolpath: None,
    }
}

fn main() {
    let robot = kr16_l6_2();
    let poses: Vec<_> = (0..1000)
        .map(|i| {
            let t = i as f64 * 0.001;
            robot.opw.forward(&[20.0 * t, -60.0 + 30.0 * t, 80.0, 10.0, 40.0 + 20.0 * t, 5.0])
        })
        .collect();
    let s =
        common::median_seconds(21, || poses.iter().map(|p| robot.opw.inverse(p)).filter(|s| s[2].is_some()).count());
    common::report("opw inverse, 1000 poses x 8 solutions", 21, s);

    let path = winglet_raster();
    let cell = Cell::default_cell();
    let (m, c) = (MotionParams::default(), ConfigParams::default());
    let program = plan_program(&path, None, &cell, &m, &c).expect("default cell reaches the winglet");
    println!(
        "winglet raster: {} passes, {} poses, cycle time {:.1} s",
        path.passes.len(),
        program.poses.len(),
        program.cycle_time
    );
    let s = common::median_seconds(7, || plan_program(&path, None, &cell, &m, &c).unwrap().poses.len());
    common::report("plan_program winglet (link, time, IK, S choice)", 7, s);
    let s = common::median_seconds(7, || write_krl(&program, &KrlOptions::default()).unwrap().len());
    common::report("write_krl winglet", 7, s);
}
