//! Levelling a pass between its offset points (paper §3: the points are
//! joined along the mesh; here the joins keep the spacing too).
//!
//! Two consecutive offset points lie at their distance from the reference;
//! the mesh section joining them crosses mesh edges, and where the facets
//! sag by different amounts (a coarse mesh of a curved part: up to 1.5 mm
//! on the shared ellipsoid's tips) those crossings sit higher or lower
//! than the points, and so nearer to or further from the reference, by up
//! to 0.2 mm at a 29.4 mm step. Each crossing slides along its mesh edge to
//! the distance interpolated between the two points'. Consecutive
//! crossings stay on the edges of one facet, so the pass stays on the mesh;
//! points added inside a facet (a chord longer than the largest gap) slide
//! within it. The distance is to the reference as it is (the points of the
//! previous pass, not the simplified polyline the loop tests use), found by
//! following the nearest segment along it from point to point.

use crate::geom::{closest_on_triangle, distance_to_segment, root_on_segment};
use crate::plan::resample::split_chord;
use crate::plan::{Mark, Surface};
use glam::DVec3;

/// The reference as it is (not simplified), each line continued past its
/// ends as the ends' slide does, and the offset distance.
pub(crate) struct Level<'a> {
    /// The lines, each with its end rays' far points before and after it.
    lines: &'a [Vec<DVec3>],
    /// Each line's sharp vertices (turning by more than 30°), in order.
    sharp: Vec<Vec<usize>>,
    d: f64,
}

/// A crossing nearer its distance than this share of `d` is left alone.
const CLOSE_ENOUGH: f64 = 5e-4;

/// A crossing further from its distance than this share of `d` is left
/// alone too: levelling evens out facet sag, not a wrong point.
const TOO_FAR: f64 = 0.05;

/// Facets over which the surface turns by less than this (radians, 2.3°)
/// sag too little to level. A point sunk δ in a facet that turns by θ,
/// `d` from the reference, is about δ·d/2R nearer to it, and δ is at most
/// `L²/8R` for a facet `L` wide on a radius R: θ²·d/16, under
/// [`CLOSE_ENOUGH`]` · d` for θ under 5°. Half that is taken: on the shared
/// ellipsoid points on facets turning 2.3–5° still strayed by 0.14 mm,
/// where the previous pass ran through deeper sag.
const MIN_TURN: f32 = 0.04;

/// How many stretches between marks at either end of a piece are levelled
/// wherever they lie: the extensions to the boundary and the ends slid
/// along it bend the pass, and the next one, there.
const ENDS: usize = 3;

/// A mark whose followed foot puts it further than this share of `d` from
/// its distance has its foot looked for afresh.
const TRAIL: f64 = 0.01;

/// How many segments to either side [`Level::descend`] looks at.
const LOOK: usize = 3;

/// How many segments from a point's foot a sharp vertex of the reference
/// may be for the nearest point to jump past it.
const CORNER_REACH: usize = 64;

/// Vertices turning more than this (cos 30°) are sharp.
const COS_SHARP: f64 = 0.866;

/// Where a point's nearest reference point lies: line and segment.
#[derive(Debug, Clone, Copy)]
struct Foot {
    line: usize,
    seg: usize,
}

impl<'a> Level<'a> {
    /// Levelling from `lines` (each with its end rays' far points before
    /// and after it) for an offset at `d`.
    pub(crate) fn new(lines: &'a [Vec<DVec3>], d: f64) -> Level<'a> {
        let sharp = lines
            .iter()
            .map(|l| {
                (1..l.len().saturating_sub(1))
                    .filter(|&i| {
                        let (u, v) = (l[i] - l[i - 1], l[i + 1] - l[i]);
                        u.dot(v) < COS_SHARP * u.length() * v.length()
                    })
                    .collect()
            })
            .collect();
        Level { lines, sharp, d }
    }

    /// Levels `dense`, the marks of a pass (`marks`, which `dense` holds in
    /// order) and the mesh-edge crossings between them. Between two marks
    /// whose stretch needs it (some facet there turns by more than
    /// [`MIN_TURN`], or it is one of the [`ENDS`]) chords longer than
    /// `max_gap` are split first, then each point slides to the distance
    /// from the reference interpolated between the two marks': a crossing
    /// along its mesh edge, a point inside a facet across the pass there.
    pub(crate) fn level(&self, s: Surface, marks: &[Mark], dense: &mut Vec<Mark>, max_gap: f64) {
        // A piece of a resampled run holds a stretch of the marks in order,
        // from wherever its first mark is (after a split, not the first).
        let mut at_marks = Vec::with_capacity(marks.len());
        let mut next: Option<usize> = None;
        for (i, m) in dense.iter().enumerate() {
            let found = match next {
                Some(k) => (marks.get(k).is_some_and(|q| q.p == m.p)).then_some(k),
                None if i < 64 => marks.iter().position(|q| q.p == m.p),
                None => break,
            };
            if let Some(k) = found {
                at_marks.push(i);
                next = Some(k + 1);
            }
        }
        let turns = &s.mesh.smooth().turns;
        let sags = |m: &Mark| m.face().is_some_and(|f| turns[f as usize] > MIN_TURN);
        let windows = at_marks.len().saturating_sub(1);
        let wanted: Vec<bool> = at_marks
            .windows(2)
            .enumerate()
            .map(|(i, w)| i < ENDS || i + ENDS >= windows || dense[w[0]..=w[1]].iter().any(sags))
            .collect();
        if !wanted.contains(&true) {
            return;
        }
        let mut out = Vec::with_capacity(dense.len() + 16);
        out.extend_from_slice(&dense[..at_marks[0]]);
        let mut foot = None;
        for (w, wanted) in at_marks.windows(2).zip(wanted) {
            if !wanted {
                out.extend_from_slice(&dense[w[0]..w[1]]);
                continue;
            }
            let mut piece = dense[w[0]..=w[1]].to_vec();
            split_long_chords(s, &mut piece, max_gap);
            self.level_between_marks(s, &mut piece, &mut foot);
            out.extend_from_slice(&piece[..piece.len() - 1]);
        }
        out.extend_from_slice(&dense[at_marks[at_marks.len() - 1]..]);
        *dense = out;
    }

    /// Slides the points between `piece`'s first and last (two marks) to
    /// the distance interpolated between the marks'. `foot` is where the
    /// nearest reference point was last, followed from point to point; a
    /// search of the whole reference finds it where there is none yet or
    /// the trail is lost: further than the grid would look from a point,
    /// or, from a mark (which lies about `d` from the reference), more than
    /// [`TRAIL`] of `d` off.
    fn level_between_marks(&self, s: Surface, piece: &mut [Mark], foot: &mut Option<Foot>) {
        let limit = 1.15 * self.d;
        let locate = |foot: &mut Option<Foot>, p: DVec3, off: f64| -> Option<f64> {
            if let Some(f) = foot.as_mut() {
                let d = self.follow(f, p);
                if d < limit && (d - self.d).abs() <= off {
                    return Some(d);
                }
            }
            let (d, found) = self.nearest(p);
            *foot = Some(found);
            (d < limit).then_some(d)
        };
        let (mark, point) = (TRAIL * self.d, f64::INFINITY);
        let n = piece.len();
        let Some(da) = locate(foot, piece[0].p, mark) else { return };
        let feet: Vec<Option<(f64, Foot)>> =
            piece[1..n - 1].iter().map(|m| locate(foot, m.p, point).zip(*foot)).collect();
        let Some(db) = locate(foot, piece[n - 1].p, mark) else { return };
        let (a, b) = (piece[0].p, piece[n - 1].p);
        let ab = b - a;
        for (m, found) in piece[1..n - 1].iter_mut().zip(feet) {
            let Some((d0, f)) = found else { continue };
            let u = ((m.p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
            let target = da + (db - da) * u;
            let off = (d0 - target).abs();
            if off <= CLOSE_ENOUGH * self.d || off > TOO_FAR * self.d {
                continue;
            }
            let distance = |p: DVec3| self.near(f, p) - target;
            if let Some(p) = slide(s, m, ab, d0 - target, &distance) {
                m.p = p;
            }
        }
    }

    /// The distance from `p` to the reference line of `foot`, moving the
    /// foot to the nearest segment: downhill along the line, and past a
    /// sharp vertex near it onto the other arm (inside a concave corner the
    /// nearest point jumps from one arm to the other).
    fn follow(&self, foot: &mut Foot, p: DVec3) -> f64 {
        let mut best = self.descend(foot, p);
        let (line, seg) = (foot.line, foot.seg);
        let sharp = &self.sharp[line];
        let from = sharp.partition_point(|&c| c + CORNER_REACH < seg);
        let near = sharp[from..].iter().take_while(|&&c| c <= seg + CORNER_REACH);
        for &c in near.take(4) {
            // Segment c starts at vertex c: the arm after it, or the one before.
            let mut other = Foot { line, seg: if c > seg { c } else { c - 1 } };
            let d = self.descend(&mut other, p);
            if d < best {
                (best, *foot) = (d, other);
            }
        }
        best
    }

    /// The distance from `p` to the reference line of `foot`, the foot
    /// moved along it by [`descend_along`] with a window of [`LOOK`]. (A
    /// reference on sagging facets zigzags in depth from segment to
    /// segment, so the distance along it has shallow dips a step apart.)
    fn descend(&self, foot: &mut Foot, p: DVec3) -> f64 {
        descend_along(&self.lines[foot.line], &mut foot.seg, p, LOOK)
    }

    /// The nearest point of the whole reference to `p`: distance and foot.
    fn nearest(&self, p: DVec3) -> (f64, Foot) {
        let mut best = (f64::INFINITY, Foot { line: 0, seg: 0 });
        for (line, points) in self.lines.iter().enumerate() {
            if points.len() < 2 {
                if let Some(d) = points.first().map(|q| q.distance(p)).filter(|&d| d < best.0) {
                    best = (d, Foot { line, seg: 0 });
                }
                continue;
            }
            for (seg, w) in points.windows(2).enumerate() {
                let d = distance_to_segment(p, w[0], w[1]);
                if d < best.0 {
                    best = (d, Foot { line, seg });
                }
            }
        }
        best
    }

    /// The distance from `p` to the segments of the line of `foot` next to it.
    fn near(&self, foot: Foot, p: DVec3) -> f64 {
        let line = &self.lines[foot.line];
        if line.len() < 2 {
            return line[0].distance(p);
        }
        let (lo, hi) = (foot.seg.saturating_sub(LOOK), (foot.seg + LOOK).min(line.len() - 2));
        (lo..=hi).map(|i| distance_to_segment(p, line[i], line[i + 1])).fold(f64::INFINITY, f64::min)
    }
}

/// The distance from `p` to `line`, with `seg` moved from where it was to
/// the nearest segment within `look` segments of it, as often as that
/// nearest lies at the edge of the window (downhill along the line).
pub(crate) fn descend_along(line: &[DVec3], seg: &mut usize, p: DVec3, look: usize) -> f64 {
    if line.len() < 2 {
        return line.first().map_or(f64::INFINITY, |q| q.distance(p));
    }
    let last = line.len() - 2;
    let at = |i: usize| distance_to_segment(p, line[i], line[i + 1]);
    *seg = (*seg).min(last);
    let mut best = at(*seg);
    loop {
        let (lo, hi) = (seg.saturating_sub(look), (*seg + look).min(last));
        let (d, nearest) = (lo..=hi).map(|i| (at(i), i)).fold((best, *seg), |a, b| if b.0 < a.0 { b } else { a });
        let moved = nearest != *seg;
        (best, *seg) = (d, nearest);
        // On only while the nearest is at the window's edge (and nearer).
        if !moved || (nearest != lo && nearest != hi) {
            return best;
        }
    }
}

/// Splits each chord of `dense` longer than `max_gap` evenly, as thinning
/// would ([`split_chord`]).
fn split_long_chords(s: Surface, dense: &mut Vec<Mark>, max_gap: f64) {
    if !dense.windows(2).any(|w| w[0].p.distance(w[1].p) > max_gap) {
        return;
    }
    let mut out = Vec::with_capacity(dense.len() + 16);
    for (i, m) in dense.iter().enumerate() {
        if let Some(prev) = i.checked_sub(1).map(|j| dense[j]) {
            let gap = prev.p.distance(m.p);
            if gap > max_gap {
                split_chord(s, &prev, m, (gap / max_gap).ceil() as usize, &mut out);
            }
        }
        out.push(*m);
    }
    *dense = out;
}

/// Where `f` (`f0` at `m`) is zero near `m`, within a few times |f0|:
/// along the mesh edge `m` lies on, or else inside its facet across
/// `along` (the pass's direction); `None` when there is no such point.
fn slide(s: Surface, m: &Mark, along: DVec3, f0: f64, f: &dyn Fn(DVec3) -> f64) -> Option<DVec3> {
    let reach = 4.0 * f0.abs();
    if let Some((a, b)) = edge_holding(s, m) {
        let dir = (b - a).normalize();
        for sign in [1.0, -1.0] {
            let q = a + dir * ((m.p - a).dot(dir) + sign * reach).clamp(0.0, a.distance(b));
            let fq = f(q);
            if (fq > 0.0) != (f0 > 0.0) {
                return Some(root_on_segment(f, m.p, f0, q, fq));
            }
        }
        return None;
    }
    let [p0, p1, p2] = s.mesh.corners(m.face()? as usize);
    let across = m.n.cross(along).try_normalize()?;
    for sign in [1.0, -1.0] {
        let q = m.p + across * (sign * reach);
        let fq = f(q);
        if (fq > 0.0) != (f0 > 0.0) {
            let p = root_on_segment(f, m.p, f0, q, fq);
            return (closest_on_triangle(p, p0, p1, p2).distance(p) < 1e-9).then_some(p);
        }
    }
    None
}

/// The edge of facet `m.at` that `m` lies on.
fn edge_holding(s: Surface, m: &Mark) -> Option<(DVec3, DVec3)> {
    let [p0, p1, p2] = s.mesh.corners(m.face()? as usize);
    let scale = p0.distance(p1).max(p1.distance(p2)).max(p2.distance(p0));
    [(p0, p1), (p1, p2), (p2, p0)]
        .into_iter()
        .map(|(a, b)| (distance_to_segment(m.p, a, b), a, b))
        .filter(|e| e.0 <= 1e-9 * scale)
        .min_by(|x, y| x.0.total_cmp(&y.0))
        .map(|(_, a, b)| (a, b))
}
