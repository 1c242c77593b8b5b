//! The `mft` command line: plan tool paths on triangle meshes.
//!
//! Each subcommand is a thin layer: it parses arguments into the library's
//! parameter structs, calls the library, and prints or writes the result.
//! Errors print one line naming the file or option and exit with status 2.
// Native only: on wasm32 (where `cargo test --target wasm32` still builds
// the bin) the crate is empty.
#![cfg_attr(target_arch = "wasm32", no_main)]
#![cfg(not(target_arch = "wasm32"))]

mod info;
mod krl;
mod load_args;
mod output;
mod plan_args;
mod plan_cmds;
mod render;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// MFT planner: robot tool paths computed directly on triangle meshes
/// (the Mesh Following Technique of Mineo et al. 2017), with constant
/// spacing measured along the surface and no surface fitting.
#[derive(Parser)]
#[command(name = "mft", version, about, long_about = None, after_help = EXAMPLES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

const EXAMPLES: &str = "Examples:
  mft info part.stl                    describe a mesh: size, components, holes, numbered edges
  mft info scan.ply --units m --json   the same for a scan in metres, as JSON
  mft raster part.stl --edge 1 --step 29.4 -o raster.json
                                       passes 29.4 mm apart along the surface from edge #1
  mft curve part.stl --edge-near 0,500,0 --distance 100 -o curve.json
  mft point part.stl --from 3:800 --from 4:200
  mft spiral part.stl --hole 1 --pitch 100 -o spiral.json
  mft render part.stl --path raster.json -o raster.svg
                                       a picture of the part, its numbered edges and the passes
  mft krl raster.json -o out --csv     a KUKA KRL program (and CSV) for the path in the default cell";

#[derive(Subcommand)]
enum Command {
    /// Describe a mesh: triangles, area, components, boundary loops, numbered edges, repairs.
    Info(info::InfoArgs),
    /// A curve at a surface distance from an edge, extended to the boundary.
    Curve(plan_cmds::CurveArgs),
    /// A raster: passes parallel to an edge at constant spacing along the surface, split at holes.
    Raster(plan_cmds::RasterArgs),
    /// The point at surface distances from two edges.
    Point(plan_cmds::PointArgs),
    /// A spiral of constant pitch along the surface around a point or a hole.
    Spiral(plan_cmds::SpiralArgs),
    /// Draw the part seen from the tool side, its numbered edges, and a path file's passes, as SVG.
    Render(render::RenderArgs),
    /// Link, time and solve a path file for the cell's robot; write a KUKA KRL program.
    Krl(krl::KrlArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info(args) => info::run(&args),
        Command::Curve(args) => plan_cmds::curve(&args),
        Command::Raster(args) => plan_cmds::raster(&args),
        Command::Point(args) => plan_cmds::point(&args),
        Command::Spiral(args) => plan_cmds::spiral(&args),
        Command::Render(args) => render::run(&args),
        Command::Krl(args) => krl::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("mft: {message}");
            ExitCode::from(2)
        }
    }
}
