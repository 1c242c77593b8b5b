//! The plane-section walk (paper §3, Figs. 5–6): from a point on the mesh,
//! follow the section of the mesh by a cutting plane (Eqs. 1–3) triangle to
//! triangle through the half-edge twins; its length is measured in panels
//! on the smooth surface over the facets ([`SectionLength`]), and the point
//! at the distance asked for is interpolated on the last chord.
//!
//! Degenerate cuts (the plane through a vertex or along an edge) are
//! resolved by classifying each vertex once as `signed distance >= 0`: every
//! triangle the plane meets then has exactly two cut edges and neighbours
//! agree on the edge they share, so the walk never branches or stalls.
//! Holes are bridged: leaving through a hole's boundary edge, the walk jumps
//! along the plane to the nearest crossing of that hole's loop ahead and
//! goes on there; the gap counts as its straight chord.

use super::lift;
use super::measure::SectionLength;
use super::{Location, Surface, EPS};
use crate::geom::Plane;
use crate::mesh::boundary::LoopKind;
use crate::mesh::NO_HALF_EDGE;
use glam::DVec3;

/// Where a walk starts and which way it goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkStart {
    /// The start point: on the plane, and on `at` (a face, or the gap of a hole).
    pub p: DVec3,
    pub at: Location,
    /// The cutting plane.
    pub plane: Plane,
    /// A direction pointing the way to walk (the uncovered side); only its
    /// component in the plane matters.
    pub toward: DVec3,
}

/// One straight piece of the section: inside triangle `at`, or across a hole gap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chord {
    pub a: DVec3,
    pub b: DVec3,
    pub at: Location,
    /// Length walked before `a`, mm.
    pub before: f64,
    /// `|b − a|`, mm.
    pub len: f64,
    /// The half-edge `b` lies on.
    pub edge: u32,
}

/// Why a section walk ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SectionEnd {
    /// The visitor asked to stop.
    Stopped,
    /// The walk left the mesh through boundary half-edge `half_edge` at `at`
    /// (the outer boundary, or any boundary when not bridging).
    Boundary { at: DVec3, half_edge: u32, length: f64 },
    /// The section closed on itself (a tube) after `length` mm.
    Closed { length: f64 },
    /// The start is not on a face the plane cuts, or the step bound was hit.
    Lost,
}

/// Follows the section of `plane` from `start`, calling `visit` for each
/// chord in walking order until it returns `false` or the walk ends.
/// With `bridge`, hole gaps are crossed (chords with `at = Location::Hole`).
pub fn walk_section(s: Surface, start: &WalkStart, bridge: bool, mut visit: impl FnMut(&Chord) -> bool) -> SectionEnd {
    // A plane lying along the start face's edge (e.g. along a boundary) cuts
    // none of its edges with the `>= 0` rule; the flipped plane does.
    let mut plane = start.plane;
    if let Location::Face(f) = start.at {
        let cut = Cut { s, plane };
        if (3 * f as usize..3 * f as usize + 3).all(|h| cut.crossing(h).is_none()) {
            plane = Plane { normal: -plane.normal, d: -plane.d };
        }
    }
    let cut = Cut { s, plane };
    let Some(mut dir) = start.plane.project_direction(start.toward).try_normalize() else {
        return SectionEnd::Lost;
    };
    let mut c = start.p;
    let mut walked = 0.0;
    let mut emit = |a: DVec3, (edge, b): (usize, DVec3), at: Location, walked: &mut f64, dir: &mut DVec3| -> bool {
        let len = a.distance(b);
        let go = visit(&Chord { a, b, at, before: *walked, len, edge: edge as u32 });
        *walked += len;
        if len > EPS {
            *dir = (b - a) / len;
        }
        go
    };
    // The half-edge we are leaving the current face through.
    let (mut h_out, first_face) = match start.at {
        Location::Face(f) => {
            let Some((h, x)) = cut.exit_from_interior(f as usize, c, dir) else {
                return SectionEnd::Lost;
            };
            if !emit(c, (h, x), Location::Face(f), &mut walked, &mut dir) {
                return SectionEnd::Stopped;
            }
            c = x;
            (h, f as usize)
        }
        Location::Hole(l) => {
            let Some((hb, y)) = cut.jump(l, c, dir) else {
                return SectionEnd::Boundary { at: c, half_edge: NO_HALF_EDGE, length: 0.0 };
            };
            if !emit(c, (hb, y), Location::Hole(l), &mut walked, &mut dir) {
                return SectionEnd::Stopped;
            }
            c = y;
            let g = hb / 3;
            let (h, x) = cut.exit_after_entry(hb);
            if !emit(c, (h, x), Location::Face(g as u32), &mut walked, &mut dir) {
                return SectionEnd::Stopped;
            }
            c = x;
            (h, g)
        }
    };
    let max_steps = 2 * s.mesh.face_count() + 64;
    for _ in 0..max_steps {
        let o = s.mesh.opposite[h_out];
        let entry = if o != NO_HALF_EDGE {
            o as usize
        } else {
            let hole = if bridge { cut.hole_of(h_out) } else { None };
            let Some(l) = hole else {
                return SectionEnd::Boundary { at: c, half_edge: h_out as u32, length: walked };
            };
            let Some((hb, y)) = cut.jump(l, c, dir) else {
                return SectionEnd::Boundary { at: c, half_edge: h_out as u32, length: walked };
            };
            if !emit(c, (hb, y), Location::Hole(l), &mut walked, &mut dir) {
                return SectionEnd::Stopped;
            }
            c = y;
            hb
        };
        let g = entry / 3;
        if g == first_face {
            return SectionEnd::Closed { length: walked };
        }
        let (h, x) = cut.exit_after_entry(entry);
        if !emit(c, (h, x), Location::Face(g as u32), &mut walked, &mut dir) {
            return SectionEnd::Stopped;
        }
        c = x;
        h_out = h;
    }
    SectionEnd::Lost
}

/// Where a walk of a given length ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WalkEnd {
    /// The point at exactly the distance asked for.
    Reached(Landing),
    /// The boundary came first, after `length` mm.
    Boundary { at: DVec3, half_edge: u32, length: f64 },
    /// The section closed on itself before the distance.
    Closed { length: f64 },
    /// The walk could not start (or went astray).
    Lost,
}

/// The point a walk reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landing {
    pub p: DVec3,
    /// The face it lies on, or the hole whose gap it falls in.
    pub at: Location,
    /// The face's unit normal (in a gap: the last face's).
    pub n: DVec3,
    /// The unit direction of travel on arrival.
    pub dir: DVec3,
    /// The first hole gap met: walked length where it begins and where it
    /// ends (the end may lie past the point when the point falls in the gap).
    pub gap: Option<(f64, f64)>,
}

/// Longest panel of a walk's [`SectionLength`] measure, mm.
pub const MAX_PANEL: f64 = 50.0;

/// Walks `distance` mm along the section from `start` and interpolates the
/// point at exactly that length (paper §3: "a point that is exactly at the
/// set distance is calculated through interpolation"). Lengths, here and in
/// the returned ends and gaps, are [`SectionLength`]'s, in panels of at most
/// `distance` (and [`MAX_PANEL`]), measured on the smooth surface over the
/// facets ([`lift`]).
pub fn walk_distance(s: Surface, start: &WalkStart, distance: f64, bridge: bool) -> WalkEnd {
    let mut landing = None;
    let mut last_n = match start.at {
        Location::Face(f) => s.mesh.normals[f as usize],
        Location::Hole(_) => DVec3::ZERO,
    };
    let mut gap: Option<(f64, f64)> = None;
    let smooth = s.mesh.smooth();
    let mut measure = SectionLength::new(start.p, lifted(s, start.at, start.p), distance.min(MAX_PANEL));
    let end = walk_section(s, start, bridge, |ch| {
        measure.advance(ch.b, ch.len, lift::on_edge(s.mesh, smooth, ch.edge as usize, ch.b));
        match ch.at {
            Location::Face(f) => last_n = s.mesh.normals[f as usize],
            Location::Hole(_) if gap.is_none() => gap = Some((measure.length_before(), measure.length())),
            Location::Hole(_) => {}
        }
        if measure.upper_bound() < distance {
            return true;
        }
        let (before, measured) = (measure.length_before(), measure.length());
        if measured < distance {
            return true;
        }
        let t = landing_parameter(s, &mut measure, ch, before, measured, distance);
        let dir = if ch.len > 0.0 { (ch.b - ch.a) / ch.len } else { start.toward.normalize_or_zero() };
        landing = Some(Landing { p: ch.a.lerp(ch.b, t), at: ch.at, n: last_n, dir, gap });
        false
    });
    match (landing, end) {
        (Some(l), _) => WalkEnd::Reached(l),
        (None, SectionEnd::Boundary { at, half_edge, .. }) => {
            WalkEnd::Boundary { at, half_edge, length: measure.length() }
        }
        (None, SectionEnd::Closed { .. }) => WalkEnd::Closed { length: measure.length() },
        (None, _) => WalkEnd::Lost,
    }
}

/// `p`, at `at`, lifted onto the smooth surface (a bridged point as it is).
pub fn lifted(s: Surface, at: Location, p: DVec3) -> DVec3 {
    match at {
        Location::Face(f) => lift::in_facet(s.mesh, s.mesh.smooth(), f as usize, p),
        Location::Hole(_) => p,
    }
}

/// Where along chord `ch` (measured `before` at its start and `measured`
/// at its end) the measured length is `distance`. The bulge a panel adds
/// to its chord grows as the cube of its length (s³/24R² on an arc), so
/// the straight interpolation along the chord is off by about ¾ of the
/// panel's bulge times (chord / panel)²; where that is over 1e-4 of the
/// walk (facets about as wide as a walk on a tight curve) a few secant
/// steps on the length measured to the point correct it.
fn landing_parameter(
    s: Surface,
    measure: &mut SectionLength,
    ch: &Chord,
    before: f64,
    measured: f64,
    distance: f64,
) -> f64 {
    let (mut t0, mut l0, mut t1, mut l1) = (0.0, before, 1.0, measured);
    let mut t = if l1 > l0 { ((distance - l0) / (l1 - l0)).clamp(0.0, 1.0) } else { 0.0 };
    let (base, start) = measure.last_panel();
    let panel = measured - base;
    let bulge = panel - start.distance(ch.b);
    let off = 0.75 * bulge * (ch.len / panel.max(EPS)).powi(2);
    if off <= 1e-4 * distance || !matches!(ch.at, Location::Face(_)) {
        return t;
    }
    for _ in 0..3 {
        let p = ch.a.lerp(ch.b, t);
        let l = measure.length_ending_at(p, t * ch.len, lifted(s, ch.at, p));
        if (l - distance).abs() <= 1e-6 * distance {
            break;
        }
        // Keep the two nearest the target on either side.
        if l < distance {
            (t0, l0) = (t, l);
        } else {
            (t1, l1) = (t, l);
        }
        if l1 <= l0 {
            break;
        }
        t = (t0 + (distance - l0) / (l1 - l0) * (t1 - t0)).clamp(t0, t1);
    }
    t
}

/// A plane cutting a surface: vertex sides and edge crossings.
struct Cut<'a> {
    s: Surface<'a>,
    plane: Plane,
}

impl Cut<'_> {
    /// The side of vertex `v`: `true` when its signed distance is >= 0.
    fn side(&self, v: u32) -> bool {
        self.plane.signed_distance(self.s.mesh.positions[v as usize]) >= 0.0
    }

    /// Where the plane crosses half-edge `h`, if its ends are on different
    /// sides. Computed from the lower-numbered vertex, so both twins agree.
    fn crossing(&self, h: usize) -> Option<DVec3> {
        let (a, b) = self.s.mesh.half_edge_vertices(h);
        let (u, w) = if a < b { (a, b) } else { (b, a) };
        let (pu, pw) = (self.s.mesh.positions[u as usize], self.s.mesh.positions[w as usize]);
        let (su, sw) = (self.plane.signed_distance(pu), self.plane.signed_distance(pw));
        if (su >= 0.0) == (sw >= 0.0) {
            return None;
        }
        Some(pu + (pw - pu) * (su / (su - sw)))
    }

    /// From `c` inside face `f`, the cut edge lying furthest along `dir`.
    fn exit_from_interior(&self, f: usize, c: DVec3, dir: DVec3) -> Option<(usize, DVec3)> {
        let mut best: Option<(usize, DVec3, f64)> = None;
        for h in 3 * f..3 * f + 3 {
            if let Some(x) = self.crossing(h) {
                let score = (x - c).dot(dir);
                if best.is_none_or(|b| score > b.2) {
                    best = Some((h, x, score));
                }
            }
        }
        best.map(|(h, x, _)| (h, x))
    }

    /// Entering a face through cut half-edge `entry`, the other cut edge and its crossing.
    fn exit_after_entry(&self, entry: usize) -> (usize, DVec3) {
        let (g, k) = (entry / 3, entry % 3);
        let t = self.s.mesh.triangles[g];
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        let exit_k = if self.side(t[k2]) == self.side(t[k]) { k1 } else { k2 };
        let h = 3 * g + exit_k;
        let x = self.crossing(h).unwrap_or_else(|| self.s.mesh.positions[t[exit_k] as usize]);
        (h, x)
    }

    /// The hole loop boundary half-edge `h` belongs to, if any.
    fn hole_of(&self, h: usize) -> Option<u32> {
        let b = self.s.boundary;
        let l = *b.loop_of_half_edge.get(h)?;
        (b.loops.get(l as usize)?.kind == LoopKind::Hole).then_some(l)
    }

    /// Across the gap of hole loop `l` from `c` going along `dir`: the nearest
    /// crossing of the plane with the loop ahead, and its boundary half-edge.
    fn jump(&self, l: u32, c: DVec3, dir: DVec3) -> Option<(usize, DVec3)> {
        let lp = self.s.boundary.loops.get(l as usize)?;
        let mut best: Option<(usize, DVec3, f64)> = None;
        for &h in &lp.half_edges {
            let Some(y) = self.crossing(h as usize) else { continue };
            if (y - c).dot(dir) <= EPS {
                continue;
            }
            let d2 = y.distance_squared(c);
            if best.is_none_or(|b| d2 < b.2) {
                best = Some((h as usize, y, d2));
            }
        }
        best.map(|(h, y, _)| (h, y))
    }
}
