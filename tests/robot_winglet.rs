//! The default cell puts the sample winglet in reach of the KR16 L6-2: the
//! planned rasters at 29.4 mm from edges #1 and #3 (`mft::plan::raster`, as
//! `mft raster --edge N --step 29.4 --krl` plans them), 35 mm standoff, are
//! solved in one configuration with no joint jump and no pose dropped, their
//! links tested against the winglet mesh; from edges #2 and #4 the passes
//! meet the wrist singularity (README, "Limits").

mod common;

use common::meshes::load;
use mft::mesh::Part;
use mft::motion::MotionParams;
use mft::path::Path;
use mft::plan::{raster, RasterParams};
use mft::robot::cell::Cell;
use mft::robot::config::ConfigParams;
use mft::robot::{plan_program, ProgramError, RobotProgram};

fn winglet_raster(part: &Part, edge: usize) -> Path {
    raster(part, &RasterParams::new(edge, 29.4)).unwrap_or_else(|e| panic!("edge #{edge}: {e}"))
}

fn program(part: &Part, path: &Path, motion: &MotionParams) -> Result<RobotProgram, ProgramError> {
    plan_program(path, Some(&part.mesh), &Cell::default_cell(), motion, &ConfigParams::default())
}

/// Checks a program solved from `path`: every path point is a pose, one
/// configuration throughout, no joint jump, A5 clear of the singularity.
fn assert_reached(path: &Path, program: &RobotProgram) {
    let scans = program.poses.iter().filter(|q| q.source.is_some()).count();
    assert_eq!(scans, path.points().count(), "every point is a pose");
    assert!(program.jumps.is_empty(), "joint jumps: {:?}", &program.jumps[..program.jumps.len().min(5)]);
    for q in &program.poses {
        assert_eq!(program.robot.status(&q.joints), program.status, "one configuration throughout");
        assert!(q.joints[4].abs() >= 5.0 && program.robot.within_limits(&q.joints));
    }
}

#[test]
fn default_cell_reaches_the_winglet_raster_from_edge_1_in_one_configuration() {
    let part = load("winglet_holes.stl");
    let path = winglet_raster(&part, 1);
    // The figures BENCHMARKS.md gives ("Rasters on the real scans"): 44
    // passes, 16,615 points, 17,513 poses with the links (smooth normals,
    // the default), since pass ends reach the boundary however far it is.
    assert_eq!((path.passes.len(), path.points().count()), (44, 16615));
    let program = program(&part, &path, &MotionParams::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_reached(&path, &program);
    assert_eq!(program.poses.len(), 17513);
}

#[test]
fn default_cell_reaches_the_winglet_raster_from_edge_3_in_one_configuration() {
    let part = load("winglet_holes.stl");
    let path = winglet_raster(&part, 3);
    let program = program(&part, &path, &MotionParams::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_reached(&path, &program);
}

#[test]
fn from_edges_2_and_4_the_default_tool_meets_the_wrist_singularity() {
    let part = load("winglet_holes.stl");
    for edge in [2, 4] {
        let path = winglet_raster(&part, edge);
        let e = program(&part, &path, &MotionParams::default()).err().unwrap_or_else(|| panic!("edge #{edge} solved"));
        assert!(e.to_string().contains("within the singularity margin"), "edge #{edge}: {e}");
    }
}

#[test]
fn travel_twist_is_reported_not_dropped() {
    // With x along travel the tool turns 180° between snake passes: from
    // edge #1 a pose goes out of reach and the error names it; from edge #3
    // with facet normals every pose is solved and the wrist's turns are
    // reported as jumps (with smooth normals pose 425 is out of reach).
    let part = load("winglet_holes.stl");
    let travel = MotionParams { twist: mft::geom::frames::Twist::Travel, ..MotionParams::default() };
    let e = program(&part, &winglet_raster(&part, 1), &travel).expect_err("edge #1 with the travel twist solved");
    let text = e.to_string();
    assert!(text.starts_with("pass ") && text.contains("cannot be reached"), "{text}");
    let facet = RasterParams { normals: mft::plan::Normals::Facet, ..RasterParams::new(3, 29.4) };
    let path = raster(&part, &facet).unwrap_or_else(|e| panic!("edge #3: {e}"));
    let p = program(&part, &path, &travel).unwrap_or_else(|e| panic!("edge #3 with the travel twist: {e}"));
    assert_eq!(p.poses.iter().filter(|q| q.source.is_some()).count(), path.points().count(), "no pose dropped");
    assert!(!p.jumps.is_empty(), "the half turns between passes are reported as joint jumps");
}
