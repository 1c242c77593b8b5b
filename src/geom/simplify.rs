//! Douglas–Peucker simplification of a polyline: the fewest points keeping
//! every dropped point within a tolerance of the simplified line. The
//! offsets measure from the simplified reference.

use glam::DVec3;

use super::segment::distance_to_segment;

/// The points of `line` that Douglas–Peucker keeps at tolerance `tol`: both
/// ends, and between two kept points the one farthest from the segment
/// joining them while it is farther than `tol`. Every dropped point lies
/// within `tol` of the segment between the kept points around it. A line of
/// fewer than three points comes back as it is.
///
/// ```
/// use glam::DVec3;
/// use mft::geom::simplify;
/// let p = |x: f64, y: f64| DVec3::new(x, y, 0.0);
/// let line = [p(0.0, 0.0), p(1.0, 0.1), p(2.0, -0.1), p(3.0, 5.0), p(4.0, 6.0), p(5.0, 7.0)];
/// assert_eq!(simplify(&line, 0.5), [p(0.0, 0.0), p(2.0, -0.1), p(3.0, 5.0), p(5.0, 7.0)]);
/// ```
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
            let e = distance_to_segment(line[i], line[a], line[b]);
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

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> DVec3 {
        DVec3::new(x, y, 0.0)
    }

    #[test]
    fn a_straight_line_keeps_its_ends() {
        let line: Vec<DVec3> = (0..=10).map(|i| p(i as f64, 2.0 * i as f64)).collect();
        assert_eq!(simplify(&line, 1e-9), [p(0.0, 0.0), p(10.0, 20.0)]);
        assert_eq!(simplify(&line[..2], 1.0), line[..2]);
        assert_eq!(simplify(&[], 1.0), []);
    }

    #[test]
    fn a_tooth_is_kept_while_it_is_higher_than_the_tolerance() {
        let line = [p(0.0, 0.0), p(1.0, 0.0), p(2.0, 1.0), p(3.0, 0.0), p(4.0, 0.0)];
        assert_eq!(simplify(&line, 1.01), [p(0.0, 0.0), p(4.0, 0.0)]);
        // Its feet are 1/√5 from the flanks.
        assert_eq!(simplify(&line, 0.99), [p(0.0, 0.0), p(2.0, 1.0), p(4.0, 0.0)]);
        assert_eq!(simplify(&line, 0.44), line);
    }

    #[test]
    fn every_dropped_point_is_within_the_tolerance() {
        let line: Vec<DVec3> =
            (0..200).map(|i| i as f64 * 0.05).map(|t| DVec3::new(100.0 * t.cos(), 100.0 * t.sin(), 10.0 * t)).collect();
        for tol in [0.2, 1.0, 5.0, 20.0] {
            let kept = simplify(&line, tol);
            assert!(kept.len() < line.len() && kept[0] == line[0] && kept.last() == line.last());
            let mut k = 0;
            for q in &line {
                if *q == kept[k + 1] {
                    k += 1;
                    if k + 1 == kept.len() {
                        break;
                    }
                } else if *q != kept[k] {
                    assert!(distance_to_segment(*q, kept[k], kept[k + 1]) <= tol, "tol {tol}");
                }
            }
        }
    }
}
