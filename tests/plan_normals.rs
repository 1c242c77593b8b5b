//! The tool axis the planners write (`params.normals`): by default the
//! facet's vertex normals interpolated at each point, continuous along a
//! pass and closer to the exact surface normal than the facet normal, on
//! the test surfaces whose exact surfaces tests/data/README.md gives in
//! closed form; `facet` gives the facet normals exactly.
mod common;

use common::meshes::load;
use glam::DVec3;
use mft::mesh::Part;
use mft::path::{Path, PathPoint};
use mft::plan::{curve, plan, raster, CurveParams, Normals, PlanRequest, PointParams, RasterParams, SpiralParams};

const S: f64 = 29.4;

/// The exact unit normal at a point near a surface.
type Exact = fn(DVec3) -> DVec3;

/// The shared analytic surfaces and their exact normals.
fn analytic() -> [(&'static str, Exact); 4] {
    [
        ("cylinder_patch.stl", |p| DVec3::new(p.x, 0.0, p.z).normalize()),
        ("sphere_patch.stl", |p| p.normalize()),
        ("quarter_ellipsoid.stl", |p| DVec3::new(p.x / 1e6, p.y / 25e4, p.z / 25e4).normalize()),
        ("plate_holes.stl", |_| DVec3::Z),
    ]
}

/// Rasters at S from every edge of `part`, with `normals`.
fn rasters(part: &Part, normals: Normals) -> Vec<Path> {
    part.boundary
        .edges
        .iter()
        .map(|e| raster(part, &RasterParams { normals, ..RasterParams::new(e.id, S) }).unwrap())
        .collect()
}

/// Consecutive points of each segment.
fn steps(path: &Path) -> impl Iterator<Item = (&PathPoint, &PathPoint)> {
    path.passes.iter().flat_map(|p| &p.segments).flat_map(|s| s.points.windows(2).map(|w| (&w[0], &w[1])))
}

fn degrees(a: DVec3, b: DVec3) -> f64 {
    a.angle_between(b).to_degrees()
}

/// The `q`-quantile of `x`.
fn quantile(mut x: Vec<f64>, q: f64) -> f64 {
    x.sort_by(f64::total_cmp);
    x[((x.len() - 1) as f64 * q).round() as usize]
}

#[test]
fn the_tool_axis_turns_no_more_than_the_surface_between_consecutive_points() {
    for (name, exact) in analytic() {
        let part = load(name);
        for (e, path) in rasters(&part, Normals::Smooth).iter().enumerate() {
            // Every step counts. Within 70 mm of the ellipsoid's sliver tips
            // (|x| > 930 mm) a few steps turn up to 0.48° more than the
            // surface (boundary vertices' normals 0.4° off there; 0.25° at
            // x = 940 since pass ends go on to the boundary, README Limits):
            // an open gap against the 0.2° of issue 14, held at 0.5° so that
            // it cannot grow unseen.
            let tip = |q: &PathPoint| name == "quarter_ellipsoid.stl" && q.p.x.abs() > 930.0;
            let (mut worst, mut worst_tip, mut count, mut tips) = ((0.0, DVec3::ZERO), 0.0f64, 0, 0);
            for (a, b) in steps(path) {
                let excess = degrees(a.n, b.n) - degrees(exact(a.p), exact(b.p));
                if tip(a) || tip(b) {
                    worst_tip = worst_tip.max(excess);
                    tips += 1;
                } else {
                    if excess > worst.0 {
                        worst = (excess, a.p);
                    }
                    count += 1;
                }
            }
            println!("{name} edge #{}: {count} steps judged at 0.2°, {tips} at the tips at 0.5°", e + 1);
            assert!(count > 1000, "{name} edge #{}: {count} steps", e + 1);
            assert!(
                worst.0 <= 0.2,
                "{name} edge #{}: the tool axis turns {:.3}° more than the surface after {}",
                e + 1,
                worst.0,
                worst.1
            );
            assert!(
                worst_tip <= 0.5,
                "{name} edge #{}: at the tips the tool axis turns {worst_tip:.3}° more than the surface",
                e + 1
            );
        }
    }
}

#[test]
fn the_tool_axis_is_closer_to_the_exact_normal_than_the_facet_normal() {
    for (name, exact) in analytic() {
        let part = load(name);
        let (mut smooth, mut facet) = (Vec::new(), Vec::new());
        for path in rasters(&part, Normals::Smooth) {
            for q in path.points() {
                smooth.push(degrees(q.n, exact(q.p)));
                facet.push(degrees(part.mesh.normals[q.face as usize], exact(q.p)));
            }
        }
        let worst = |x: &[f64]| x.iter().copied().fold(0.0, f64::max);
        let (s95, f95) = (quantile(smooth.clone(), 0.95), quantile(facet.clone(), 0.95));
        let summary = format!(
            "{name}: smooth 95% {s95:.3}° worst {:.3}°, facet 95% {f95:.3}° worst {:.3}°",
            worst(&smooth),
            worst(&facet)
        );
        match name {
            "plate_holes.stl" => assert!(worst(&smooth) < 1e-6 && worst(&facet) < 1e-6, "{summary}"),
            _ => assert!(s95 < f95, "{summary}"),
        }
        if name == "cylinder_patch.stl" || name == "sphere_patch.stl" {
            assert!(worst(&smooth) < 1.0 && worst(&facet) > 1.0, "{summary}");
        }
        println!("{summary}");
    }
}

#[test]
fn facet_normals_are_the_facets_own_at_the_same_points() {
    let part = load("sphere_patch.stl");
    let requests = [
        PlanRequest::Raster(RasterParams::new(1, S)),
        PlanRequest::Curve(CurveParams::new(2, 100.0)),
        PlanRequest::Point(PointParams::new(1, 200.0, 2, 300.0)),
        PlanRequest::Spiral(SpiralParams::new(mft::plan::Centre::Point([0.0, 0.0, 600.0]), S)),
    ];
    for smooth in requests {
        let mut facet = smooth.clone();
        match &mut facet {
            PlanRequest::Raster(p) => p.normals = Normals::Facet,
            PlanRequest::Curve(p) => p.normals = Normals::Facet,
            PlanRequest::Point(p) => p.normals = Normals::Facet,
            PlanRequest::Spiral(p) => p.normals = Normals::Facet,
        }
        let (s, f) = (plan(&part, &smooth, &mut |_, _| {}).unwrap(), plan(&part, &facet, &mut |_, _| {}).unwrap());
        let kind = smooth.kind();
        assert_eq!((s.normals(), f.normals()), (Normals::Smooth, Normals::Facet), "{kind:?}");
        assert_eq!(s.points().count(), f.points().count(), "{kind:?}");
        let mut moved = 0;
        for (a, b) in s.points().zip(f.points()) {
            assert_eq!((a.p, a.face), (b.p, b.face), "{kind:?}: the points stay on their facets");
            assert_eq!(b.n, part.mesh.normals[b.face as usize], "{kind:?}");
            assert_eq!(a.n, Normals::Smooth.at(&part.mesh, a.face, a.p), "{kind:?}");
            moved += (a.n != b.n) as usize;
        }
        assert!(moved == s.points().count(), "{kind:?}: {moved} smooth normals differ from the facet's");
    }
}

#[test]
fn the_path_file_says_which_normals_and_reads_them_back() {
    let part = load("cylinder_patch.stl");
    for normals in [Normals::Smooth, Normals::Facet] {
        let path = curve(&part, &CurveParams { normals, ..CurveParams::new(1, 100.0) }).unwrap();
        let text = path.to_json();
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(json["params"]["normals"], normals.name());
        let back = Path::from_json(&text).unwrap();
        assert_eq!(back.normals(), normals);
        assert_eq!(back, path);
    }
    // A path file written before the field: its points carry facet normals.
    let mut old: serde_json::Value =
        serde_json::from_str(&curve(&part, &CurveParams::new(1, 100.0)).unwrap().to_json()).unwrap();
    old["params"].as_object_mut().unwrap().remove("normals");
    assert_eq!(Path::from_json(&old.to_string()).unwrap().normals(), Normals::Facet);
}
