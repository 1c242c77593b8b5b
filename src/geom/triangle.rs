//! Closest point of a triangle to a point (Ericson, "Real-Time Collision
//! Detection", 5.1.5), used to check and snap points onto mesh faces; and
//! where a line crosses a triangle (Möller–Trumbore), for links and picking;
//! barycentric coordinates, for lifting points onto the smooth surface.

use glam::DVec3;

/// The point of triangle `a b c` nearest `p`.
pub fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    if denom.abs() < f64::MIN_POSITIVE {
        return a; // a degenerate triangle: a point of its hull
    }
    a + ab * (vb / denom) + ac * (vc / denom)
}

/// Where the line `origin + t·dir` crosses triangle `a b c`: the parameter
/// `t` (any sign), or None when it misses or runs parallel to the triangle
/// (|det| below `parallel` times the edge and direction lengths).
pub fn line_crosses_triangle(origin: DVec3, dir: DVec3, [a, b, c]: [DVec3; 3], parallel: f64) -> Option<f64> {
    let (e1, e2) = (b - a, c - a);
    let h = dir.cross(e2);
    let det = e1.dot(h);
    if det.abs() < parallel * e1.length() * e2.length() * dir.length() {
        return None;
    }
    let s = origin - a;
    let u = s.dot(h) / det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) / det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(e2.dot(q) / det)
}

/// Barycentric coordinates of `p` in the triangle (projected onto its
/// plane and clamped to it: a point a rounding error outside gets no
/// negative weight).
pub fn barycentric(p: DVec3, [a, b, c]: [DVec3; 3]) -> [f64; 3] {
    let (e1, e2, q) = (b - a, c - a, p - a);
    let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (q1, q2) = (q.dot(e1), q.dot(e2));
    let den = d11 * d22 - d12 * d12;
    if den <= 0.0 {
        return [1.0, 0.0, 0.0];
    }
    let v = ((d22 * q1 - d12 * q2) / den).clamp(0.0, 1.0);
    let w = ((d11 * q2 - d12 * q1) / den).clamp(0.0, 1.0 - v);
    [1.0 - v - w, v, w]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_projects_and_outside_clamps() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X * 2.0, DVec3::Y * 2.0);
        assert_eq!(closest_on_triangle(DVec3::new(0.5, 0.5, 3.0), a, b, c), DVec3::new(0.5, 0.5, 0.0));
        assert_eq!(closest_on_triangle(DVec3::new(-1.0, -1.0, 0.0), a, b, c), a);
        assert!(closest_on_triangle(DVec3::new(2.0, 2.0, 0.0), a, b, c).distance(DVec3::new(1.0, 1.0, 0.0)) < 1e-12);
    }
}
