//! The zero of a function along a straight segment, by the Illinois
//! variant of regula falsi: a handful of evaluations for a nearly linear
//! function (the distance from the reference along a short boundary edge).

use glam::DVec3;

/// A point of segment `a`–`b` where `f` is zero, given `fa = f(a)` and
/// `fb = f(b)` of opposite signs (or one of them zero).
///
/// Returns the first point found where `f` is within 1e-10 of zero, or
/// where the bracket around the zero has shrunk under 1e-9 mm; a step
/// of `f` (no zero) gives the point of the step. After 50 evaluations it
/// returns the middle of the bracket left. With `fa` and `fb` of the same
/// sign the answer is some point of the segment.
///
/// ```
/// use glam::DVec3;
/// use mft::geom::root_on_segment;
/// // Where the segment from the centre of a sphere of radius 3 leaves it.
/// let f = |p: DVec3| p.length() - 3.0;
/// let (a, b) = (DVec3::ZERO, DVec3::new(4.0, 4.0, 2.0));
/// let p = root_on_segment(&f, a, f(a), b, f(b));
/// assert!(p.distance(DVec3::new(2.0, 2.0, 1.0)) < 1e-9);
/// ```
pub fn root_on_segment(f: &dyn Fn(DVec3) -> f64, a: DVec3, fa: f64, b: DVec3, fb: f64) -> DVec3 {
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// `f` and the number of times it was called.
    fn counted(f: impl Fn(DVec3) -> f64) -> (impl Fn(DVec3) -> f64, std::rc::Rc<Cell<usize>>) {
        let calls = std::rc::Rc::new(Cell::new(0));
        let c = calls.clone();
        (
            move |p| {
                c.set(c.get() + 1);
                f(p)
            },
            calls,
        )
    }

    #[test]
    fn a_linear_function_in_one_evaluation() {
        let (f, calls) = counted(|p: DVec3| 2.0 * p.x - 3.0);
        let (a, b) = (DVec3::new(0.0, 1.0, 0.0), DVec3::new(4.0, 1.0, 0.0));
        assert_eq!(root_on_segment(&f, a, f(a), b, f(b)), DVec3::new(1.5, 1.0, 0.0));
        assert_eq!(calls.get(), 3); // f(a), f(b), then the root
                                    // From either end.
        assert_eq!(root_on_segment(&f, b, f(b), a, f(a)), DVec3::new(1.5, 1.0, 0.0));
    }

    #[test]
    fn a_curved_function_in_a_few() {
        // The distance from a point minus 5: the circle of radius 5 about (0, 3, 0)
        // crosses the x axis at x = 4.
        let (f, calls) = counted(|p: DVec3| p.distance(DVec3::new(0.0, 3.0, 0.0)) - 5.0);
        let (a, b) = (DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0));
        let (fa, fb) = (f(a), f(b));
        let p = root_on_segment(&f, a, fa, b, fb);
        assert!(p.distance(DVec3::new(4.0, 0.0, 0.0)) < 1e-9, "{p}");
        assert!(calls.get() - 2 <= 8, "{} evaluations", calls.get() - 2);
    }

    #[test]
    fn a_step_gives_the_point_of_the_step() {
        let f = |p: DVec3| if p.x < 0.3 { -1.0 } else { 1.0 };
        let p = root_on_segment(&f, DVec3::ZERO, -1.0, DVec3::X, 1.0);
        assert!((p.x - 0.3).abs() < 1e-9, "{p}");
    }
}
