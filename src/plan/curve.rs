//! The parallel curve (paper §3, Figs. 6–7): for each reference segment the
//! walk perpendicular to it gives the point at surface distance `d`; the
//! points, with loops and fold-backs removed, are extended to the boundary
//! at both ends with the closest points of two skew lines (Eqs. 4–9).
//!
//! A reference is a boundary edge (seeds at segment middles `P_i`, planes
//! perpendicular to the segments: Eqs. 1–3) or a previous curve (seeds at
//! its points, planes perpendicular to its local tangent). Curves keep their
//! bridged points across holes, so the next offset stays in line beyond a hole.

use super::error::positive;
use super::resample::{default_max_gap, default_tolerance, resample, Resample};
use super::walk::{walk_distance, walk_section, SectionEnd, WalkEnd, WalkStart};
use super::{Location, Mark, PlanError, Surface, EPS};
use crate::geom::{closest_points, Plane};
use crate::mesh::boundary::Boundary;
use crate::mesh::Part;
use crate::path::{MeshRef, Pass, Path, PathKind, Segment};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Request for one curve parallel to an edge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveParams {
    /// The reference edge, #1, #2, ... of the outer boundary.
    pub edge: usize,
    /// Surface distance from the edge, mm.
    pub distance: f64,
    #[serde(default = "default_max_gap")]
    pub max_gap: f64,
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
}

/// The curve at `distance` from edge `edge` of a part, as a one-pass path.
pub fn curve(part: &Part, p: &CurveParams) -> Result<Path, PlanError> {
    let d = positive("distance", p.distance)?;
    let r = resample_params(p.max_gap, p.tolerance)?;
    let edge = edge_half_edges(&part.boundary, "edge", p.edge)?;
    let s = Surface::from(part);
    let reference = Reference::from_half_edges(s, edge)?;
    let off = offset(s, &reference, d, &r);
    if off.segments.is_empty() {
        return Err(PlanError::BeyondSurface {
            name: "distance".into(),
            value: d,
            reason: format!("no walk from edge #{} reaches that far", p.edge),
        });
    }
    Ok(Path {
        kind: PathKind::Curve,
        mesh: MeshRef { name: part.name.clone(), triangles: part.mesh.face_count() },
        params: serde_json::to_value(p).unwrap_or_default(),
        passes: vec![Pass { kind: None, index: 0, segments: off.segments }],
        toolpath: None,
    })
}

/// Checks `max_gap` and `tolerance`.
pub fn resample_params(max_gap: f64, tolerance: f64) -> Result<Resample, PlanError> {
    positive("max_gap", max_gap)?;
    if max_gap < 1e-3 {
        return Err(PlanError::NotPositive { name: "max_gap (at least 0.001 mm)".into(), value: max_gap });
    }
    Ok(Resample { max_gap, tolerance: positive("tolerance", tolerance)? })
}

/// The boundary half-edges of edge `#id`.
pub fn edge_half_edges<'a>(b: &'a Boundary, name: &str, id: usize) -> Result<&'a [u32], PlanError> {
    b.edges
        .iter()
        .find(|e| e.id == id)
        .map(|e| e.half_edges.as_slice())
        .ok_or(PlanError::NoSuchEdge { name: name.into(), id, count: b.edges.len() })
}

/// A start of a perpendicular walk: a point and the reference's direction there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seed {
    pub mark: Mark,
    /// Unit tangent of the reference (the cutting plane's normal).
    pub tangent: DVec3,
}

/// What curves are offset from: pieces of seeds, and the reference
/// polyline itself (to recognise points that another part of it is nearer to).
#[derive(Debug, Clone, Default)]
pub struct Reference {
    pub pieces: Vec<Vec<Seed>>,
    pub polylines: Vec<Vec<DVec3>>,
}

impl Reference {
    /// A boundary edge: one seed at the middle of each segment (Eqs. 1–3).
    /// Segments that do not chain start a new piece.
    pub fn from_half_edges(s: Surface, half_edges: &[u32]) -> Result<Reference, PlanError> {
        let mesh = s.mesh;
        let mut r = Reference::default();
        let mut prev_end = u32::MAX;
        for &h in half_edges {
            if h as usize >= mesh.opposite.len() {
                return Err(PlanError::BadReference { reason: format!("half-edge {h} is not in the mesh") });
            }
            let (a, b) = mesh.half_edge_vertices(h as usize);
            let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
            let Some(tangent) = (pb - pa).try_normalize() else { continue };
            if a != prev_end || r.pieces.is_empty() {
                r.pieces.push(Vec::new());
                r.polylines.push(vec![pa]);
            }
            prev_end = b;
            let f = h / 3;
            let n = mesh.normals[f as usize];
            let away = n.cross(tangent).normalize_or_zero();
            let mark = Mark { p: 0.5 * (pa + pb), at: Location::Face(f), n, away };
            r.pieces.last_mut().unwrap().push(Seed { mark, tangent });
            r.polylines.last_mut().unwrap().push(pb);
        }
        if r.pieces.is_empty() {
            return Err(PlanError::BadReference { reason: "the edge has no segment of non-zero length".into() });
        }
        Ok(r)
    }

    /// Previous curves: a seed at each point, the tangent along the chord
    /// between the neighbours at least `h` mm away on either side (so very
    /// close points do not tilt it).
    pub fn from_curves(pieces: &[Vec<Mark>], h: f64) -> Reference {
        let mut r = Reference::default();
        for marks in pieces {
            let n = marks.len();
            // Seeds about `h` apart (bridged points and their neighbours all kept):
            // resampling walks the mesh between the points they give.
            let mut last_seed: Option<DVec3> = None;
            let keep: Vec<bool> = (0..n)
                .map(|i| {
                    let special = marks[i].face().is_none()
                        || (i > 0 && marks[i - 1].face().is_none())
                        || (i + 1 < n && marks[i + 1].face().is_none())
                        || i == 0
                        || i + 1 == n;
                    let far = last_seed.is_none_or(|q| q.distance(marks[i].p) >= h);
                    let k = special || far;
                    if k {
                        last_seed = Some(marks[i].p);
                    }
                    k
                })
                .collect();
            let seeds: Vec<Seed> = (0..n)
                .filter(|&i| keep[i])
                .filter_map(|i| {
                    let p = marks[i].p;
                    let a = (0..i).rev().find(|&j| marks[j].p.distance(p) >= h).unwrap_or(0);
                    let b = (i + 1..n).find(|&j| marks[j].p.distance(p) >= h).unwrap_or(n - 1);
                    let tangent = (marks[b].p - marks[a].p).try_normalize()?;
                    Some(Seed { mark: marks[i], tangent })
                })
                .collect();
            if !seeds.is_empty() {
                r.pieces.push(seeds);
                r.polylines.push(marks.iter().map(|m| m.p).collect());
            }
        }
        r
    }

    pub fn is_empty(&self) -> bool {
        self.pieces.is_empty()
    }

    /// The seeds in order over all pieces.
    pub fn seeds(&self) -> impl Iterator<Item = &Seed> {
        self.pieces.iter().flatten()
    }
}

/// The walk start for a seed: plane through it perpendicular to the reference.
pub fn seed_start(seed: &Seed) -> Option<WalkStart> {
    Some(WalkStart {
        p: seed.mark.p,
        at: seed.mark.at,
        plane: Plane::through(seed.mark.p, seed.tangent)?,
        toward: seed.mark.away,
    })
}

/// One offset of a reference: the pass (split at holes, resampled) and the
/// reference for the next offset (the same points plus the bridged ones).
#[derive(Debug, Clone, Default)]
pub struct Offset {
    pub segments: Vec<Segment>,
    /// Fill segments beside holes (see [`walk_runs_and_fills`]).
    pub fills: Vec<Segment>,
    /// Closing segments half a step before the far boundary, where it is
    /// nearer than a step.
    pub closing: Vec<Segment>,
    pub next: Vec<Vec<Mark>>,
}

/// The curve at surface distance `d` from `reference`.
pub fn offset(s: Surface, reference: &Reference, d: f64, r: &Resample) -> Offset {
    // One grid: the reference (tag 0) and its end rays (tag RAY).
    // Simplified within 0.2% of the step: the distance tests have 1% slack.
    let simple: Vec<Vec<DVec3>> = reference.polylines.iter().map(|l| simplify(l, 0.002 * d)).collect();
    let lines = with_end_rays(&simple, d);
    let tags: Vec<u32> = (0..lines.len()).map(|i| if i < simple.len() { 0 } else { RAY }).collect();
    let grid = SegmentGrid::tagged(&lines, &tags, 2.3 * d);
    let longest = reference.polylines.iter().flat_map(|l| l.windows(2)).map(|w| w[0].distance(w[1])).fold(0.0, f64::max);
    let step = (0.25 * d).min(r.max_gap).max(1e-3);
    let ends = Ends { near: &grid, along: &grid, d, reach: 3.0 * d + 2.0 * longest, step };
    let mut out = Offset::default();
    let (runs, fills, closing) = walk_runs_and_fills(s, reference, d, &grid);
    for mut run in runs {
        extend_ends(s, &mut run, &ends);
        let (segments, next) = split_at_holes(s, &run, r, &ends);
        out.segments.extend(segments);
        if !next.is_empty() {
            out.next.push(next);
        }
    }
    if fills.is_empty() && closing.is_empty() {
        return out;
    }
    // Fill and closing points are kept clear of the new pass (no crossing).
    let pass_lines: Vec<Vec<DVec3>> = out.segments.iter().map(|g| g.points.iter().map(|q| q.p).collect()).collect();
    let pass_grid = SegmentGrid::new(&pass_lines, 2.3 * d);
    let clear = |dense: Vec<Mark>, into: &mut Vec<Segment>| {
        // Consecutive points are at most max_gap apart: keeping each half of
        // that (and a little) away from the pass keeps every chord off it.
        let gap = (0.5 * r.max_gap + 0.5).min(0.45 * d);
        let near = |m: &Mark| pass_grid.distance_within(m.p, gap) < gap;
        for piece in dense.split(near) {
            if piece.len() >= 2 {
                into.push(Segment { points: piece.iter().filter_map(Mark::path_point).collect() });
            }
        }
    };
    for fill in fills {
        for piece in resample(s, &fill, r) {
            clear(piece, &mut out.fills);
        }
    }
    // Closing runs are not at distance d from the reference: their ends go
    // straight on to the boundary, without sliding or keeping clear.
    let none: [Vec<DVec3>; 0] = [];
    let no_grid = SegmentGrid::new(&none, 1.0);
    let close_ends = Ends { near: &no_grid, along: &no_grid, ..ends };
    for mut run in closing {
        extend_ends(s, &mut run, &close_ends);
        for piece in resample(s, &run, r) {
            clear(piece, &mut out.closing);
        }
    }
    out
}

/// Douglas–Peucker: the fewest points of `line` keeping every dropped point
/// within `tol` of the simplified line.
pub fn simplify(line: &[DVec3], tol: f64) -> Vec<DVec3> {
    if line.len() < 3 {
        return line.to_vec();
    }
    let mut keep = vec![false; line.len()];
    keep[0] = true;
    keep[line.len() - 1] = true;
    let mut stack = vec![(0, line.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        let (mut worst, mut at) = (0.0, a);
        for i in a + 1..b {
            let e = super::resample::segment_distance(line[a], line[b], line[i]);
            if e > worst {
                worst = e;
                at = i;
            }
        }
        if worst > tol {
            keep[at] = true;
            stack.push((a, at));
            stack.push((at, b));
        }
    }
    line.iter().zip(&keep).filter(|(_, &k)| k).map(|(p, _)| *p).collect()
}

/// Tag of the end rays in an offset's grid (queries for the reference itself skip them).
pub const RAY: u32 = 1;

/// The reference polylines, each continued 2 d straight on past both ends
/// (along the direction over its last quarter step).
fn with_end_rays(lines: &[Vec<DVec3>], d: f64) -> Vec<Vec<DVec3>> {
    let mut out = lines.to_vec();
    for line in lines {
        let (Some(&first), Some(&last)) = (line.first(), line.last()) else { continue };
        let back = |ends: &mut dyn Iterator<Item = &DVec3>, from: DVec3| {
            let mut dir = None;
            for &p in ends {
                dir = (from - p).try_normalize();
                if from.distance(p) >= 0.25 * d {
                    break;
                }
            }
            dir
        };
        if let Some(dir) = back(&mut line.iter().skip(1), first) {
            out.push(vec![first, first + 2.0 * d * dir]);
        }
        if let Some(dir) = back(&mut line.iter().rev().skip(1), last) {
            out.push(vec![last, last + 2.0 * d * dir]);
        }
    }
    out
}

/// What placing curve ends needs: the reference (to stay clear of it), the
/// reference continued past its ends (to slide an end to distance `d`).
pub(crate) struct Ends<'a> {
    /// The reference (its end rays, tagged [`RAY`], are skipped).
    pub(crate) near: &'a SegmentGrid<'a>,
    /// The reference with its end rays.
    pub(crate) along: &'a SegmentGrid<'a>,
    pub(crate) d: f64,
    /// How far an end may be extended, mm.
    pub(crate) reach: f64,
    /// Length of each walk of an extension, mm.
    pub(crate) step: f64,
}

/// The raw offset points, in runs broken where a walk fails; points another
/// part of the reference is nearer to (loops of a concave offset) and points
/// that fold back are dropped; bridged points at run ends are trimmed.
pub fn walk_runs(s: Surface, reference: &Reference, d: f64, grid: &SegmentGrid) -> Vec<Vec<Mark>> {
    walk_runs_and_fills(s, reference, d, grid).0
}

/// A run of points being collected; `take` ends it.
#[derive(Default)]
struct Runs {
    done: Vec<Vec<Mark>>,
    open: Vec<Mark>,
    /// For each finished run, the indices of points that follow dropped ones.
    cusps: Vec<Vec<usize>>,
    open_cusps: Vec<usize>,
    dropped: bool,
}

impl Runs {
    /// Adds a point unless it is a duplicate or folds back along `tangent`.
    fn push(&mut self, m: Mark, tangent: DVec3) {
        if let Some(last) = self.open.last() {
            let step = m.p - last.p;
            if step.length() < EPS || step.dot(tangent) <= 0.0 {
                self.dropped = true;
                return;
            }
        }
        if std::mem::take(&mut self.dropped) && !self.open.is_empty() {
            self.open_cusps.push(self.open.len());
        }
        self.open.push(m);
    }

    /// Notes a point dropped for another reason (a loop of the offset).
    fn drop_one(&mut self) {
        self.dropped = true;
    }

    fn take(&mut self) {
        if !self.open.is_empty() {
            self.done.push(std::mem::take(&mut self.open));
            self.cusps.push(std::mem::take(&mut self.open_cusps));
        }
        self.open_cusps.clear();
        self.dropped = false;
    }
}

/// Where a loop was cut out of a run (between `run[i-1]` and `run[i]`), the
/// corner where the two branches meet: the skew-line closest point (Eqs.
/// 4–9) of the lines through the last two points before and the first two
/// after, reached by walking on from `run[i-1]`. Inserted in place.
fn insert_corners(s: Surface, run: &mut Vec<Mark>, cusps: &[usize], d: f64) {
    for &i in cusps.iter().rev() {
        if i < 2 || i + 1 >= run.len() {
            continue;
        }
        // Directions over a quarter step, not the last (maybe tiny) chords.
        let (a1, b0) = (run[i - 1], run[i]);
        let a0 = run[..i - 1].iter().rev().find(|m| m.p.distance(a1.p) >= 0.25 * d).unwrap_or(&run[0]);
        let b1 = run[i + 1..].iter().find(|m| m.p.distance(b0.p) >= 0.25 * d).unwrap_or(&run[run.len() - 1]);
        let (a0, b1) = (*a0, *b1);
        let (Some(fa), true) = (a1.face(), b0.face().is_some()) else { continue };
        let Some(c) = closest_points(a1.p, a1.p - a0.p, b0.p, b1.p - b0.p) else { continue };
        let ahead = c.t * a1.p.distance(a0.p);
        if c.t <= 0.0 || c.h >= 0.0 || ahead > d || c.distance() > 0.1 * d {
            continue;
        }
        let dir = a1.p - a0.p;
        let Some(plane) = Plane::through(a1.p, dir.cross(a1.n)) else { continue };
        let start = WalkStart { p: a1.p, at: Location::Face(fa), plane, toward: dir };
        if let WalkEnd::Reached(l) = walk_distance(s, &start, ahead, false) {
            run.insert(i, Mark { p: l.p, at: l.at, n: l.n, away: a1.away });
        }
    }
}

/// As [`walk_runs`], and the fill runs beside holes and the closing runs
/// before the far boundary: where the walk meets a hole more
/// than half a step (+2%) after its seed, a point half a step before the
/// hole's edge; where it lands more than half a step past the hole's far
/// edge, a point half a step past that edge; where it meets the outer
/// boundary head-on more than half a step away, a point half a step before
/// it. Fills cover the strips that in-line passes leave bare beside holes
/// and before the far boundary.
#[allow(clippy::type_complexity)]
pub fn walk_runs_and_fills(s: Surface, reference: &Reference, d: f64, grid: &SegmentGrid) -> (Vec<Vec<Mark>>, Vec<Vec<Mark>>, Vec<Vec<Mark>>) {
    let (mut runs, mut before, mut after, mut closing) = (Runs::default(), Runs::default(), Runs::default(), Runs::default());
    let wide = 0.5 * d * 1.02;
    for piece in &reference.pieces {
        for seed in piece {
            let start = seed_start(seed);
            let end = start.map(|st| walk_distance(s, &st, d, true));
            if let (Some(st), Some(WalkEnd::Boundary { half_edge, length, .. })) = (start, end) {
                // The far boundary, met head-on, more than half a step away:
                // a point half a step before it (the closing of the strip).
                if seed.mark.face().is_some() && length > wide && meets_head_on(s, half_edge, seed.mark.away) {
                    if let WalkEnd::Reached(f) = walk_distance(s, &st, length - 0.5 * d, true) {
                        if matches!(f.at, Location::Face(_)) && clear_of(grid, f.p, seed.mark.p, d) {
                            closing.push(Mark { p: f.p, at: f.at, n: f.n, away: f.dir }, seed.tangent);
                            runs.take();
                            before.take();
                            after.take();
                            continue;
                        }
                    }
                }
            }
            closing.take();
            let (Some(st), Some(WalkEnd::Reached(l))) = (start, end) else {
                runs.take();
                before.take();
                after.take();
                continue;
            };
            let (g0, g1) = l.gap.unwrap_or((f64::INFINITY, f64::INFINITY));
            let fill = |at: f64, bridge: bool| match walk_distance(s, &st, at, bridge) {
                WalkEnd::Reached(f) if matches!(f.at, Location::Face(_)) && clear_of(grid, f.p, seed.mark.p, d) => {
                    Some(Mark { p: f.p, at: f.at, n: f.n, away: f.dir })
                }
                _ => None,
            };
            // Only across a real gap, not a sliver where the cut grazes a hole's edge.
            let real = g1 - g0 >= 0.5 * d || seed.mark.face().is_none();
            let is_before = real && seed.mark.face().is_some() && g0 > wide;
            match is_before.then(|| fill(g0 - 0.5 * d, false)).flatten() {
                Some(m) => before.push(m, seed.tangent),
                None => before.take(),
            }
            let is_after = real && matches!(l.at, Location::Face(_)) && d - g1 > wide;
            match is_after.then(|| fill(g1 + 0.5 * d, true)).flatten() {
                Some(m) => after.push(m, seed.tangent),
                None => after.take(),
            }
            // A cut lying along a boundary edge can run the wrong way along it.
            if (l.p - seed.mark.p).dot(seed.mark.away) <= 0.0 {
                continue;
            }
            let own = l.p.distance(seed.mark.p);
            let nearer = own - 0.01 * d - EPS;
            if nearer > 0.0 && grid.distance_except(l.p, nearer, RAY) < nearer {
                runs.drop_one();
                continue;
            }
            runs.push(Mark { p: l.p, at: l.at, n: l.n, away: l.dir }, seed.tangent);
        }
        runs.take();
        before.take();
        after.take();
        closing.take();
    }
    let cusps = std::mem::take(&mut runs.cusps);
    let mut runs = runs.done;
    for (run, c) in runs.iter_mut().zip(&cusps) {
        insert_corners(s, run, c, d);
    }
    for run in &mut runs {
        while run.last().is_some_and(|m| m.face().is_none()) {
            run.pop();
        }
        let lead = run.iter().take_while(|m| m.face().is_none()).count();
        run.drain(..lead);
    }
    runs.retain(|r| !r.is_empty());
    let mut fills = before.done;
    fills.extend(after.done);
    fills.retain(|f| f.len() >= 2);
    let mut closing = closing.done;
    closing.retain(|f| f.len() >= 2);
    (runs, fills, closing)
}

/// Whether no part of the reference is nearer to `p` than its seed is
/// (less 1% of the step): otherwise `p` lies in a loop of the offset.
fn clear_of(grid: &SegmentGrid, p: DVec3, seed: DVec3, d: f64) -> bool {
    let nearer = p.distance(seed) - 0.01 * d - EPS;
    nearer <= 0.0 || grid.distance_except(p, nearer, RAY) >= nearer
}

/// Whether boundary half-edge `h` is crossed at more than 45° by a walk going `dir`.
fn meets_head_on(s: Surface, h: u32, dir: DVec3) -> bool {
    if h == crate::mesh::NO_HALF_EDGE {
        return false;
    }
    let (a, b) = s.mesh.half_edge_vertices(h as usize);
    let along = (s.mesh.positions[b as usize] - s.mesh.positions[a as usize]).normalize_or_zero();
    along.dot(dir.normalize_or_zero()).abs() < std::f64::consts::FRAC_1_SQRT_2
}

/// Extends both ends of a run to the boundary (paper Fig. 7), continuing
/// each end with the geodesic curvature it has, so that an extension on a
/// curved surface stays parallel to the reference instead of running off
/// along a geodesic.
pub(crate) fn extend_ends(s: Surface, run: &mut Vec<Mark>, ends: &Ends) {
    let step = ends.step;
    if run.len() >= 2 {
        let tail_dir = end_direction(run.iter().rev(), step);
        if let Some((dir, kappa)) = tail_dir {
            let end = run[run.len() - 1];
            run.extend(extend_curving(s, &end, dir, kappa, ends, step));
        }
        let head_dir = end_direction(run.iter(), step);
        if let Some((dir, kappa)) = head_dir {
            let mut ext = extend_curving(s, &run[0], dir, kappa, ends, step);
            ext.reverse();
            run.splice(0..0, ext);
        }
    } else if let Some(along) = run[0].n.cross(run[0].away).try_normalize() {
        let end = run[0];
        run.extend(extend_curving(s, &end, along, 0.0, ends, step));
        let mut ext = extend_curving(s, &end, -along, 0.0, ends, step);
        ext.reverse();
        run.splice(0..0, ext);
    }
}

/// Direction out of a run's end and its geodesic curvature (signed, positive
/// turning toward `n × dir`), from points about `step` and `2 step` back.
/// `marks` runs from the end inward.
fn end_direction<'a>(mut marks: impl Iterator<Item = &'a Mark>, step: f64) -> Option<(DVec3, f64)> {
    let e = *marks.next()?;
    let mut m: Option<Mark> = None;
    let mut b = None;
    for x in marks {
        match m {
            None if x.p.distance(e.p) >= step => m = Some(*x),
            None => {}
            Some(mm) if x.p.distance(mm.p) >= step => {
                b = Some(*x);
                break;
            }
            Some(_) => {}
        }
    }
    let m = m?;
    let t2 = (e.p - m.p).try_normalize()?;
    let Some(b) = b else { return Some((t2, 0.0)) };
    let t1 = (m.p - b.p).try_normalize()?;
    let angle = e.n.dot(t1.cross(t2)).atan2(t1.dot(t2));
    let arc = 0.5 * (e.p.distance(m.p) + m.p.distance(b.p));
    Some((t2, angle / arc))
}

/// From `end` on along `dir`, turning at geodesic curvature `kappa`, in walks
/// of `step` mm, to the first boundary edge within reach; the last point is
/// the skew-line closest point (Eqs. 4–9) of that boundary edge to the last
/// leg. Nothing if it comes within `d / 2` of the reference or finds no edge.
fn extend_curving(s: Surface, end: &Mark, dir: DVec3, kappa: f64, ends: &Ends, step: f64) -> Vec<Mark> {
    let (grid, d) = (ends.near, ends.d);
    let kappa = kappa.clamp(-0.5 / d, 0.5 / d);
    let mut out = Vec::new();
    let (mut cur, mut dir) = (*end, dir);
    let mut walked = 0.0;
    while walked <= ends.reach {
        let Some(plane) = Plane::through(cur.p, dir.cross(cur.n)) else { break };
        let start = WalkStart { p: cur.p, at: cur.at, plane, toward: dir };
        match walk_distance(s, &start, step, false) {
            WalkEnd::Reached(l) => {
                if grid.distance_except(l.p, 0.5 * d, RAY) < 0.5 * d {
                    break;
                }
                let (sin, cos) = (kappa * step).sin_cos();
                dir = l.dir * cos + l.n.cross(l.dir) * sin;
                cur = Mark { p: l.p, at: l.at, n: l.n, away: end.away };
                out.push(cur);
                walked += step;
            }
            WalkEnd::Boundary { half_edge, at, .. } if half_edge != crate::mesh::NO_HALF_EDGE => {
                let leg = (at - cur.p).try_normalize().unwrap_or(dir);
                let Some(q) = boundary_point(s, half_edge as usize, cur.p, leg) else { break };
                match slide_to_distance(s, half_edge as usize, q.p, ends.along, d) {
                    Some(b) if (b.p - end.p).dot(dir) > EPS => {
                        out.clear();
                        out.push(Mark { away: end.away, ..b });
                    }
                    _ => out.push(Mark { away: end.away, ..q }),
                }
                return out;
            }
            _ => break,
        }
    }
    out.clear();
    out
}

/// From `end` straight on along `dir` on the mesh (the plane through `end`
/// containing `dir` and the normal) to the first boundary edge met within
/// `limit` mm. The end point goes on that edge at the skew-line closest
/// point (Eqs. 4–9) to the line through `end` along `dir`, then slides along
/// the boundary to where its distance from the reference is `d`, so the ends
/// of successive passes keep their spacing too. Returns the crossings on the
/// way (none when the end slid: resampling walks the mesh to it) and the end.
fn to_boundary(s: Surface, end: &Mark, dir: DVec3, ends: &Ends, limit: f64) -> Vec<Mark> {
    let (grid, d) = (ends.near, ends.d);
    let mut trace = Vec::new();
    let Some(face) = end.face() else { return trace };
    let Some(plane) = Plane::through(end.p, dir.cross(end.n)) else { return trace };
    let start = WalkStart { p: end.p, at: Location::Face(face), plane, toward: dir };
    let mut gave_up = false;
    let stop = walk_section(s, &start, false, |ch| {
        let Location::Face(g) = ch.at else { return false };
        if ch.before > limit || grid.distance_except(ch.b, 0.5 * d, RAY) < 0.5 * d {
            gave_up = true;
            return false;
        }
        if ch.len > EPS {
            trace.push(Mark { p: ch.b, at: ch.at, n: s.mesh.normals[g as usize], away: end.away });
        }
        true
    });
    let SectionEnd::Boundary { half_edge, .. } = stop else {
        trace.clear();
        return trace;
    };
    if gave_up || half_edge == crate::mesh::NO_HALF_EDGE {
        trace.clear();
        return trace;
    }
    let Some(q) = boundary_point(s, half_edge as usize, end.p, dir) else {
        trace.clear();
        return trace;
    };
    let q = Mark { away: end.away, ..q };
    match slide_to_distance(s, half_edge as usize, q.p, ends.along, d) {
        Some(b) if (b.p - end.p).dot(dir) > EPS => {
            trace.clear();
            trace.push(Mark { away: end.away, ..b });
        }
        _ => {
            trace.pop();
            trace.push(q);
        }
    }
    trace
}

/// The zero of `f` between `a` and `b` (values of opposite sign), by the
/// Illinois variant of regula falsi: a handful of evaluations for the nearly
/// linear distance along a short boundary segment.
fn root_on_segment(f: &dyn Fn(DVec3) -> f64, a: DVec3, fa: f64, b: DVec3, fb: f64) -> DVec3 {
    let (mut a, mut fa, mut b, mut fb) = (a, fa, b, fb);
    let mut side = 0;
    for _ in 0..50 {
        let t = if fa != fb { (fa / (fa - fb)).clamp(0.0, 1.0) } else { 0.5 };
        let c = a.lerp(b, t);
        if a.distance(b) < 1e-9 {
            return c;
        }
        let fc = f(c);
        if fc == 0.0 {
            return c;
        }
        if (fc <= 0.0) == (fa <= 0.0) {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
        if fc.abs() < 1e-10 {
            return c;
        }
    }
    a.lerp(b, 0.5)
}

/// From `x` on boundary half-edge `h`, the nearest point along its loop
/// (within `2 d` each way) whose distance from the reference is `d`.
pub fn slide_to_distance(s: Surface, h: usize, x: DVec3, grid: &SegmentGrid, d: f64) -> Option<Mark> {
    if grid.is_empty() {
        return None;
    }
    let b = s.boundary;
    let lp = b.loops.get(*b.loop_of_half_edge.get(h)? as usize)?;
    let i = lp.half_edges.iter().position(|&e| e as usize == h)?;
    let m = lp.half_edges.len();
    let f = |p: DVec3| grid.distance_within(p, d) - d;
    let fx = f(x);
    if fx.abs() < 1e-9 {
        return None;
    }
    let mut best: Option<(f64, Mark)> = None;
    for forward in [true, false] {
        let (mut prev, mut fprev, mut arc) = (x, fx, 0.0);
        for k in 0..m {
            let e = lp.half_edges[if forward { (i + k) % m } else { (i + m - k % m) % m }] as usize;
            let (va, vb) = s.mesh.half_edge_vertices(e);
            let next = s.mesh.positions[if forward { vb } else { va } as usize];
            let fnext = f(next);
            if (fprev <= 0.0) != (fnext <= 0.0) {
                let p = root_on_segment(&f, prev, fprev, next, fnext);
                arc += prev.distance(p);
                let face = e / 3;
                let mark = Mark { p, at: Location::Face(face as u32), n: s.mesh.normals[face], away: DVec3::ZERO };
                if best.as_ref().is_none_or(|(a, _)| arc < *a) {
                    best = Some((arc, mark));
                }
                break;
            }
            arc += prev.distance(next);
            if arc > 2.0 * d {
                break;
            }
            prev = next;
            fprev = fnext;
        }
    }
    best.map(|(_, m)| m)
}

/// The point of boundary half-edge `h` nearest the line `r + t·dir` (Eqs. 4–9),
/// clamped to the edge, on the edge's face.
pub fn boundary_point(s: Surface, h: usize, r: DVec3, dir: DVec3) -> Option<Mark> {
    let (a, b) = s.mesh.half_edge_vertices(h);
    let (pa, pb) = (s.mesh.positions[a as usize], s.mesh.positions[b as usize]);
    let hpar = closest_points(r, dir, pa, pb - pa).map_or(0.5, |c| c.h.clamp(0.0, 1.0));
    let f = h / 3;
    Some(Mark { p: pa.lerp(pb, hpar), at: Location::Face(f as u32), n: s.mesh.normals[f], away: dir })
}

/// Splits a run at its bridged points: the on-mesh stretches, each ended on
/// the hole boundary (Eqs. 4–9) and resampled, become segments; the next
/// reference is the stretches with the bridged points between them.
pub(crate) fn split_at_holes(s: Surface, run: &[Mark], r: &Resample, ends: &Ends) -> (Vec<Segment>, Vec<Mark>) {
    let mut segments = Vec::new();
    let mut next = Vec::with_capacity(run.len() * 2);
    let mut i = 0;
    while i < run.len() {
        if run[i].face().is_none() {
            next.push(run[i]);
            i += 1;
            continue;
        }
        let j = i + run[i..].iter().take_while(|m| m.face().is_some()).count();
        let mut stretch: Vec<Mark> = run[i..j].to_vec();
        if i > 0 {
            let (q, v) = (run[i], run[i - 1]);
            let mut ext = to_hole(s, &q, v.p, ends);
            ext.reverse();
            stretch.splice(0..0, ext);
        }
        if j < run.len() {
            let (q, v) = (run[j - 1], run[j]);
            stretch.extend(to_hole(s, &q, v.p, ends));
        }
        for dense in resample(s, &stretch, r) {
            segments.push(Segment { points: dense.iter().filter_map(Mark::path_point).collect() });
            next.extend_from_slice(&dense);
        }
        i = j;
    }
    (segments, next)
}

/// From on-mesh `q` toward bridged point `v`: the way to the hole's edge.
fn to_hole(s: Surface, q: &Mark, v: DVec3, ends: &Ends) -> Vec<Mark> {
    let Some(dir) = (v - q.p).try_normalize() else { return Vec::new() };
    to_boundary(s, q, dir, ends, 2.0 * q.p.distance(v) + 1.0)
}

/// Reference segments bucketed in a uniform grid, for "is another part of
/// the reference nearer than this?" in time independent of its length.
pub struct SegmentGrid<'a> {
    cell: f64,
    cells: Cells,
    _lines: std::marker::PhantomData<&'a ()>,
}

/// Segments (ends and tag) by cell key.
type Cells = HashMap<u64, Vec<([DVec3; 2], u32)>, BuildHasherDefault<CellHasher>>;

/// Cell keys are already well mixed: hashing them again is wasted time.
#[derive(Default)]
pub struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 << 8 | b as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = v;
    }
}

fn cell_key(c: (i32, i32, i32)) -> u64 {
    let h = (c.0 as u32 as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (c.1 as u32 as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ (c.2 as u32 as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
    h ^ (h >> 29)
}

impl<'a> SegmentGrid<'a> {
    pub fn new(lines: &'a [Vec<DVec3>], cell: f64) -> SegmentGrid<'a> {
        SegmentGrid::tagged(lines, &[], cell)
    }

    /// A grid whose line `i` carries tag `tags[i]` (0 where `tags` is short),
    /// for [`SegmentGrid::distance_except`].
    pub fn tagged(lines: &'a [Vec<DVec3>], tags: &[u32], cell: f64) -> SegmentGrid<'a> {
        let index = |p: DVec3| ((p.x / cell).floor() as i32, (p.y / cell).floor() as i32, (p.z / cell).floor() as i32);
        // Collect (cell, segment) pairs, then fill each cell once.
        let mut pairs: Vec<(u64, [DVec3; 2], u32)> = Vec::with_capacity(lines.iter().map(Vec::len).sum::<usize>() * 2);
        for (li, line) in lines.iter().enumerate() {
            let tag = tags.get(li).copied().unwrap_or(0);
            for w in line.windows(2) {
                let len = w[0].distance(w[1]);
                let samples = (4.0 * len / cell).ceil().max(1.0) as usize;
                let mut last = None;
                for k in 0..=samples {
                    let c = index(w[0].lerp(w[1], k as f64 / samples as f64));
                    if last != Some(c) {
                        pairs.push((cell_key(c), [w[0], w[1]], tag));
                        last = Some(c);
                    }
                }
            }
            if line.len() == 1 {
                pairs.push((cell_key(index(line[0])), [line[0], line[0]], tag));
            }
        }
        pairs.sort_unstable_by_key(|p| p.0);
        let mut cells = Cells::default();
        cells.reserve(pairs.len() / 4 + 1);
        for group in pairs.chunk_by(|a, b| a.0 == b.0) {
            cells.insert(group[0].0, group.iter().map(|&(_, seg, tag)| (seg, tag)).collect());
        }
        SegmentGrid { cell, cells, _lines: std::marker::PhantomData }
    }

    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Distance from `p` to the reference when it is below `limit` (which
    /// must be at most half a cell); otherwise some value >= `limit`.
    pub fn distance_within(&self, p: DVec3, limit: f64) -> f64 {
        self.distance_except(p, limit, u32::MAX)
    }

    /// As [`SegmentGrid::distance_within`], ignoring lines tagged `skip`.
    pub fn distance_except(&self, p: DVec3, limit: f64, skip: u32) -> f64 {
        let cell = self.cell;
        // The 2 x 2 x 2 block of cells around p holds the ball of radius cell / 2.
        let q = p / cell - DVec3::splat(0.5);
        let c = (q.x.floor() as i32, q.y.floor() as i32, q.z.floor() as i32);
        let mut best = f64::INFINITY;
        let mut best2 = limit * limit;
        for dx in 0..=1 {
            for dy in 0..=1 {
                for dz in 0..=1 {
                    let Some(v) = self.cells.get(&cell_key((c.0 + dx, c.1 + dy, c.2 + dz))) else { continue };
                    for ([a, b], tag) in v {
                        if *tag == skip {
                            continue;
                        }
                        let d2 = segment_distance_squared(*a, *b, p);
                        if d2 < best2 {
                            best2 = d2;
                            best = d2.sqrt();
                        }
                    }
                }
            }
        }
        if best.is_finite() {
            best
        } else {
            limit.max(0.0) + 1.0
        }
    }
}

/// Squared distance from `x` to segment `a`–`b`.
fn segment_distance_squared(a: DVec3, b: DVec3, x: DVec3) -> f64 {
    let v = b - a;
    let vv = v.length_squared();
    let t = if vv > 0.0 { ((x - a).dot(v) / vv).clamp(0.0, 1.0) } else { 0.0 };
    (a + v * t).distance_squared(x)
}
