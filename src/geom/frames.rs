//! Tool frames along a path (paper §4, Eqs. 13–17): travel direction `T` as
//! the normalised central-difference gradient (Eq. 13), `V = N × T`,
//! `R = −[V T N]` (Eq. 14), roll/pitch/yaw (Eqs. 15–17) and KUKA A, B, C
//! with `R = Rz(A)·Ry(B)·Rx(C)`.

use glam::{DMat3, DVec3};

/// Below this, `cos B` is taken as zero (gimbal lock, `|B| = 90°`).
const GIMBAL: f64 = 1e-12;

/// How the tool's rotation about the normal is chosen along a pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "kebab-case")]
pub enum Twist {
    /// Tool x along the travel direction at every point (Eq. 13).
    #[default]
    Travel,
    /// Tool x along travel at the first point, then the previous x projected
    /// onto the new tangent plane, so the wrist does not spin on curved passes.
    Minimal,
}

/// The tool's rotation about its own axis (z, toward the surface), for a
/// tool symmetric about it (a probe, a nozzle): the robot program chooses
/// it; the tool axis and the TCP do not depend on it.
///
/// In JSON `"free"`, `"follow"` or `{"fixed": DEG}`; on the command line
/// `free`, `follow` or `fixed:DEG` ([`Spin::from_str`](std::str::FromStr)).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "lowercase")]
pub enum Spin {
    /// Chosen by the robot program, smoothly along each pass and across the
    /// links, to keep the wrist clear of its singularity, the joints inside
    /// their limits and below their rated speeds, with the least turning.
    #[default]
    Free,
    /// Tool x along the travel direction at every point (Eq. 13).
    Follow,
    /// No turning about the tool axis (the steady frame: each point's x is
    /// the previous x laid into the new tangent plane, from pass to pass),
    /// with x at this angle (degrees, about the tool z) from the travel
    /// direction at the first point.
    Fixed(f64),
}

impl std::str::FromStr for Spin {
    type Err = String;

    /// `free`, `follow` or `fixed:DEG`.
    fn from_str(s: &str) -> Result<Spin, String> {
        let bad = || format!("spin {s:?}: expected free, follow or fixed:DEG (degrees about the tool axis)");
        match s {
            "free" => Ok(Spin::Free),
            "follow" => Ok(Spin::Follow),
            _ => match s.strip_prefix("fixed:").map(str::parse::<f64>) {
                Some(Ok(deg)) if deg.is_finite() => Ok(Spin::Fixed(deg)),
                _ => Err(bad()),
            },
        }
    }
}

impl std::fmt::Display for Spin {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Spin::Free => f.write_str("free"),
            Spin::Follow => f.write_str("follow"),
            Spin::Fixed(deg) => write!(f, "fixed:{deg}"),
        }
    }
}

/// The signed angle (radians) about unit `z` from `a` to `b` (both taken
/// perpendicular to `z`).
pub fn angle_about(z: DVec3, a: DVec3, b: DVec3) -> f64 {
    libm::atan2(z.dot(a.cross(b)), a.dot(b) - z.dot(a) * z.dot(b))
}

/// Eq. 13: unit travel directions of a polyline, central differences inside,
/// one-sided at the ends. A single point (or coincident neighbours) gets zero.
pub fn travel_directions(points: &[DVec3]) -> Vec<DVec3> {
    let n = points.len();
    (0..n)
        .map(|i| {
            if n < 2 {
                return DVec3::ZERO;
            }
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (points[b] - points[a]).normalize_or_zero()
        })
        .collect()
}

/// The part of `t` perpendicular to unit `n`, normalised; if `t` is (nearly)
/// parallel to `n` or zero, any unit vector perpendicular to `n`.
pub fn tangent_to(n: DVec3, t: DVec3) -> DVec3 {
    let p = t - n * n.dot(t);
    if p.length_squared() > 1e-18 {
        p.normalize()
    } else {
        n.any_orthonormal_vector()
    }
}

/// Eq. 14: `R = −[V T N]` with `V = N × T` (T first made perpendicular to N,
/// so R is a rotation to rounding: third column −N, second −T).
pub fn paper_rotation(n: DVec3, t: DVec3) -> DMat3 {
    let n = n.normalize();
    let t = tangent_to(n, t);
    let v = n.cross(t);
    DMat3::from_cols(-v, -t, -n)
}

/// The tool frame: z along −N (toward the surface), x along the travel
/// direction `t` (projected onto the tangent plane), y = z × x.
pub fn tool_rotation(n: DVec3, t: DVec3) -> DMat3 {
    let z = -n.normalize();
    let x = tangent_to(z, t);
    DMat3::from_cols(x, z.cross(x), z)
}

/// Tool rotations for one continuous run of points with normals, following
/// `twist`. Travel directions come from Eq. 13 on the points. With
/// [`Twist::Minimal`], `seed` (if any) is the x axis carried in from the
/// previous run; otherwise the first point takes x along travel.
pub fn tool_rotations(points: &[DVec3], normals: &[DVec3], twist: Twist, seed: Option<DVec3>) -> Vec<DMat3> {
    let travel = travel_directions(points);
    let mut out: Vec<DMat3> = Vec::with_capacity(points.len());
    for (&n, &t) in normals.iter().zip(&travel) {
        let carried = out.last().map(|r| r.x_axis).or(seed);
        let r = match (twist, carried) {
            (Twist::Minimal, Some(x)) => tool_rotation(n, x),
            _ => tool_rotation(n, t),
        };
        out.push(r);
    }
    out
}

/// Eqs. 15–17: (roll α, pitch β, yaw γ) in radians with `R = Rz(α)·Ry(β)·Rx(γ)`;
/// at `|β| = 90°` α is 0 and γ takes the whole rotation.
///
/// The trigonometry is `libm`'s, not the platform's: the same bits natively
/// and in WebAssembly, so the page writes the same path file and KRL as the CLI.
pub fn roll_pitch_yaw(r: &DMat3) -> [f64; 3] {
    use libm::{atan2, hypot};
    // glam is column-major: r.col(j)[i] is R_(i+1)(j+1).
    let m = |i: usize, j: usize| r.col(j)[i];
    let cb = hypot(m(0, 0), m(1, 0));
    let beta = atan2(-m(2, 0), cb);
    if cb < GIMBAL {
        let gamma = beta.signum() * atan2(m(0, 1), m(1, 1));
        [0.0, beta, gamma]
    } else {
        [atan2(m(1, 0), m(0, 0)), beta, atan2(m(2, 1), m(2, 2))]
    }
}

/// KUKA A, B, C in degrees of a rotation: `R = Rz(A)·Ry(B)·Rx(C)`.
///
/// ```
/// use mft::geom::frames::{abc_from_matrix, matrix_from_abc};
/// let abc = abc_from_matrix(&matrix_from_abc([30.0, -45.0, 170.0]));
/// assert!((abc[0] - 30.0).abs() < 1e-9 && (abc[1] + 45.0).abs() < 1e-9 && (abc[2] - 170.0).abs() < 1e-9);
/// ```
pub fn abc_from_matrix(r: &DMat3) -> [f64; 3] {
    roll_pitch_yaw(r).map(f64::to_degrees)
}

/// The rotation `Rz(A)·Ry(B)·Rx(C)` of KUKA A, B, C in degrees.
pub fn matrix_from_abc(abc: [f64; 3]) -> DMat3 {
    let [a, b, c] = abc.map(f64::to_radians);
    DMat3::from_rotation_z(a) * DMat3::from_rotation_y(b) * DMat3::from_rotation_x(c)
}

/// Largest deviation of `rᵀ·r` from the identity (0 for an exact rotation).
pub fn orthonormality_error(r: &DMat3) -> f64 {
    let e = r.transpose() * *r - DMat3::IDENTITY;
    e.to_cols_array().iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DMat3, b: DMat3, tol: f64) -> bool {
        (a - b).to_cols_array().iter().all(|x| x.abs() <= tol)
    }

    #[test]
    fn paper_frame_is_a_rotation_with_minus_n_third() {
        let n = DVec3::new(0.3, -0.2, 0.9).normalize();
        let t = DVec3::new(1.0, 0.4, 0.05);
        let r = paper_rotation(n, t);
        assert!(orthonormality_error(&r) < 1e-12);
        assert!((r.determinant() - 1.0).abs() < 1e-12);
        assert!((r.z_axis + n).length() < 1e-12);
        assert!(r.y_axis.dot(t) < 0.0, "second column is −T");
    }

    #[test]
    fn tool_frame_points_at_surface_with_x_along_travel() {
        let n = DVec3::new(-0.1, 0.5, 0.8).normalize();
        let t = DVec3::new(0.7, 0.7, 0.0);
        let r = tool_rotation(n, t);
        assert!(orthonormality_error(&r) < 1e-12);
        assert!((r.determinant() - 1.0).abs() < 1e-12);
        assert!((r.z_axis + n).length() < 1e-12);
        assert!(r.x_axis.dot(n).abs() < 1e-12 && r.x_axis.dot(t) > 0.0);
    }

    #[test]
    fn tool_frame_is_the_paper_frame_turned_about_the_normal() {
        // Eq. 14's R = −[V T N] has x = −V, y = −T; the tool frame has x = T,
        // y = −V: the same z, turned by −90° about it.
        let n = DVec3::new(0.2, 0.3, 0.9).normalize();
        let t = DVec3::new(-0.4, 1.0, 0.1);
        let turned = paper_rotation(n, t) * DMat3::from_rotation_z(-std::f64::consts::FRAC_PI_2);
        assert!(close(turned, tool_rotation(n, t), 1e-12));
    }

    #[test]
    fn abc_round_trips_including_gimbal_lock() {
        let cases = [[10.0, 20.0, 30.0], [-170.0, 5.0, 179.0], [0.0, 89.999, -45.0], [120.0, -60.0, 0.5]];
        for abc in cases {
            let r = matrix_from_abc(abc);
            let back = abc_from_matrix(&r);
            for k in 0..3 {
                assert!((back[k] - abc[k]).abs() < 1e-9, "{abc:?} -> {back:?}");
            }
        }
        for b in [90.0, -90.0] {
            let r = matrix_from_abc([30.0, b, 40.0]);
            let back = abc_from_matrix(&r);
            assert!(close(matrix_from_abc(back), r, 1e-12), "{back:?}");
            assert_eq!(back[0], 0.0);
        }
    }

    #[test]
    fn central_differences_follow_a_circle() {
        // Points on a circle r=400 in the xz plane: the gradient is the tangent.
        let pts: Vec<DVec3> = (0..20)
            .map(|i| {
                let a = i as f64 * 0.05;
                DVec3::new(400.0 * a.sin(), 0.0, 400.0 * a.cos())
            })
            .collect();
        let t = travel_directions(&pts);
        for (i, ti) in t.iter().enumerate().take(19).skip(1) {
            let a = i as f64 * 0.05;
            let exact = DVec3::new(a.cos(), 0.0, -a.sin());
            assert!((*ti - exact).length() < 1e-12);
        }
    }

    #[test]
    fn spin_reads_and_writes_as_on_the_command_line() {
        for (text, spin) in [("free", Spin::Free), ("follow", Spin::Follow), ("fixed:-30.5", Spin::Fixed(-30.5))] {
            assert_eq!(text.parse::<Spin>(), Ok(spin));
            assert_eq!(spin.to_string(), text);
        }
        for bad in ["", "fixed", "fixed:", "fixed:inf", "spin", "Free"] {
            let e = bad.parse::<Spin>().unwrap_err();
            assert!(e.contains("free, follow or fixed:DEG"), "{e}");
        }
        let json = serde_json::to_string(&[Spin::Free, Spin::Follow, Spin::Fixed(30.0)]).unwrap();
        assert_eq!(json, r#"["free","follow",{"fixed":30.0}]"#);
    }

    #[test]
    fn angle_about_is_signed_by_the_axis() {
        let a = angle_about(DVec3::Z, DVec3::X, DVec3::Y);
        assert!((a - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((angle_about(-DVec3::Z, DVec3::X, DVec3::Y) + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn minimal_twist_keeps_x_steady_where_travel_turns() {
        // A plane z=0 walked along a zigzag: travel turns by 90°, the
        // minimal-twist x does not, the travel x does.
        let pts = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::new(2.0, 1.0, 0.0)];
        let n = [DVec3::Z; 4];
        let steady = tool_rotations(&pts, &n, Twist::Minimal, None);
        let travel = tool_rotations(&pts, &n, Twist::Travel, None);
        assert!(steady.iter().all(|r| (r.x_axis - steady[0].x_axis).length() < 1e-12));
        assert!((travel[2].x_axis - travel[0].x_axis).length() > 0.3);
    }
}
