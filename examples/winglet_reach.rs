//! The reach benchmark of issue 14 (figures in BENCHMARKS.md, "Reach on the
//! winglet"): on the sample winglet in the default cell, 35 mm standoff, at
//! 100 and 300 mm/s, the rasters at 29.4 mm from each edge, the curves at
//! 50 mm from each edge and the spirals (pitch 29.4 mm) around each hole,
//! solved with each spin; one row a plan, spin and speed: whether every pose
//! is reached, the configuration, the least |A5|, joint jumps, moves over a
//! rated speed, poses near the singularity or a limit, and the cycle time.
//!
//! `cargo run --release --example winglet_reach [free|follow|fixed:DEG ...]`
//! (default: free and fixed:0); `PLANS=spiral` keeps the plans whose name
//! holds that text.

use mft::geom::frames::Spin;
use mft::mesh::{load_file, LoadOptions};
use mft::motion::MotionParams;
use mft::plan::{plan, PlanRequest};
use mft::robot::cell::Cell;
use mft::robot::config::ConfigParams;
use mft::robot::plan_program;
use mft::robot::reach::ReachStatus;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let spins: Vec<Spin> = match std::env::args().skip(1).map(|a| a.parse()).collect::<Result<Vec<Spin>, _>>()? {
        s if s.is_empty() => vec![Spin::Free, Spin::Fixed(0.0)],
        s => s,
    };
    let mesh = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/winglet_holes.stl");
    let part = load_file(std::path::Path::new(mesh), &LoadOptions::default())?;
    let mut plans: Vec<(String, serde_json::Value)> = Vec::new();
    for edge in 1..=4 {
        plans.push((format!("raster #{edge}"), serde_json::json!({"kind": "raster", "edge": edge, "step": 29.4})));
    }
    for edge in 1..=4 {
        plans.push((format!("curve #{edge}"), serde_json::json!({"kind": "curve", "edge": edge, "distance": 50})));
    }
    for hole in 1..=3 {
        plans.push((
            format!("spiral hole {hole}"),
            serde_json::json!({"kind": "spiral", "centre": {"hole": hole}, "pitch": 29.4}),
        ));
    }
    println!("| plan | spin | speed mm/s | poses | reached | S | least abs A5 ° | jumps | over rated speed | near singularity | near limit | cycle s |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let only = std::env::var("PLANS").unwrap_or_default();
    for (name, request) in plans.iter().filter(|(name, _)| name.contains(&only)) {
        let request: PlanRequest = serde_json::from_value(request.clone())?;
        let path = plan(&part, &request, &mut |_, _| {})?;
        for &spin in &spins {
            for speed in [100.0, 300.0] {
                let motion = MotionParams { speed, ..MotionParams::default() };
                let config = ConfigParams { spin, ..ConfigParams::default() };
                match plan_program(&path, Some(&part.mesh), &Cell::default_cell(), &motion, &config) {
                    Ok(p) => {
                        let a5 = p.poses.iter().map(|q| q.joints[4].abs()).fold(f64::INFINITY, f64::min);
                        let count = |s: ReachStatus| p.reach.poses.iter().filter(|r| r.status == s).count();
                        if std::env::var_os("DETAIL").is_some() {
                            eprintln!("{name} {spin} {speed}: jumps {:?} overspeed {:?}", p.jumps, p.axis_overspeed);
                        }
                        println!(
                            "| {name} | {spin} | {speed} | {} | yes | {} | {a5:.1} | {} | {} | {} | {} | {:.1} |",
                            p.poses.len(),
                            p.status,
                            p.jumps.len(),
                            p.axis_overspeed.len(),
                            count(ReachStatus::NearSingularity),
                            count(ReachStatus::NearLimit),
                            p.cycle_time
                        );
                    }
                    Err(e) => {
                        let text = e.to_string();
                        let short: String = text.chars().take(90).collect();
                        println!("| {name} | {spin} | {speed} | | no: {short}… | | | | | | | |");
                    }
                }
            }
        }
    }
    Ok(())
}
