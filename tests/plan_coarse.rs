//! Rasters on coarse meshes of shapes that are not among the test surfaces:
//! facets as wide as the step or wider, sagging up to about 1.5 mm under
//! the surface they sample, jittered like a scan's. The spacing between
//! passes (3D, from each point to the pass before, where a perpendicular
//! foot exists) must hold as on the test surfaces (tests/data).

mod common;

use common::{grid, spacing_errors};
use glam::DVec3;
use mft::mesh::import::RawMesh;
use mft::mesh::{from_raw, LoadOptions, Mesh, Part};
use mft::plan::raster::{raster_passes, PassKind};
use mft::plan::{RasterParams, Surface};
use std::f64::consts::{FRAC_PI_2, PI};

const S: f64 = 29.4;

fn part_of(name: &str, m: Mesh) -> Part {
    from_raw(&RawMesh { positions: m.positions, triangles: m.triangles }, name, &LoadOptions::default()).unwrap()
}

/// For each boundary edge: the share of spacing samples within 0.5% of
/// the step and the worst error, mm.
fn spacing_from_every_edge(part: &Part) -> Vec<(f64, f64)> {
    assert!(part.boundary.edges.len() >= 2, "{}: {} edges", part.name, part.boundary.edges.len());
    part.boundary
        .edges
        .iter()
        .map(|e| {
            let r = raster_passes(Surface::from(part), &e.half_edges, &RasterParams::new(e.id, S)).unwrap();
            assert!(r.kinds.iter().filter(|k| **k == PassKind::Regular).count() >= 5, "{} edge #{}", part.name, e.id);
            let errs = spacing_errors(&r);
            assert!(errs.len() > 500, "{} edge #{}: {} samples", part.name, e.id, errs.len());
            let within = errs.iter().filter(|&&x| x < 0.005 * S).count() as f64 / errs.len() as f64;
            (within, errs.iter().copied().fold(0.0, f64::max))
        })
        .collect()
}

#[test]
fn coarse_cylinder_and_saddle_keep_the_spacing_everywhere() {
    // Radius 150, facets about 26 x 50 mm (sag 0.6 mm).
    let cylinder = grid(
        (-1.0, 1.0, 10),
        (0.0, 600.0, 12),
        0.6,
        |_, _| true,
        |t, y| DVec3::new(150.0 * t.sin(), y, 150.0 * t.cos()),
    );
    // z = (x² − y²)/800 over 600 x 600, facets about 40 mm.
    let saddle = grid(
        (-300.0, 300.0, 15),
        (-300.0, 300.0, 15),
        0.6,
        |_, _| true,
        |x, y| DVec3::new(x, y, (x * x - y * y) / 800.0),
    );
    for part in [part_of("cylinder r 150", cylinder), part_of("saddle", saddle)] {
        for (edge, (within, worst)) in spacing_from_every_edge(&part).into_iter().enumerate() {
            assert!(
                within == 1.0 && worst < 0.005 * S,
                "{} edge #{}: {:.2}% within 0.5%, worst {worst:.3} mm",
                part.name,
                edge + 1,
                100.0 * within
            );
        }
    }
}

#[test]
fn coarse_torus_and_ellipsoid_keep_the_spacing_but_at_a_few_points() {
    // A torus patch (R 500, r 180), facets about 78 x 43 mm (sag 1.1 mm),
    // and the test ellipsoid's shape meshed half as finely (sag 2 mm at
    // the tips). A few isolated points are off by up to 2%: on the torus
    // where the parallel curves focus into cusps on its outer equator
    // (positive curvature, 560 mm from the edge), on the ellipsoid near
    // the tips (notes/plan-decisions.md).
    let torus = grid(
        (-0.8, 0.8, 14),
        (-1.2, 1.2, 10),
        0.6,
        |_, _| true,
        |u, v| DVec3::new((500.0 + 180.0 * v.cos()) * u.cos(), (500.0 + 180.0 * v.cos()) * u.sin(), 180.0 * v.sin()),
    );
    let ellipsoid = grid(
        (0.02, PI - 0.02, 28),
        (0.0, FRAC_PI_2, 14),
        0.6,
        |_, _| true,
        |t, p| DVec3::new(1000.0 * t.cos(), 500.0 * t.sin() * p.cos(), 500.0 * t.sin() * p.sin()),
    );
    for part in [part_of("torus patch", torus), part_of("coarse ellipsoid", ellipsoid)] {
        for (edge, (within, worst)) in spacing_from_every_edge(&part).into_iter().enumerate() {
            assert!(
                within >= 0.995 && worst < 1.0,
                "{} edge #{}: {:.2}% within 0.5%, worst {worst:.3} mm",
                part.name,
                edge + 1,
                100.0 * within
            );
        }
    }
}
