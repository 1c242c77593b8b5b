//! Spirals (Fig. 9b): constant pitch along the surface, split at holes.
mod common;

use common::*;
use glam::DVec3;
use mft::plan::spiral::{spiral, spiral_pass, Centre, SpiralParams};
use mft::plan::{PlanError, Surface};
use std::f64::consts::TAU;

/// For points around `b` in the plane z = 0: (r − P θ / 2π) mod P is the
/// same for every point of an Archimedean spiral of pitch P. Returns the
/// largest circular deviation from the middle point's value.
fn archimedes_deviation(points: &[DVec3], b: DVec3, pitch: f64) -> f64 {
    let phase = |p: DVec3| {
        let v = p - b;
        let theta = v.y.atan2(v.x).rem_euclid(TAU);
        (v.truncate().length() - pitch * theta / TAU).rem_euclid(pitch)
    };
    let c0 = phase(points[points.len() / 2]);
    points
        .iter()
        .map(|&p| {
            let d = (phase(p) - c0).rem_euclid(pitch);
            d.min(pitch - d)
        })
        .fold(0.0, f64::max)
}

#[test]
fn spiral_on_a_plate_keeps_its_pitch_and_reaches_the_boundary() {
    let mesh = plate(600.0, 400.0, 31, 21, |_, _| true);
    let b = boundary(&mesh);
    let s = Surface { mesh: &mesh, boundary: &b };
    let c = DVec3::new(250.0, 180.0, 0.0);
    let mut p = SpiralParams::new(Centre::Point([250.0, 180.0, 0.3]), 40.0);
    p.start = 5.0;
    let pass = spiral_pass(s, &p).unwrap();
    assert_on_mesh(&mesh, std::slice::from_ref(&pass));
    let pts: Vec<DVec3> = pass.segments.iter().flat_map(|g| &g.points).map(|q| q.p).collect();
    let far = pts.iter().map(|q| q.distance(c)).fold(0.0, f64::max);
    assert!(far > 380.0, "reaches {far}");
    // The extensions to the boundary leave the spiral; measure inside r < 170.
    let inner: Vec<DVec3> = pts.iter().copied().filter(|q| q.distance(c) < 170.0).collect();
    assert!(inner.len() > 100);
    let dev = archimedes_deviation(&inner, c, 40.0);
    assert!(dev < 0.1, "deviation {dev}");
    // Consecutive points at most max_gap apart.
    for g in &pass.segments {
        for w in g.points.windows(2) {
            assert!(w[0].p.distance(w[1].p) <= 5.0 + 1e-9);
        }
    }
    // Points on the outer boundary end the segments that leave the plate.
    assert!(pass.segments.len() > 2);
}

#[test]
fn spiral_around_a_hole_starts_beyond_it_and_bridges_in_line() {
    let hole = |u: f64, v: f64| !((250.0..350.0).contains(&u) && (150.0..250.0).contains(&v));
    let mesh = grid((0.0, 600.0, 60), (0.0, 400.0, 40), 0.0, hole, |u, v| DVec3::new(u, v, 0.0));
    let b = boundary(&mesh);
    assert_eq!(b.loops.len(), 2);
    let s = Surface { mesh: &mesh, boundary: &b };
    let pass = spiral_pass(s, &SpiralParams::new(Centre::Hole(1), 30.0)).unwrap();
    assert_on_mesh(&mesh, std::slice::from_ref(&pass));
    let c = DVec3::new(300.0, 200.0, 0.0);
    let pts: Vec<DVec3> = pass.segments.iter().flat_map(|g| &g.points).map(|q| q.p).collect();
    for q in &pts {
        let (dx, dy) = ((q.x - 300.0).abs(), (q.y - 200.0).abs());
        assert!(dx >= 50.0 - 1e-6 || dy >= 50.0 - 1e-6, "point in the hole {q:?}");
    }
    let inner: Vec<DVec3> = pts.iter().copied().filter(|q| q.distance(c) < 190.0).collect();
    assert!(inner.len() > 100);
    // The segment ends on the hole's edge are extrapolated along the end
    // direction: 0.15 mm.
    let dev = archimedes_deviation(&inner, c, 30.0);
    assert!(dev < 0.15, "deviation {dev}");
}

#[test]
fn spiral_on_a_sphere_has_constant_pitch_along_great_circles() {
    let mesh = sphere(44);
    let b = boundary(&mesh);
    let s = Surface { mesh: &mesh, boundary: &b };
    let top = DVec3::new(0.0, 0.0, 600.0);
    let mut p = SpiralParams::new(Centre::Point(top.to_array()), 50.0);
    p.angles_per_turn = 90;
    let pass = spiral_pass(s, &p).unwrap();
    assert_on_mesh(&mesh, std::slice::from_ref(&pass));
    // Geodesic distance from the pole grows by one pitch per turn: its phase
    // against the azimuth is the same at every point (within the chordal error).
    let pts: Vec<DVec3> = pass.segments.iter().flat_map(|g| &g.points).map(|q| q.p).collect();
    let phase = |q: DVec3| {
        let g = 600.0 * (q.normalize().dot(DVec3::Z)).clamp(-1.0, 1.0).acos();
        let theta = q.y.atan2(q.x).rem_euclid(TAU);
        (g, (g - 50.0 * theta / TAU).rem_euclid(50.0))
    };
    let inner: Vec<(f64, f64)> = pts.iter().map(|&q| phase(q)).filter(|(g, _)| *g > 20.0 && *g < 250.0).collect();
    assert!(inner.len() > 100);
    let c0 = inner[0].1;
    for (g, c) in &inner {
        let d = (c - c0).rem_euclid(50.0);
        assert!(d.min(50.0 - d) < 0.5, "at {g}: phase {c} vs {c0}");
    }
}

#[test]
fn spiral_names_bad_parameters() {
    let mesh = plate(100.0, 100.0, 5, 5, |_, _| true);
    let part = part("plate", mesh.clone(), boundary(&mesh));
    let e = spiral(&part, &SpiralParams::new(Centre::Point([50.0, 50.0, 0.0]), 0.0)).unwrap_err();
    assert_eq!(e.to_string(), "pitch: must be a finite number greater than 0 (got 0)");
    let e = spiral(&part, &SpiralParams::new(Centre::Point([50.0, 50.0, 7.0]), 10.0)).unwrap_err();
    assert!(
        matches!(e, PlanError::CentreOffMesh { .. }) && e.to_string().starts_with("centre: (50, 50, 7) is 7.000 mm"),
        "{e}"
    );
    let e = spiral(&part, &SpiralParams::new(Centre::Hole(1), 10.0)).unwrap_err();
    assert_eq!(e.to_string(), "centre: there is no hole #1 (the part has 0 holes)");
    let path = spiral(&part, &SpiralParams::new(Centre::Point([50.0, 50.0, 0.0]), 10.0)).unwrap();
    assert!(path.to_json().contains("\"kind\":\"spiral\""));
    let json = r#"{"centre":{"hole":2},"pitch":100}"#;
    let p: SpiralParams = serde_json::from_str(json).unwrap();
    assert_eq!(p.centre, Centre::Hole(2));
    assert_eq!(p.angles_per_turn, 180);
}
