//! Forward and inverse kinematics of ortho-parallel robots with a spherical
//! wrist (OPW; Brandstötter, Angerer, Hofbaur 2014): the 8 closed-form
//! solutions of a flange pose, indexed by KUKA's status bits S (§4, "8
//! different configurations"). Lengths mm, joint angles degrees.

use glam::{DAffine3, DMat3, DVec3};

/// Six joint angles A1..A6, degrees.
pub type Joints = [f64; 6];

/// OPW geometry (mm) with the joint zero offsets (deg) and sign corrections
/// that turn OPW angles into the controller's: `A = (θ + offset)·sign`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Opw {
    pub a1: f64,
    pub a2: f64,
    pub b: f64,
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
    pub c4: f64,
    pub offsets: [f64; 6],
    pub signs: [f64; 6],
}

/// A robot arm: kinematics, joint limits (deg) and axis speeds (deg/s).
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    pub name: &'static str,
    pub opw: Opw,
    pub limits: [(f64, f64); 6],
    pub speeds: [f64; 6],
}

/// Names accepted by [`robot_by_name`].
pub const KNOWN_ROBOTS: &[&str] = &["KR16 L6-2"];

/// The robot of a name in [`KNOWN_ROBOTS`] (case and `-`/`_`/space insensitive).
pub fn robot_by_name(name: &str) -> Option<Robot> {
    let key = |s: &str| s.chars().filter(char::is_ascii_alphanumeric).collect::<String>().to_ascii_lowercase();
    (key(name) == key("KR16 L6-2")).then(kr16_l6_2)
}

/// KUKA KR 16 L6-2 (the paper's robot). OPW lengths from public data, not a
/// datasheet. `a2` is positive: in ROS-Industrial's KR 16-2 URDF the A4
/// axis lies 35 mm below A3 with the arm stretched forward, so 35 mm below
/// it in the home pose too (the KR AGILUS models have it above, a2 < 0).
pub fn kr16_l6_2() -> Robot {
    Robot {
        name: "KR16 L6-2",
        opw: Opw {
            a1: 260.0,
            a2: 35.0,
            b: 0.0,
            c1: 675.0,
            c2: 680.0,
            c3: 970.0,
            c4: 115.0,
            offsets: [0.0, -90.0, 0.0, 0.0, 0.0, 0.0],
            signs: [-1.0, 1.0, 1.0, -1.0, 1.0, -1.0],
        },
        limits: [(-185.0, 185.0), (-155.0, 35.0), (-130.0, 154.0), (-350.0, 350.0), (-130.0, 130.0), (-350.0, 350.0)],
        // The KR 16-2's rated speeds. One public source gives the KR 16 L6-2's
        // wrist A4, A5, A6 as 335, 355, 647 °/s; the lower KR 16-2 values are
        // kept, so a path checked against them is within both.
        speeds: [156.0, 156.0, 156.0, 330.0, 330.0, 615.0],
    }
}

impl Opw {
    fn opw_angles(&self, q: &Joints) -> [f64; 6] {
        std::array::from_fn(|i| (q[i] * self.signs[i] - self.offsets[i]).to_radians())
    }

    fn joints_of(&self, t: &[f64; 6]) -> Joints {
        std::array::from_fn(|i| wrap180((t[i].to_degrees() + self.offsets[i]) * self.signs[i]))
    }

    /// Angle of the forearm offset `ψ = atan2(a2, c3)`; the arm is stretched
    /// at `θ3 = −ψ`.
    fn psi(&self) -> f64 {
        self.a2.atan2(self.c3)
    }

    /// A3 (deg) at which the arm is stretched: the boundary of status bit 1.
    pub fn stretched_a3(&self) -> f64 {
        (-self.psi().to_degrees() + self.offsets[2]) * self.signs[2]
    }

    /// Flange pose in the robot base frame.
    pub fn forward(&self, q: &Joints) -> DAffine3 {
        let t = self.opw_angles(q);
        let r1 = DMat3::from_rotation_z(t[0]);
        let r23 = DMat3::from_rotation_y(t[1] + t[2]);
        let r = r1 * r23 * DMat3::from_rotation_z(t[3]) * DMat3::from_rotation_y(t[4]) * DMat3::from_rotation_z(t[5]);
        DAffine3 { matrix3: r, translation: self.wrist_centre_of(&t) + r.z_axis * self.c4 }
    }

    /// The frames of the six moving links in the robot base frame, for
    /// drawing the arm: link `i` turns with axis A`i+1`. Link 1 sits at the
    /// base origin (z up A1); link 2 at the A2 axis; link 3 at the A3 axis;
    /// link 4 where A4 begins, `a2` along link 3's x from A3; link 5 at
    /// the wrist centre; link 6 at the flange (its pose is [`Opw::forward`]).
    /// In each, the link runs along its z (links 3 and 4 along x then z).
    pub fn link_frames(&self, q: &Joints) -> [DAffine3; 6] {
        let t = self.opw_angles(q);
        let frame = |matrix3: DMat3, translation: DVec3| DAffine3 { matrix3, translation };
        let r1 = DMat3::from_rotation_z(t[0]);
        let r2 = r1 * DMat3::from_rotation_y(t[1]);
        let r3 = r1 * DMat3::from_rotation_y(t[1] + t[2]);
        let r4 = r3 * DMat3::from_rotation_z(t[3]);
        let r5 = r4 * DMat3::from_rotation_y(t[4]);
        let r6 = r5 * DMat3::from_rotation_z(t[5]);
        let a2 = r1 * DVec3::new(self.a1, self.b, 0.0) + DVec3::new(0.0, 0.0, self.c1);
        let a3 = a2 + r2 * DVec3::new(0.0, 0.0, self.c2);
        let a4 = a3 + r3 * DVec3::new(self.a2, 0.0, 0.0);
        let wrist = a4 + r3 * DVec3::new(0.0, 0.0, self.c3);
        [
            frame(r1, DVec3::ZERO),
            frame(r2, a2),
            frame(r3, a3),
            frame(r4, a4),
            frame(r5, wrist),
            frame(r6, wrist + r6.z_axis * self.c4),
        ]
    }

    /// Wrist centre (intersection of A4, A5, A6) for OPW angles.
    fn wrist_centre_of(&self, t: &[f64; 6]) -> DVec3 {
        let arm = DVec3::new(self.a1, self.b, 0.0)
            + DMat3::from_rotation_y(t[1]) * DVec3::new(0.0, 0.0, self.c2)
            + DMat3::from_rotation_y(t[1] + t[2]) * DVec3::new(self.a2, 0.0, self.c3);
        DMat3::from_rotation_z(t[0]) * arm + DVec3::new(0.0, 0.0, self.c1)
    }

    /// The wrist centre expressed in the A1 frame (x forward, z up): its x
    /// is negative when the wrist is behind A1 (status bit 0).
    pub fn wrist_in_a1_frame(&self, q: &Joints) -> DVec3 {
        let t = self.opw_angles(q);
        DMat3::from_rotation_z(-t[0]) * self.wrist_centre_of(&t)
    }

    /// All 8 solutions of a flange pose; entry `s` has status bits S = s
    /// (bit0 wrist behind A1, bit1 A3 at or beyond stretched, bit2 A5 < 0),
    /// `None` where that configuration cannot reach the pose. Angles in
    /// (−180°, 180°]; limits are not applied.
    pub fn inverse(&self, flange: &DAffine3) -> [Option<Joints>; 8] {
        let r = flange.matrix3;
        let c = flange.translation - r.z_axis * self.c4;
        let mut out = [None; 8];
        for s in 0..8u8 {
            out[s as usize] = self.arm(c, s & 1 != 0, s & 2 != 0).map(|[t1, t2, t3]| {
                let w = wrist(&r, t1, t2 + t3, (s & 4 != 0) == (self.signs[4] > 0.0));
                self.joints_of(&[t1, t2, t3, w[0], w[1], w[2]])
            });
        }
        out
    }

    /// θ1, θ2, θ3 putting the wrist centre at `c`: shoulder in front of or
    /// behind A1, elbow on either side of the stretched arm.
    fn arm(&self, c: DVec3, behind: bool, beyond_stretched: bool) -> Option<[f64; 3]> {
        let rho2 = c.x * c.x + c.y * c.y - self.b * self.b;
        if rho2 < 0.0 {
            return None;
        }
        let rho = rho2.sqrt();
        let phi = c.y.atan2(c.x);
        let off = self.b.atan2(rho);
        let (t1, radial) = if behind { (phi + off - std::f64::consts::PI, -rho) } else { (phi - off, rho) };
        let (dx, dz) = (radial - self.a1, c.z - self.c1);
        let k = self.a2.hypot(self.c3);
        let cos_e = (dx * dx + dz * dz - self.c2 * self.c2 - k * k) / (2.0 * self.c2 * k);
        if cos_e.abs() > 1.0 + 1e-12 {
            return None;
        }
        // The elbow angle e = θ3 + ψ; e ≥ 0 ⇔ A3 at or beyond stretched
        // (for sign +1 on A3; a mirrored A3 flips the branch).
        let e_mag = cos_e.clamp(-1.0, 1.0).acos();
        let e = if beyond_stretched == (self.signs[2] > 0.0) { e_mag } else { -e_mag };
        let t2 = dx.atan2(dz) - (k * e.sin()).atan2(self.c2 + k * e.cos());
        Some([wrap_pi(t1), wrap_pi(t2), wrap_pi(e - self.psi())])
    }
}

/// θ4, θ5, θ6 from `M = (Rz(θ1)·Ry(θ23))ᵀ·R = Rz(θ4)·Ry(θ5)·Rz(θ6)` (ZYZ);
/// `negative` picks the solution with θ5 < 0.
fn wrist(r: &DMat3, t1: f64, t23: f64, negative: bool) -> [f64; 3] {
    let m = (DMat3::from_rotation_z(t1) * DMat3::from_rotation_y(t23)).transpose() * *r;
    let e = |i: usize, j: usize| m.col(j)[i];
    let t5 = e(0, 2).hypot(e(1, 2)).atan2(e(2, 2));
    let t4 = e(1, 2).atan2(e(0, 2));
    let t6 = e(2, 1).atan2(-e(2, 0));
    if negative {
        [wrap_pi(t4 + std::f64::consts::PI), -t5, wrap_pi(t6 + std::f64::consts::PI)]
    } else {
        [t4, t5, t6]
    }
}

impl Robot {
    /// Status bits S of a joint vector, from their definitions (not from
    /// the IK branch): bit0 wrist centre behind A1, bit1 A3 ≥ stretched
    /// angle, bit2 A5 < 0.
    pub fn status(&self, q: &Joints) -> u8 {
        let behind = self.opw.wrist_in_a1_frame(q).x < 0.0;
        let elbow = q[2] >= self.opw.stretched_a3();
        (behind as u8) | (elbow as u8) << 1 | ((q[4] < 0.0) as u8) << 2
    }

    /// Whether every joint lies within its limits.
    pub fn within_limits(&self, q: &Joints) -> bool {
        q.iter().zip(&self.limits).all(|(a, (lo, hi))| (lo..=hi).contains(&a))
    }
}

/// Turn bits T: bit i set when axis i+1 is negative.
pub fn turn(q: &Joints) -> u8 {
    q.iter().enumerate().fold(0, |t, (i, a)| t | (((*a < 0.0) as u8) << i))
}

fn wrap_pi(a: f64) -> f64 {
    let w = (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + std::f64::consts::TAU
    } else {
        w
    }
}

/// An angle in degrees brought to (−180, 180].
pub fn wrap180(a: f64) -> f64 {
    let w = (a + 180.0).rem_euclid(360.0) - 180.0;
    if w <= -180.0 {
        w + 360.0
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn home_pose_is_upper_arm_up_forearm_forward() {
        let robot = kr16_l6_2();
        let o = robot.opw;
        let f = o.forward(&[0.0, -90.0, 90.0, 0.0, 0.0, 0.0]);
        // Forearm horizontal along +x, A4 axis 35 mm below A3, tool pointing +x.
        // (ROS-Industrial's KR 16-2 URDF: A4 at (0.67, 0, −0.035) from A3.)
        let expect = DVec3::new(o.a1 + o.c3 + o.c4, 0.0, o.c1 + o.c2 - 35.0);
        assert!((f.translation - expect).length() < 1e-9, "{:?}", f.translation);
        assert!((f.matrix3.z_axis - DVec3::X).length() < 1e-12);
        assert_eq!(robot.status(&[0.0, -90.0, 90.0, 0.0, 10.0, 0.0]), 0b010);
    }

    #[test]
    fn the_last_link_frame_is_the_flange_and_the_wrist_centre_is_link_5() {
        let o = kr16_l6_2().opw;
        for q in [[0.0, -90.0, 90.0, 0.0, 0.0, 0.0], [31.0, -62.5, 104.0, -75.0, 48.0, 160.0]] {
            let links = o.link_frames(&q);
            let flange = o.forward(&q);
            assert!((links[5].translation - flange.translation).length() < 1e-9);
            assert!(links[5].matrix3.abs_diff_eq(flange.matrix3, 1e-12));
            let t = o.opw_angles(&q);
            assert!((links[4].translation - o.wrist_centre_of(&t)).length() < 1e-9);
            // The upper arm is c2 long, the forearm hypot(a2, c3).
            assert!(((links[2].translation - links[1].translation).length() - o.c2).abs() < 1e-9);
            assert!(((links[4].translation - links[2].translation).length() - o.a2.hypot(o.c3)).abs() < 1e-9);
        }
    }

    #[test]
    fn wrap_keeps_half_open_interval() {
        assert_eq!(wrap180(180.0), 180.0);
        assert_eq!(wrap180(-180.0), 180.0);
        assert!((wrap180(370.0) - 10.0).abs() < 1e-12);
    }
}
