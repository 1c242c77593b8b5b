//! The length of a walk along a plane section (paper §3, "the curvilinear
//! distance ... cumulating the distances between consecutive points").
//!
//! Summing every facet-to-facet chord counts the mesh's faceting: where
//! skinny facets sag by different amounts (a scan's noise, a coarse
//! tessellation of a tight curve) the section zigzags and its polyline is
//! longer than the surface it samples, by up to a quarter on the shared
//! ellipsoid's tips. So the section is measured in panels instead, each
//! its straight chord plus how much longer than its chord the smooth
//! surface is there. That bulge is measured on the section's points lifted
//! onto the smooth surface the vertices sample ([`super::lift`]), by
//! Richardson's extrapolation of the lifted chord `c` and the two chords
//! through the middle `h`, `(4h − c) / 3`: on a circular arc of turning θ
//! within θ⁴/7680 of the arc. The middle and ends are smoothed by a
//! least-squares quadratic of the panel's lifted points where it turns
//! gently, so that what sag is left enters through no single point.
//! A panel ends at a chord of `panel` mm or where the section has turned
//! by about 60° (tight bends stay near exact); on a plane the length is
//! the straight distance.
//!
//! Why the chord between the mesh points and not between the lifted ones:
//! path points lie on the facets, and the spacing a user measures between
//! passes is between those points. Where both ends of a walk sit in facets
//! sagging 1 mm under a surface of radius 250 mm, the lifted chord would be
//! 0.4% longer than the one between the points.

use glam::DVec3;

/// A panel ends once its two half chords differ in direction by this much
/// (cos 15°: the section has turned by about 60° over the panel), judged
/// once its chord spans half a panel so that facet zigzag does not count.
const COS_MAX_HALF_TURN: f64 = 0.965_925_826_289_068_3;

/// A panel ends where the section comes back toward its start only once
/// its widest chord is this share of a panel: below that a chord shrinks at
/// a facet kink (skinny facets sagging by different amounts), not a turn.
/// A tube the walk can go `panel` mm around is at least panel / π wide.
const COME_BACK_WIDTH: f64 = 0.25;

/// Measures a section walked point by point. [`advance`](Self::advance)
/// is cheap; the Richardson lengths are worked out only where a panel ends
/// or a caller asks ([`length`](Self::length)), since a walk needs them
/// only near its target.
#[derive(Debug, Clone)]
pub struct SectionLength {
    panel: f64,
    /// Length of the panels already closed.
    closed: f64,
    /// The current panel.
    points: Panel,
    /// The longest chord of the current panel so far, squared.
    widest2: f64,
    /// When the last point closed a panel: that panel and the length
    /// before it (for [`length_before`](Self::length_before)).
    previous: Option<(Panel, f64)>,
    /// A closed panel's room, for the next.
    spare: Panel,
}

/// A panel's points: on the mesh and lifted (only once some point is
/// lifted at all: on flat ground the two are the same), each with the
/// length of polyline walked to it from the panel's start.
#[derive(Debug, Clone, Default)]
struct Panel {
    mesh: Vec<(f64, DVec3)>,
    /// Empty until a point is lifted.
    lifted: Vec<(f64, DVec3)>,
}

impl Panel {
    /// Empties the panel (keeping its room) and starts it at `p` (lifted: `q`).
    fn restart(&mut self, p: DVec3, q: DVec3) {
        self.mesh.clear();
        self.lifted.clear();
        self.mesh.push((0.0, p));
        if q != p {
            self.lifted.push((0.0, q));
        }
    }

    fn push(&mut self, p: DVec3, raw: f64, q: DVec3) {
        if q != p && self.lifted.is_empty() {
            self.lifted.extend_from_slice(&self.mesh);
        }
        if let Some(&(walked, last)) = self.lifted.last() {
            self.lifted.push((walked + q.distance(last), q));
        }
        let walked = self.mesh[self.mesh.len() - 1].0 + raw;
        self.mesh.push((walked, p));
    }

    fn len(&self) -> usize {
        self.mesh.len()
    }

    /// The mesh chord plus the lifted points' Richardson length less their
    /// chord, and whether they turn by more than 15° over the panel.
    fn length(&self) -> (f64, bool) {
        self.length_of(self.len())
    }

    /// As [`length`](Self::length), for the panel's first `n` points.
    fn length_of(&self, n: usize) -> (f64, bool) {
        if self.lifted.is_empty() {
            return richardson(&self.mesh[..n]);
        }
        let chord = |v: &[(f64, DVec3)]| v[0].1.distance(v[n - 1].1);
        let (along, turns) = richardson(&self.lifted[..n]);
        (chord(&self.mesh) + (along - chord(&self.lifted)).max(0.0), turns)
    }

    /// At least [`length`](Self::length): the polyline, or the mesh chord
    /// and the lifted polyline's excess over its chord.
    fn upper_bound(&self) -> f64 {
        let n = self.len();
        match self.lifted.last() {
            None => self.mesh[n - 1].0,
            Some(&(walked, last)) => {
                self.mesh[0].1.distance(self.mesh[n - 1].1) + (walked - self.lifted[0].1.distance(last)).max(0.0)
            }
        }
    }
}

impl SectionLength {
    /// Starts at `start` (lifted onto the smooth surface: `lifted`);
    /// panels with chords of at most `panel` mm.
    pub fn new(start: DVec3, lifted: DVec3, panel: f64) -> SectionLength {
        let mut points = Panel::default();
        points.restart(start, lifted);
        SectionLength {
            panel: panel.max(1e-9),
            closed: 0.0,
            points,
            widest2: 0.0,
            previous: None,
            spare: Panel::default(),
        }
    }

    /// Adds `p`, the next point of the section, `raw` mm of polyline after
    /// the previous one, and `lifted`, the point of the smooth surface over it.
    pub fn advance(&mut self, p: DVec3, raw: f64, lifted: DVec3) {
        self.points.push(p, raw, lifted);
        let walked = self.points.mesh[self.points.len() - 1].0;
        let chord2 = self.points.mesh[0].1.distance_squared(p);
        self.widest2 = self.widest2.max(chord2);
        // A panel ends at its full chord, where the section has turned far,
        // where it comes back toward the panel's start (a tight tube), or
        // after twice its length of polyline. The turn is looked at only
        // once the polyline is 2% longer than the chord (a 60° turn makes it
        // 4.7% longer): a straight-ish section skips the arithmetic.
        let ends = chord2 >= self.panel * self.panel
            || (chord2 < 0.81 * self.widest2
                && self.widest2 >= COME_BACK_WIDTH * COME_BACK_WIDTH * self.panel * self.panel)
            || walked >= 2.0 * self.panel
            || (chord2 >= 0.25 * self.panel * self.panel
                && walked * walked >= 1.0404 * chord2
                && self.points.length().1);
        if ends {
            let before = self.closed;
            self.closed += self.points.length().0;
            let mut next = match self.previous.take() {
                Some((v, _)) => v,
                None => std::mem::take(&mut self.spare),
            };
            next.restart(p, lifted);
            let done = std::mem::replace(&mut self.points, next);
            self.widest2 = 0.0;
            self.previous = Some((done, before));
        } else if let Some((v, _)) = self.previous.take() {
            self.spare = v;
        }
    }

    /// The measured length from the start to the last point added.
    pub fn length(&self) -> f64 {
        match self.points.len() {
            1 => self.closed,
            _ => self.closed + self.points.length().0,
        }
    }

    /// The measured length from the start to the point before the last.
    pub fn length_before(&self) -> f64 {
        let (points, base) = match &self.previous {
            Some((v, before)) => (v, *before),
            None => (&self.points, self.closed),
        };
        match points.len() {
            0..=2 => base,
            n => base + points.length_of(n - 1).0,
        }
    }

    /// The panel holding the last point added: the length before it and
    /// its first point.
    pub fn last_panel(&self) -> (f64, DVec3) {
        match &self.previous {
            Some((v, before)) => (*before, v.mesh[0].1),
            None => (self.closed, self.points.mesh[0].1),
        }
    }

    /// The measured length from the start to `p` (lifted: `lifted`), a
    /// point on the section between the last two points added, `raw` mm of
    /// polyline after the one before the last.
    pub fn length_ending_at(&mut self, p: DVec3, raw: f64, lifted: DVec3) -> f64 {
        let (points, base) = match &mut self.previous {
            Some((v, before)) => (v, *before),
            None => (&mut self.points, self.closed),
        };
        let n = points.len();
        if n < 2 {
            return base;
        }
        // The last point swapped for p while the panel is measured.
        let walked = points.mesh[n - 2].0 + raw;
        let kept = std::mem::replace(&mut points.mesh[n - 1], (walked, p));
        let lifts = !points.lifted.is_empty();
        let kept_lifted = lifts.then(|| {
            let l = &mut points.lifted;
            let w = l[n - 2].0 + lifted.distance(l[n - 2].1);
            std::mem::replace(&mut l[n - 1], (w, lifted))
        });
        let length = base + points.length().0;
        points.mesh[n - 1] = kept;
        if let Some(k) = kept_lifted {
            points.lifted[n - 1] = k;
        }
        length
    }

    /// At least [`length`](Self::length), without the arithmetic: the
    /// closed panels, and the current one's chord and how much longer than
    /// its chord the lifted polyline is.
    pub fn upper_bound(&self) -> f64 {
        self.closed + self.points.upper_bound()
    }
}

/// A panel's Richardson length `(4h − c) / 3` (never less than its chord
/// nor more than its polyline: a crease), and whether its two half chords
/// differ in direction by more than 15°. With enough points the three are
/// the panel's [`smoothed`] start, middle and end, so that facet sag at one
/// point does not enter; where those turn by more, the panel's own points.
fn richardson(points: &[(f64, DVec3)]) -> (f64, bool) {
    let (first, last) = (points[0].1, points[points.len() - 1]);
    let chord = first.distance(last.1);
    let smooth = smoothed(points, chord);
    if let Some((s0, sm, s1)) = smooth {
        let (h1, h2) = (sm - s0, s1 - sm);
        let (l1, l2) = (h1.length(), h2.length());
        if h1.dot(h2) >= COS_MAX_HALF_TURN * l1 * l2 {
            // The smoothed ends may sit off the chord: only the bulge counts.
            let length = chord + 4.0 * (l1 + l2 - s0.distance(s1)) / 3.0;
            return (length.max(chord).min(last.0), false);
        }
    }
    let mid = point_at(points, 0.5 * last.0);
    let (h1, h2) = (mid - first, last.1 - mid);
    let (l1, l2) = (h1.length(), h2.length());
    let length = ((4.0 * (l1 + l2) - chord) / 3.0).max(chord).min(last.0);
    (length, smooth.is_some() || h1.dot(h2) < COS_MAX_HALF_TURN * l1 * l2)
}

/// Fewest points of a panel for [`smoothed`].
const MIN_SMOOTHED: usize = 6;

/// A panel's start, middle and end (at 0, ½ and 1 of its chord) on the
/// least-squares quadratic of its points' offsets from the chord, each
/// point weighted by the polyline around it; `None` with fewer than
/// [`MIN_SMOOTHED`] points or too few distinct ones.
fn smoothed(points: &[(f64, DVec3)], chord: f64) -> Option<(DVec3, DVec3, DVec3)> {
    let n = points.len();
    if n < MIN_SMOOTHED || chord <= 0.0 {
        return None;
    }
    let p0 = points[0].1;
    let u = (points[n - 1].1 - p0) / chord;
    // Moments Σ w x^k (k = 0..4) and Σ w x^k · offset (k = 0..2), x in [−½, ½].
    let (mut m, mut r) = ([0.0; 5], [DVec3::ZERO; 3]);
    for i in 0..n {
        let w = 0.5 * (points[(i + 1).min(n - 1)].0 - points[i.saturating_sub(1)].0);
        let q = points[i].1 - p0;
        let along = q.dot(u);
        let (x, off) = (along / chord - 0.5, q - u * along);
        let x2 = x * x;
        for (k, xk) in [1.0, x, x2, x2 * x, x2 * x2].into_iter().enumerate() {
            m[k] += w * xk;
        }
        for (k, xk) in [1.0, x, x2].into_iter().enumerate() {
            r[k] += off * (w * xk);
        }
    }
    let normal = glam::DMat3::from_cols(
        DVec3::new(m[0], m[1], m[2]),
        DVec3::new(m[1], m[2], m[3]),
        DVec3::new(m[2], m[3], m[4]),
    );
    if normal.determinant().abs() <= 1e-9 * m[0].powi(3) {
        return None;
    }
    let inv = normal.inverse();
    // The fitted offset at x: Σ_k x^k Σ_j inv[k][j] r[j] (the matrix is symmetric).
    let at = |x: f64| -> DVec3 {
        let b = inv * DVec3::new(1.0, x, x * x);
        r[0] * b.x + r[1] * b.y + r[2] * b.z
    };
    Some((p0 + at(-0.5), p0 + u * (0.5 * chord) + at(0.0), p0 + u * chord + at(0.5)))
}

/// The point of a panel `walked` mm of polyline from its start.
fn point_at(points: &[(f64, DVec3)], walked: f64) -> DVec3 {
    let i = points.partition_point(|q| q.0 < walked).clamp(1, points.len() - 1);
    let (a, b) = (points[i - 1], points[i]);
    let t = if b.0 > a.0 { ((walked - a.0) / (b.0 - a.0)).clamp(0.0, 1.0) } else { 1.0 };
    a.1.lerp(b.1, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A circular arc of radius `r`, `n` points a step apart in angle.
    fn measure_arc(r: f64, turn: f64, n: usize, panel: f64, wiggle: f64) -> f64 {
        let at = |i: usize| {
            let a = turn * i as f64 / n as f64;
            let rr = r + if i % 2 == 1 { wiggle } else { 0.0 };
            DVec3::new(rr * a.cos(), rr * a.sin(), 0.0)
        };
        let mut m = SectionLength::new(at(0), at(0), panel);
        let mut before = 0.0;
        for i in 1..=n {
            m.advance(at(i), at(i).distance(at(i - 1)), at(i));
            // The lengths grow, and the cheap bound is one.
            assert!(m.length_before() == before && m.length() >= before - 1e-9 && m.upper_bound() >= m.length());
            before = m.length();
        }
        m.length()
    }

    #[test]
    fn a_straight_section_measures_its_length() {
        let mut m = SectionLength::new(DVec3::ZERO, DVec3::ZERO, 10.0);
        for i in 1..=37 {
            let p = DVec3::new(0.7 * i as f64, 0.0, 0.0);
            m.advance(p, 0.7, p);
            assert!((m.length() - 0.7 * i as f64).abs() < 1e-12);
        }
    }

    #[test]
    fn arcs_measure_their_length_at_any_radius() {
        // A tube narrower than half a panel is measured in panels that end
        // where the section turns back: within 2% over a half turn.
        for (r, tol) in [(5.0, 2e-2), (20.0, 1e-3), (86.0, 1e-3), (400.0, 1e-3)] {
            // A quarter turn and a half turn, in 200 facets, panels of 29.4 mm.
            for turn in [0.5, 1.0].map(|k| k * std::f64::consts::PI) {
                let l = measure_arc(r, turn, 200, 29.4, 0.0);
                assert!((l - r * turn).abs() < tol * r * turn, "r {r}, turn {turn}: {l} vs {}", r * turn);
            }
        }
    }

    #[test]
    fn facet_zigzag_does_not_inflate_the_length() {
        // Every other point 0.8 mm off an r = 86 arc, 1.6 mm apart: the
        // polyline is about 12% longer than the arc; the panels 2% at most.
        let (r, turn, n) = (86.0, 0.6, 32);
        let zig = measure_arc(r, turn, n, 29.4, 0.8);
        let polyline: f64 = {
            let at = |i: usize| {
                let a = turn * i as f64 / n as f64;
                let rr = r + if i % 2 == 1 { 0.8 } else { 0.0 };
                DVec3::new(rr * a.cos(), rr * a.sin(), 0.0)
            };
            (1..=n).map(|i| at(i).distance(at(i - 1))).sum()
        };
        assert!(polyline > 1.1 * r * turn);
        assert!((zig - r * turn).abs() < 0.025 * r * turn, "{zig} vs {}", r * turn);
    }

    #[test]
    fn a_section_on_sagging_facets_measures_its_chord_and_the_smooth_bulge() {
        // The section crosses a 10°-faceted circle of radius 100 (facets
        // sag up to 0.38 mm); its points lifted onto the circle. The length
        // is the straight chord between the (sunken) end points plus how
        // much longer than its chord the arc is.
        let r = 100.0;
        let on = |a: f64| DVec3::new(r * a.cos(), r * a.sin(), 0.0);
        let facet = 10f64.to_radians();
        let sunk = |a: f64| {
            let k = (a / facet).floor();
            on(k * facet).lerp(on((k + 1.0) * facet), (a - k * facet) / facet)
        };
        let (start, end) = (0.013, 0.31);
        let angles: Vec<f64> = (0..=12).map(|i| start + (end - start) * i as f64 / 12.0).collect();
        let mut m = SectionLength::new(sunk(start), on(start), 50.0);
        for w in angles.windows(2) {
            m.advance(sunk(w[1]), sunk(w[1]).distance(sunk(w[0])), on(w[1]));
        }
        let turn = end - start;
        let expected = sunk(start).distance(sunk(end)) + r * turn - on(start).distance(on(end));
        assert!((m.length() - expected).abs() < 1e-3, "{} vs {expected}", m.length());
        // The chord between the sunken end points makes that shorter than
        // the arc: it is the 3D spacing between points on the facets.
        assert!(r * turn - expected > 0.02);
    }
}
