//! The point of a straight segment closest to a point, and the distance
//! between them: the measure of the polyline simplifier, of resampling and
//! of the reference grids.

use glam::DVec3;

/// The point of segment `a`–`b` nearest `p` (`a` when the segment has no
/// length).
///
/// ```
/// use glam::DVec3;
/// use mft::geom::closest_on_segment;
/// let (a, b) = (DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0));
/// assert_eq!(closest_on_segment(DVec3::new(4.0, 3.0, 0.0), a, b), DVec3::new(4.0, 0.0, 0.0));
/// assert_eq!(closest_on_segment(DVec3::new(-4.0, 3.0, 0.0), a, b), a);
/// ```
#[inline]
pub fn closest_on_segment(p: DVec3, a: DVec3, b: DVec3) -> DVec3 {
    let v = b - a;
    let vv = v.length_squared();
    let t = if vv > 0.0 { ((p - a).dot(v) / vv).clamp(0.0, 1.0) } else { 0.0 };
    a + v * t
}

/// Distance from `p` to segment `a`–`b`.
#[inline]
pub fn distance_to_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    closest_on_segment(p, a, b).distance(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beside_beyond_and_on_a_point() {
        let (a, b) = (DVec3::new(1.0, 1.0, 1.0), DVec3::new(1.0, 5.0, 1.0));
        assert_eq!(distance_to_segment(DVec3::new(4.0, 3.0, 5.0), a, b), 5.0);
        assert_eq!(closest_on_segment(DVec3::new(4.0, 3.0, 5.0), a, b), DVec3::new(1.0, 3.0, 1.0));
        assert_eq!(distance_to_segment(DVec3::new(1.0, 8.0, 5.0), a, b), 5.0);
        assert_eq!(distance_to_segment(DVec3::new(1.0, -2.0, 1.0), a, b), 3.0);
        assert_eq!(distance_to_segment(DVec3::new(4.0, 5.0, 1.0), a, a), 5.0);
    }
}
