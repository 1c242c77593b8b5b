//! Resampling a pass on the mesh: between consecutive points, walk the
//! plane through both (containing the mean normal) to collect the mesh-edge
//! crossings, then keep as few points as make every straight segment stay
//! within `tolerance` of the mesh section and no longer than `max_gap`.

use super::walk::{walk_section, SectionEnd, WalkStart};
use super::{Location, Mark, Surface, EPS};
use crate::geom::{closest_on_triangle, distance_to_segment, Plane};
use serde::{Deserialize, Serialize};

/// How densely a pass is written out.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Resample {
    /// Largest distance between consecutive points along a pass, mm.
    pub max_gap: f64,
    /// Largest distance the straight segment between consecutive points may
    /// stray from the mesh, mm.
    pub tolerance: f64,
}

/// The default [`Resample::max_gap`], mm.
pub const DEFAULT_MAX_GAP: f64 = 5.0;

/// The default [`Resample::tolerance`], mm.
pub const DEFAULT_TOLERANCE: f64 = 0.05;

impl Default for Resample {
    fn default() -> Resample {
        Resample { max_gap: DEFAULT_MAX_GAP, tolerance: DEFAULT_TOLERANCE }
    }
}

/// [`DEFAULT_MAX_GAP`], for serde's `default = "..."`.
pub fn default_max_gap() -> f64 {
    DEFAULT_MAX_GAP
}

/// [`DEFAULT_TOLERANCE`], for serde's `default = "..."`.
pub fn default_tolerance() -> f64 {
    DEFAULT_TOLERANCE
}

/// Longest run of dense points one output segment may skip.
const WINDOW: usize = 64;

/// Resamples a run of on-mesh marks (all with `Location::Face`). The run
/// comes back in pieces where the mesh section between two consecutive
/// marks leaves the surface (past a hole's edge): a straight chord there
/// would leave the mesh.
pub fn resample(s: Surface, marks: &[Mark], r: &Resample) -> Vec<Vec<Mark>> {
    resample_with(s, marks, r, &|_, _| {})
}

/// As [`resample`], with `adjust(marks, dense)` called on each piece's
/// marks and mesh-edge crossings before they are thinned.
pub fn resample_with(
    s: Surface,
    marks: &[Mark],
    r: &Resample,
    adjust: &dyn Fn(&[Mark], &mut Vec<Mark>),
) -> Vec<Vec<Mark>> {
    let mut pieces = Vec::new();
    let mut dense = Vec::with_capacity(marks.len() * 4);
    let Some(first) = marks.first() else { return pieces };
    dense.push(*first);
    for w in marks.windows(2) {
        if !connect(s, &w[0], &w[1], &mut dense) {
            // End this piece where the section leaves the mesh, start the
            // next where it comes back (both on the boundary edge).
            if let Some(x) = boundary_toward(s, &w[0], &w[1], &mut dense) {
                dense.push(x);
            }
            adjust(marks, &mut dense);
            pieces.push(thin(s, &dense, r));
            dense.clear();
            let mut back = Vec::new();
            if let Some(x) = boundary_toward(s, &w[1], &w[0], &mut back) {
                back.reverse();
                dense.push(x);
                dense.extend(back.into_iter().filter(|m| m.p.distance(x.p) > EPS));
            }
            dense.push(w[1]);
        }
    }
    adjust(marks, &mut dense);
    pieces.push(thin(s, &dense, r));
    pieces.retain(|p| !p.is_empty());
    pieces
}

/// From `a` along the section toward `b`: the crossings on the way (into
/// `trace`, each on its chord's face) and the point where it leaves the mesh,
/// on the boundary edge's face; `None` if it reaches b's face first.
fn boundary_toward(s: Surface, a: &Mark, b: &Mark, trace: &mut Vec<Mark>) -> Option<Mark> {
    let fa = a.face()?;
    let ab = b.p - a.p;
    let plane = Plane::through(a.p, ab.cross(a.n + b.n))?;
    let start = WalkStart { p: a.p, at: Location::Face(fa), plane, toward: ab };
    let keep = trace.len();
    let len = ab.length();
    let end = walk_section(s, &start, false, |ch| {
        let Location::Face(g) = ch.at else { return false };
        if Some(g) == b.face() || ch.before + ch.len > 2.0 * len + 1.0 {
            return false;
        }
        trace.push(Mark { p: ch.b, at: ch.at, n: s.mesh.normals[g as usize], away: a.away });
        true
    });
    match end {
        SectionEnd::Boundary { at, half_edge, .. } if half_edge != crate::mesh::NO_HALF_EDGE => {
            trace.pop();
            let f = half_edge as usize / 3;
            Some(Mark { p: at, at: Location::Face(f as u32), n: s.mesh.normals[f], away: a.away })
        }
        _ => {
            trace.truncate(keep);
            None
        }
    }
}

/// The marks with every mesh-edge crossing between them inserted. Each
/// inserted mark's face is the triangle holding the chord that ends at it.
/// (Where the section leaves the mesh the straight chord is kept.)
pub fn densify(s: Surface, marks: &[Mark], dense: &mut Vec<Mark>) {
    let Some(first) = marks.first() else { return };
    dense.push(*first);
    for w in marks.windows(2) {
        if !connect(s, &w[0], &w[1], dense) {
            dense.push(w[1]);
        }
    }
}

/// Appends the crossings from `a` to `b` and then `b` itself; `false` (and
/// nothing appended) when the section from `a` leaves the mesh first.
fn connect(s: Surface, a: &Mark, b: &Mark, dense: &mut Vec<Mark>) -> bool {
    let (Some(fa), Some(fb)) = (a.face(), b.face()) else {
        dense.push(*b);
        return true;
    };
    let ab = b.p - a.p;
    let len = ab.length();
    let plane = Plane::through(a.p, ab.cross(a.n + b.n));
    if fa == fb || len < EPS || plane.is_none() {
        dense.push(*b);
        return true;
    }
    let start = WalkStart { p: a.p, at: Location::Face(fa), plane: plane.unwrap(), toward: ab };
    let keep = dense.len();
    let mut found = false;
    let end = walk_section(s, &start, false, |ch| {
        let Location::Face(g) = ch.at else { return false };
        if g == fb {
            found = true;
            return false;
        }
        if ch.before + ch.len > 2.0 * len + 1.0 || (ch.b - b.p).dot(ab) > 1e-6 * len {
            return false;
        }
        dense.push(Mark { p: ch.b, at: ch.at, n: s.mesh.normals[g as usize], away: a.away });
        true
    });
    if !found {
        dense.truncate(keep);
        if let SectionEnd::Boundary { at, .. } = end {
            // Left the mesh before b: broken unless b is that very exit.
            if at.distance(b.p) > 1e-6 {
                return false;
            }
        }
    }
    dense.push(*b);
    true
}

/// Greedy thinning: from each kept point, the furthest dense point within
/// `max_gap` whose chord keeps all points between within `tolerance`;
/// single chords longer than `max_gap` (inside one triangle) are split evenly.
pub fn thin(s: Surface, dense: &[Mark], r: &Resample) -> Vec<Mark> {
    let mut out = Vec::with_capacity(dense.len());
    let Some(first) = dense.first() else { return out };
    out.push(*first);
    let mut i = 0;
    while i + 1 < dense.len() {
        let mut best = i + 1;
        for j in i + 2..dense.len().min(i + 1 + WINDOW) {
            if dense[j].p.distance(dense[i].p) > r.max_gap {
                break;
            }
            let (a, b) = (dense[i].p, dense[j].p);
            if (i + 1..j).all(|k| distance_to_segment(dense[k].p, a, b) <= r.tolerance) {
                best = j;
            } else {
                break;
            }
        }
        let (a, b) = (dense[i], dense[best]);
        let gap = a.p.distance(b.p);
        if gap > r.max_gap {
            split_chord(s, &a, &b, (gap / r.max_gap).ceil() as usize, &mut out);
        }
        if gap > EPS {
            out.push(b);
        }
        i = best;
    }
    out
}

/// Appends `pieces − 1` points evenly spaced between `a` and `b`: on the
/// chord when it lies in one triangle (b's), else along the mesh section.
pub(crate) fn split_chord(s: Surface, a: &Mark, b: &Mark, pieces: usize, out: &mut Vec<Mark>) {
    let Some(fb) = b.face() else { return };
    let [p0, p1, p2] = s.mesh.corners(fb as usize);
    if closest_on_triangle(a.p, p0, p1, p2).distance(a.p) < 1e-9 {
        for k in 1..pieces {
            let p = a.p.lerp(b.p, k as f64 / pieces as f64);
            out.push(Mark { p, at: b.at, n: s.mesh.normals[fb as usize], away: a.away });
        }
        return;
    }
    let (Some(fa), Some(plane)) = (a.face(), Plane::through(a.p, (b.p - a.p).cross(a.n + b.n))) else { return };
    let start = WalkStart { p: a.p, at: Location::Face(fa), plane, toward: b.p - a.p };
    let total = a.p.distance(b.p);
    let mut k = 1;
    walk_section(s, &start, false, |ch| {
        let Location::Face(g) = ch.at else { return false };
        while k < pieces && ch.before + ch.len >= total * k as f64 / pieces as f64 {
            let t = if ch.len > 0.0 { (total * k as f64 / pieces as f64 - ch.before) / ch.len } else { 0.0 };
            out.push(Mark {
                p: ch.a.lerp(ch.b, t.clamp(0.0, 1.0)),
                at: ch.at,
                n: s.mesh.normals[g as usize],
                away: a.away,
            });
            k += 1;
        }
        k < pieces && ch.before < 2.0 * total
    });
}
