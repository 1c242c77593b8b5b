//! Plane-slicer baseline on the test surfaces at 29.4 mm: passes, spacing
//! error against the step (3D distance between neighbouring passes),
//! coverage within step/2, and timings; the MFT raster from every edge of
//! the same meshes, measured the same way; plus the closest-point index speed.
//!
//! `cargo bench --bench baseline`

mod common;
#[path = "../tests/common/meshes.rs"]
mod meshes;

use common::{median_seconds, report};
use glam::DVec3;
use mft::baseline::slicer::{across_direction, slice_raster, SlicerParams};
use mft::mesh::Mesh;
use mft::plan::metrics::{coverage, spacing_errors, spacing_samples, spacing_stats, MeshIndex};
use mft::plan::{raster, RasterParams};

const STEP: f64 = 29.4;

type OnEdge = fn(DVec3) -> bool;

fn main() {
    let cases: [(&str, &str, OnEdge, Option<DVec3>); 8] = [
        ("cylinder_patch.stl", "edge θ = −60°", |p| p.x < -346.0, None),
        ("quarter_ellipsoid.stl", "z = 0 arc, best-fit across", |p| p.z.abs() < 1e-3, None),
        ("quarter_ellipsoid.stl", "z = 0 arc, planes z = c", |p| p.z.abs() < 1e-3, Some(DVec3::Z)),
        ("sphere_patch.stl", "edge x/z = −tan 35°", |p| p.x / p.z < -0.6995, None),
        ("plate_holes.stl", "edge x = 0", |p| p.x.abs() < 1e-3, None),
        ("winglet_holes.stl", "edge x = 0", |p| p.x.abs() < 1e-3, None),
        ("winglet_holes.stl", "edge x = 1600", |p| p.x > 1600.0 - 1e-3, None),
        ("winglet_scan.stl", "edge x = 0", |p| p.x.abs() < 0.2, None),
    ];
    println!("| mesh | reference | plane normal | passes | spacing samples | max |error| (mm) | mean |error| (mm) | worst at | coverage r = S/2 | slice (ms) | metrics (ms) |");
    println!("|---|---|---|---:|---:|---:|---:|---|---:|---:|---:|");
    for (name, label, on_edge, direction) in cases {
        let part = meshes::load(name);
        let mesh = &part.mesh;
        let reference = meshes::reference(&part, on_edge);
        let params = SlicerParams { step: STEP, first: None, direction };
        let normal = direction.unwrap_or_else(|| across_direction(mesh, &reference).expect("reference"));
        let passes = slice_raster(mesh, &reference, &params).expect("slicer");
        let slice_s = median_seconds(5, || slice_raster(mesh, &reference, &params));
        let stats = spacing_errors(&passes, STEP);
        let cov = coverage(mesh, &passes, STEP / 2.0);
        let metric_s = median_seconds(3, || (spacing_errors(&passes, STEP), coverage(mesh, &passes, STEP / 2.0)));
        let worst =
            stats.worst.map_or("-".into(), |w| format!("({:.0}, {:.0}, {:.0})", w.point.x, w.point.y, w.point.z));
        println!(
            "| {name} | {label} | ({:.3}, {:.3}, {:.3}) | {} | {} | {:.2} | {:.2} | {worst} | {:.1} % | {:.2} | {:.1} |",
            normal.x, normal.y, normal.z, passes.len(), stats.count, stats.max_abs_error, stats.mean_abs_error,
            100.0 * cov, slice_s * 1e3, metric_s * 1e3
        );
    }
    println!();
    mft_beside();
    println!();
    index_speed(&meshes::load("winglet_holes.stl").mesh);
}

/// The MFT raster from every edge of the same meshes, measured the same
/// way (regular passes against the regular pass before; coverage by every pass).
fn mft_beside() {
    println!(
        "| mesh | edge | MFT passes | spacing samples | max |error| (mm) | within 0.5 % of S | coverage r = S/2 |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for name in [
        "cylinder_patch.stl",
        "quarter_ellipsoid.stl",
        "sphere_patch.stl",
        "plate_holes.stl",
        "winglet_holes.stl",
        "winglet_scan.stl",
    ] {
        let part = meshes::load(name);
        for edge in 1..=part.boundary.edges.len() {
            let path = raster(&part, &RasterParams::new(edge, STEP)).expect("raster");
            let samples = spacing_samples(&path.passes, STEP);
            let stats = spacing_stats(&samples);
            let within =
                samples.iter().filter(|s| s.error.abs() <= 0.005 * STEP).count() as f64 / samples.len().max(1) as f64;
            let cov = coverage(&part.mesh, &path.passes, STEP / 2.0);
            println!(
                "| {name} | #{edge} | {} | {} | {:.2} | {:.1} % | {:.1} % |",
                path.passes.len(),
                stats.count,
                stats.max_abs_error,
                100.0 * within,
                100.0 * cov
            );
        }
    }
}

/// 100k closest-point queries on the winglet (9211 triangles): points
/// within ±20 mm of the surface along its normals (path points, standoffs,
/// chord samples), and points anywhere in the bounding box grown by 50 mm.
fn index_speed(mesh: &Mesh) {
    let (lo, hi) = mesh.bounding_box();
    let mut seed = 1u64;
    let mut rnd = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let near: Vec<DVec3> = (0..100_000)
        .map(|_| {
            let f = ((rnd() * mesh.face_count() as f64) as usize).min(mesh.face_count() - 1);
            let [a, b, c] = mesh.corners(f);
            let (mut u, mut v) = (rnd(), rnd());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            a + (b - a) * u + (c - a) * v + mesh.normals[f] * (40.0 * rnd() - 20.0)
        })
        .collect();
    let pad = DVec3::splat(50.0);
    let anywhere: Vec<DVec3> =
        (0..100_000).map(|_| lo - pad + (hi - lo + 2.0 * pad) * DVec3::new(rnd(), rnd(), rnd())).collect();
    let build = median_seconds(5, || MeshIndex::new(mesh));
    report("MeshIndex::new winglet_holes (9211 tri)", 5, build);
    let index = MeshIndex::new(mesh);
    let t = median_seconds(3, || near.iter().map(|q| index.distance(*q)).sum::<f64>());
    report("100k closest_point, within 20 mm of the surface", 3, t);
    let t = median_seconds(3, || anywhere.iter().map(|q| index.distance(*q)).sum::<f64>());
    report("100k closest_point, anywhere in bbox + 50 mm", 3, t);
}
