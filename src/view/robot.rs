//! What a front end draws to show the robot run its program: the arm as
//! cylinders sized from the cell robot's OPW parameters and tool, where the
//! robot base stands in the part's frame, and for each pose its time,
//! joints, TCP pose and the frames of the six links (forward kinematics,
//! [`Opw::link_frames`](crate::robot::kinematics::Opw::link_frames)).

use glam::{DAffine3, DQuat, DVec3};
use serde::Serialize;

use super::buffer::{F32Buffer, F64Buffer};
use crate::robot::kinematics::Opw;
use crate::robot::Program;

/// The robot and its motion, as the view animates it. Positions are mm,
/// angles degrees; a frame is `x, y, z, qx, qy, qz, qw` (a unit quaternion).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct RobotView {
    /// The robot model of the cell.
    pub robot: String,
    /// The robot base frame in the part's frame (the view draws the part
    /// and path in their own frame, the robot placed by this).
    pub base_in_part: [f64; 7],
    /// The arm's solids: cylinders on link 0 (the fixed base) to 6 (the
    /// flange, which carries the tool).
    pub solids: Vec<Solid>,
    /// The floor's height in the base frame: 100 mm below the base and the
    /// lowest path point, whichever is lower.
    pub floor: f64,
    /// The wrist centre's outer reach as a profile `(r, z)` about A1 in the
    /// base frame: turned about the z axis, the reach envelope.
    pub reach: Vec<[f64; 2]>,
    /// Joint limits A1..A6, degrees.
    pub limits: [[f64; 2]; 6],
    /// The set path speed, mm/s (the speed plot's reference).
    pub speed: f64,
    /// Time of each pose, s.
    pub times: F64Buffer,
    /// A1..A6 of each pose, degrees (the program's joint solution).
    pub joints: F64Buffer,
    /// X, Y, Z, A, B, C of each pose's TCP in the robot base frame.
    pub tcp: F64Buffer,
    /// The planned TCP speed at each pose, mm/s.
    pub speeds: F64Buffer,
    /// The frames of links 1..6 of each pose in the base frame, 42 numbers a pose.
    pub links: F32Buffer,
}

/// A cylinder of the arm from `from` to `to` in the frame of link `link`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct Solid {
    pub link: u8,
    pub from: [f64; 3],
    pub to: [f64; 3],
    pub radius: f64,
}

impl RobotView {
    /// The view of `program`'s robot in its cell and its motion.
    pub fn new(program: &Program) -> RobotView {
        let solved = &program.solved;
        let opw = &solved.robot.opw;
        let part_in_base = solved.cell.part_in_base();
        let lowest = program.linked.points().map(|q| (part_in_base.transform_point3(q.p)).z).fold(0.0, f64::min);
        let floor = lowest - 100.0;
        let poses = &solved.poses;
        RobotView {
            robot: solved.robot.name.to_string(),
            base_in_part: frame7(&part_in_base.inverse()),
            solids: solids(opw, floor, solved.cell.tool_frame().translation),
            floor,
            reach: reach(opw),
            limits: solved.robot.limits.map(|(lo, hi)| [lo, hi]),
            speed: solved.motion.speed,
            times: F64Buffer(poses.iter().map(|q| q.t).collect()),
            joints: F64Buffer(poses.iter().flat_map(|q| q.joints).collect()),
            tcp: F64Buffer(poses.iter().flat_map(|q| [q.p.x, q.p.y, q.p.z, q.abc[0], q.abc[1], q.abc[2]]).collect()),
            speeds: F64Buffer(poses.iter().map(|q| q.v).collect()),
            links: F32Buffer(
                poses
                    .iter()
                    .flat_map(|q| opw.link_frames(&q.joints))
                    .flat_map(|f| frame7(&f).map(|x| x as f32))
                    .collect(),
            ),
        }
    }
}

/// `x, y, z, qx, qy, qz, qw` of a rigid transform.
fn frame7(f: &DAffine3) -> [f64; 7] {
    let q = DQuat::from_mat3(&f.matrix3).normalize();
    let t = f.translation;
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
}

/// The arm's cylinders, sized from the OPW lengths: a pedestal from the
/// floor, the base, the column to A2, the upper arm, the elbow and
/// forearm, the wrist, the flange and the tool from it to the TCP.
fn solids(o: &Opw, floor: f64, tcp: DVec3) -> Vec<Solid> {
    let s = |link: u8, from: [f64; 3], to: [f64; 3], radius: f64| Solid { link, from, to, radius };
    let (arm, fore, wrist) = (0.1 * o.c2, 0.07 * o.c3, 0.4 * o.c4);
    let axis = |link: u8, r: f64| s(link, [0.0, -1.2 * r, 0.0], [0.0, 1.2 * r, 0.0], 1.2 * r);
    let mut out = vec![
        s(0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.25 * o.c1], 0.9 * o.a1),
        s(1, [0.0, 0.0, 0.25 * o.c1], [0.0, 0.0, o.c1], 0.6 * o.a1),
        s(1, [0.0, 0.0, o.c1], [o.a1, o.b, o.c1], 0.5 * o.a1),
        axis(2, arm),
        s(2, [0.0, 0.0, 0.0], [0.0, 0.0, o.c2], arm),
        axis(3, fore),
        s(3, [-fore, 0.0, 0.0], [o.a2, 0.0, 0.0], fore),
        s(4, [0.0, 0.0, 0.0], [0.0, 0.0, o.c3 - wrist], fore),
        axis(5, wrist),
        s(5, [0.0, 0.0, 0.0], [0.0, 0.0, o.c4 - 10.0], 0.8 * wrist),
        s(6, [0.0, 0.0, -10.0], [0.0, 0.0, 0.0], wrist),
        s(6, [0.0, 0.0, 0.0], tcp.to_array(), 0.35 * wrist),
    ];
    if floor < 0.0 {
        out.insert(0, s(0, [0.0, 0.0, floor], [0.0, 0.0, 0.0], 0.7 * o.a1));
    }
    out
}

/// The outer reach of the wrist centre about A1: the arm `c2 + hypot(a2,
/// c3)` long turned about A2 (at `a1` from A1, height `c1`), closed on
/// the A1 axis above and below.
fn reach(o: &Opw) -> Vec<[f64; 2]> {
    let r = o.c2 + o.a2.hypot(o.c3);
    let arc = (0..=32).map(|i| {
        let phi = std::f64::consts::PI * (i as f64 / 32.0 - 0.5);
        [o.a1 + r * phi.cos(), o.c1 + r * phi.sin()]
    });
    std::iter::once([0.0, o.c1 - r]).chain(arc).chain(std::iter::once([0.0, o.c1 + r])).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::RasterParams;
    use crate::robot::{program, ProgramRequest};
    use crate::testing::plate;

    #[test]
    fn the_link_frames_of_each_poses_joints_give_its_tcp_pose() {
        let (part, bottom, _) = plate();
        let path = crate::plan::raster(&part, &RasterParams::new(bottom, 30.0)).unwrap();
        let mut request = ProgramRequest::default();
        request.cell.part = [900.0, -200.0, 0.0, 0.0, 0.0, 0.0];
        let p = program(&path, Some(&part.mesh), &request).unwrap();
        let v = RobotView::new(&p);
        let n = p.solved.poses.len();
        assert_eq!((v.times.0.len(), v.joints.0.len(), v.tcp.0.len(), v.links.0.len()), (n, 6 * n, 6 * n, 42 * n));
        let tool = p.solved.cell.tool_frame();
        for (i, q) in p.solved.poses.iter().enumerate() {
            assert_eq!((v.times.0[i], v.speeds.0[i]), (q.t, q.v));
            assert_eq!(v.joints.0[6 * i..6 * i + 6], q.joints);
            // The flange frame as the view has it (f32), then the tool on it.
            let f = &v.links.0[42 * i + 35..42 * i + 42];
            let flange = DAffine3::from_rotation_translation(
                DQuat::from_xyzw(f[3] as f64, f[4] as f64, f[5] as f64, f[6] as f64).normalize(),
                DVec3::new(f[0] as f64, f[1] as f64, f[2] as f64),
            );
            let tcp = flange * tool;
            let d = (tcp.translation - DVec3::from_slice(&v.tcp.0[6 * i..6 * i + 3])).length();
            assert!(d < 0.01, "pose {i}: the frames' TCP is {d} mm from the pose");
            assert!(tcp.matrix3.z_axis.angle_between(tool_z(&v.tcp.0[6 * i..6 * i + 6])) < 1e-5, "pose {i}");
        }
        // The base stands where the cell puts the part's frame inverse.
        let base = DAffine3::from_rotation_translation(
            DQuat::from_slice(&v.base_in_part[3..]),
            DVec3::from_slice(&v.base_in_part[..3]),
        );
        assert!((base * p.solved.cell.part_in_base()).translation.length() < 1e-9);
        assert!(v.solids.iter().all(|s| s.link <= 6 && s.radius > 0.0));
        assert!(v.floor <= -100.0);
    }

    /// The z axis of a KUKA X, Y, Z, A, B, C frame.
    fn tool_z(f: &[f64]) -> DVec3 {
        crate::robot::cell::affine(&[f[0], f[1], f[2], f[3], f[4], f[5]]).matrix3.z_axis
    }
}
