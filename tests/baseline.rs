//! The baselines on surfaces of known shape: slicer passes lie on the mesh;
//! on a plane the slicer's spacing and coverage are exact; on the cylinder
//! its spacing error is what the exact geometry predicts; polyfit recovers
//! a low-order polynomial surface from a mesh.

mod common;

use common::meshes::{load, reference};
use glam::DVec3;
use mft::baseline::polyfit::{fit_height, HeightAxis};
use mft::baseline::slicer::{across_direction, slice_raster, SlicerParams};
use mft::mesh::Mesh;
use mft::path::Pass;
use mft::plan::metrics::{coverage, spacing_errors, spacing_samples, MeshIndex};

fn all_points(passes: &[Pass]) -> impl Iterator<Item = DVec3> + '_ {
    passes.iter().flat_map(|p| &p.segments).flat_map(|s| &s.points).map(|q| q.p)
}

const STEP: f64 = 29.4;

#[test]
fn slicer_passes_lie_on_the_mesh() {
    for (name, on_edge) in [
        ("cylinder_patch.stl", Box::new(|p: DVec3| p.x < -346.0) as Box<dyn Fn(DVec3) -> bool>),
        ("quarter_ellipsoid.stl", Box::new(|p: DVec3| p.z.abs() < 1e-3)),
        ("winglet_holes.stl", Box::new(|p: DVec3| p.x.abs() < 1e-3)),
    ] {
        let part = load(name);
        let reference = reference(&part, on_edge);
        let mesh = &part.mesh;
        let passes =
            slice_raster(mesh, &reference, &SlicerParams { step: STEP, first: None, direction: None }).unwrap();
        assert!(passes.len() > 5, "{name}: {} passes", passes.len());
        let index = MeshIndex::new(mesh);
        for p in all_points(&passes) {
            assert!(index.distance(p) < 1e-6, "{name}: {p} is {} off the mesh", index.distance(p));
        }
        // Each point's triangle holds it.
        for q in passes.iter().flat_map(|p| &p.segments).flat_map(|s| &s.points) {
            let [a, b, c] = mesh.corners(q.face as usize);
            let on = mft::plan::metrics::closest_point_on_triangle(q.p, a, b, c);
            assert!(on.distance(q.p) < 1e-6, "{name}: point not on its face {}", q.face);
        }
    }
}

/// A tilted plane of `w` x `h` mm spanned by unit vectors `u`, `v` from `o`,
/// triangulated on an irregular (jittered) grid.
fn tilted_plane(o: DVec3, u: DVec3, v: DVec3, w: f64, h: f64, nx: usize, ny: usize) -> Mesh {
    let mut seed = 99u64;
    let mut rnd = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut positions = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let (mut a, mut b) = (i as f64, j as f64);
            if i > 0 && i < nx {
                a += 0.4 * rnd();
            }
            if j > 0 && j < ny {
                b += 0.4 * rnd();
            }
            positions.push(o + u * (a * w / nx as f64) + v * (b * h / ny as f64));
        }
    }
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut triangles = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::from_triangles(positions, triangles)
}

#[test]
fn slicer_on_a_plane_has_exact_spacing_and_full_coverage() {
    // A 10-step-wide strip, tilted in space; reference = its edge along u.
    let u = DVec3::new(1.0, 0.2, 0.3).normalize();
    let v = u.cross(DVec3::new(0.1, -0.4, 1.0)).normalize();
    let (w, h) = (700.0, 10.0 * STEP);
    let o = DVec3::new(50.0, -20.0, 10.0);
    let mesh = &tilted_plane(o, u, v, w, h, 31, 17);
    let reference = [o, o + u * w];
    let across = across_direction(mesh, &reference).unwrap();
    assert!(across.distance(v) < 1e-9, "across {across} v {v}");
    let passes = slice_raster(mesh, &reference, &SlicerParams { step: STEP, first: None, direction: None }).unwrap();
    assert_eq!(passes.len(), 10);
    let stats = spacing_errors(&passes, STEP);
    assert!(stats.count > 9 * 20, "only {} spacing samples", stats.count);
    assert!(stats.max_abs_error < 1e-9, "spacing error {}", stats.max_abs_error);
    let c = coverage(mesh, &passes, STEP / 2.0);
    assert!(c > 0.999 && c <= 1.0, "coverage {c}");
}

#[test]
fn slicer_spacing_on_the_cylinder_follows_the_exact_geometry() {
    // Planes x = c_k across the edge θ = −60° of the r = 400 cylinder. On
    // the exact surface pass k is the line θ_k = asin(c_k / r); neighbouring
    // lines are 2r·sin(Δθ/2) apart in space and r·Δθ along the surface.
    let r = 400.0;
    let part = load("cylinder_patch.stl");
    let mesh = &part.mesh;
    let reference = reference(&part, |p| p.x < -346.0);
    let across = across_direction(mesh, &reference).unwrap();
    assert!(across.angle_between(DVec3::X) < 1e-2, "across {across}");
    let params = SlicerParams { step: STEP, first: None, direction: Some(DVec3::X) };
    let passes = slice_raster(mesh, &reference, &params).unwrap();
    let theta = |pass: &Pass| (pass.segments[0].points[0].p.x / r).asin();
    let samples = spacing_samples(&passes, STEP);
    let sag = 1.0; // facets are ~20 mm: chord sag and sampling well under 1 mm
    let mut worst_exact = 0.0f64;
    for s in &samples {
        let dtheta = theta(&passes[s.pass]) - theta(&passes[s.pass - 1]);
        let chord = 2.0 * r * (dtheta / 2.0).sin();
        let arc = r * dtheta;
        assert!((s.distance - chord).abs() < sag, "pass {}: measured {} exact {chord}", s.pass, s.distance);
        assert!(arc >= chord && arc - chord < 0.1);
        worst_exact = worst_exact.max((arc - STEP).abs());
    }
    let stats = spacing_errors(&passes, STEP);
    assert!((stats.max_abs_error - worst_exact).abs() < sag);
    // The slicer's spacing is exact only where the surface faces the planes' normal.
    assert!(worst_exact > STEP / 2.0, "worst arc-length error {worst_exact}");
}

#[test]
fn polyfit_recovers_a_polynomial_mesh() {
    // A mesh whose vertices lie on a cubic z = f(x, y): the order-3 fit is exact.
    let f = |p: DVec3| 40.0 + 0.05 * p.x - 0.1 * p.y + 2e-4 * p.x * p.y - 1e-6 * p.y.powi(3);
    let flat = tilted_plane(DVec3::ZERO, DVec3::X, DVec3::Y, 800.0, 500.0, 20, 12);
    let points: Vec<DVec3> = flat.positions.iter().map(|p| DVec3::new(p.x, p.y, f(*p))).collect();
    for order in [3, 6] {
        let q = fit_height(&points, order, HeightAxis::Z).unwrap().quality(&points);
        assert!(q.max_error < 1e-6, "order {order}: {}", q.max_error);
    }
}

#[test]
fn slicer_splits_passes_at_holes_and_keeps_planar_spacing() {
    // plate_holes is the plane z = 0 with two holes: passes across a hole
    // have two segments, in travel order, and the spacing stays exact.
    let part = load("plate_holes.stl");
    let reference = reference(&part, |p| p.x.abs() < 1e-3);
    let params = SlicerParams { step: STEP, first: None, direction: None };
    let passes = slice_raster(&part.mesh, &reference, &params).unwrap();
    let split: Vec<&Pass> = passes.iter().filter(|p| p.segments.len() > 1).collect();
    assert!(!split.is_empty(), "no pass crosses a hole");
    let travel = (reference[reference.len() - 1] - reference[0]).normalize();
    for pass in &split {
        for pair in pass.segments.windows(2) {
            let end = pair[0].points.last().unwrap().p;
            let start = pair[1].points[0].p;
            assert!((start - end).dot(travel) > 0.0, "segments out of travel order");
        }
    }
    let stats = spacing_errors(&passes, STEP);
    assert!(stats.count > 500);
    assert!(stats.max_abs_error < 1e-3, "planar spacing error {}", stats.max_abs_error);
}
