//! The bridge streams the planner's fastest sample task as planned: the
//! winglet raster from edge #1 (29.4 mm step, 35 mm standoff, default cell)
//! timed at 300 mm/s on the blended path. With the speed limit raised over
//! the set speed (the default 250 mm/s is KUKA's T1), the bridge's other
//! default limits accept it, it streams to the end with no clamped cycle,
//! and a stretch of it against the simulator puts the robot on every
//! planned pose at its time.

mod common;

#[path = "../../tests/common/meshes.rs"]
mod meshes;

use common::*;
use mft::motion::MotionParams;
use mft::path::Toolpath;
use mft::plan::RasterParams;
use mft::robot::cell::Cell;
use mft::robot::config::ConfigParams;
use mft::robot::plan_program;
use mft_bridge::motion::{Command, Limits, RunState, Streamer, StreamerConfig, Trajectory};
use std::sync::Arc;

/// The bridge's default limits but the speed: 350 mm/s, over the set 300.
fn limits() -> Limits {
    Limits { v_lin: 350.0, ..Limits::default() }
}

/// The 300 mm/s raster's toolpath, as the page sends it (through JSON).
fn raster_300() -> Toolpath {
    let part = meshes::load("winglet_holes.stl");
    let path = mft::plan::raster(&part, &RasterParams::new(1, 29.4)).unwrap();
    let motion = MotionParams { speed: 300.0, ..MotionParams::default() };
    let program =
        plan_program(&path, Some(&part.mesh), &Cell::default_cell(), &motion, &ConfigParams::default()).unwrap();
    serde_json::from_str(&serde_json::to_string(&program.toolpath()).unwrap()).unwrap()
}

#[test]
fn the_300_mm_s_winglet_raster_streams_to_its_end_with_no_clamped_cycle() {
    let toolpath = raster_300();
    let cfg = StreamerConfig { limits: limits(), ..StreamerConfig::default() };
    let tr = Trajectory::from_toolpath(&toolpath).unwrap();
    if let Err(e) = tr.check_limits(&cfg.limits, cfg.dt) {
        panic!("the bridge refuses the raster ({} poses, {:.1} s): {e}", tr.len(), tr.duration());
    }
    // Every cycle of the whole raster, the robot following its command.
    let mut s = Streamer::new(cfg);
    s.begin_session(tr.start());
    let duration = tr.duration();
    s.command(Command::Load(Arc::new(tr))).unwrap();
    s.command(Command::Start).unwrap();
    let cycles = (duration / cfg.dt).ceil() as u64 + 10;
    for k in 0..cycles {
        s.cycle(s.commanded(), 4 * k);
    }
    assert_eq!(s.state(), RunState::Done, "after {cycles} cycles of the {duration:.1} s raster");
    assert_eq!(s.clamped(), 0, "cycles the step limiter cut");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stretch_of_the_raster_runs_against_the_simulator_on_its_planned_poses() {
    // From the start to the end of the second scan (at rest there): two
    // passes and the link between them, about 11 s.
    let full = raster_300();
    let mut rests = full.poses.iter().enumerate().skip(1).filter(|(_, p)| p.v == 0.0).map(|(i, _)| i);
    let end = rests.nth(2).expect("three portions");
    let path = Toolpath { poses: full.poses[..=end].to_vec() };
    let duration = path.poses[end].t - path.poses[0].t;
    let b = bridge_with(|c| c.streamer.limits = limits()).await;
    let p0 = &path.poses[0];
    let cycles = (duration / 0.004) as u64 + 500;
    let mut cfg = mft_bridge::sim::SimConfig::new(b.rsi_addr);
    cfg.cycles = cycles;
    cfg.start = [p0.p[0], p0.p[1], p0.p[2], p0.abc[0], p0.abc[1], p0.abc[2]];
    cfg.record = true;
    cfg.max_late = 1000; // late answers are the load test's subject
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let sim = std::thread::spawn(move || mft_bridge::sim::run(&cfg, &stop).expect("sim runs"));
    run_to_end(&b, load_and_start(&b, &path).await, duration + 10.0).await;
    let t = b.telemetry();
    let r = tokio::task::spawn_blocking(move || sim.join().expect("sim thread")).await.unwrap();
    assert_eq!(t.clamped, 0, "cycles the step limiter cut: {t:?}");
    check_trace_limits(&r.trace, &limits(), 0.004).unwrap();
    let (worst, skipped) = worst_time_error(&path, &r.trace, t.t0_ipoc.expect("path start IPOC"));
    assert!(skipped < path.poses.len() / 10, "{skipped} poses next to late cycles");
    assert!(worst <= 0.05, "worst {worst} mm from a planned pose at its time");
    b.shutdown().await;
}
