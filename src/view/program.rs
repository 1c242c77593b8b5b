//! What a front end shows and exports of a robot program ([`Program`]):
//! its figures and warnings, its KRL files and CSV, and the timed toolpath
//! a bridge streams.

use serde::Serialize;

use super::robot::RobotView;
use super::U32Buffer;
use crate::export::krl::KrlFile;
use crate::path::{Path, Toolpath};
use crate::robot::reach::{Reach, ReachSummary};
use crate::robot::{Program, ProgramError, Remedy};

/// What the page shows of a robot program.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct ProgramSummary {
    /// The program name (`NAME.src`).
    pub name: String,
    /// Time of the whole task, s.
    pub cycle_time: f64,
    /// The configuration S chosen for the whole task (KUKA's status bits).
    pub status: u8,
    /// Robot poses in the program.
    pub poses: usize,
    /// Each warning as the user reads it ([`crate::robot::Warning`]).
    pub warnings: Vec<String>,
    /// The robot in its cell and the program's motion, to animate.
    pub robot: RobotView,
    /// The reach of every pose.
    pub reach: ReachView,
}

/// The reach of a robot program's poses as the page colours them
/// ([`crate::robot::reach`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct ReachView {
    /// One status code a path point, in the order of [`super::PathView`]'s
    /// buffers: [`ReachStatus::code`](crate::robot::reach::ReachStatus::code)
    /// of the pose that scans it (0 ok, 1 near the singularity, 2 near a
    /// limit, 3 unreachable).
    pub points: U32Buffer,
    /// Counts over every pose (links too) and the least margin.
    pub summary: ReachSummary,
    /// Why there is no program, when a pose cannot be reached.
    pub failure: Option<ReachFailure>,
}

/// The first pose a program cannot reach, for the page to word with its
/// own controls.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct ReachFailure {
    /// The pose, by pass and point (`pass 36 point 56 (pose 10303)`).
    pub pose: String,
    /// What stops it (`A5 = 4.9° within the singularity margin of 5.0°`).
    pub why: String,
    pub remedy: Remedy,
    /// Whether the spin was free.
    pub spin_free: bool,
}

impl ReachView {
    /// The reach of `path`'s poses in `reach`.
    pub fn new(path: &Path, reach: &Reach, failure: Option<ReachFailure>) -> ReachView {
        // The number of the first point of each pass's segments.
        let mut first: Vec<Vec<usize>> = Vec::with_capacity(path.passes.len());
        let mut total = 0;
        for pass in &path.passes {
            let mut starts = Vec::with_capacity(pass.segments.len());
            for s in &pass.segments {
                starts.push(total);
                total += s.points.len();
            }
            first.push(starts);
        }
        let mut points = vec![0; total];
        for (r, source) in reach.poses.iter().zip(&reach.sources) {
            if let Some(s) = source {
                points[first[s.pass][s.segment] + s.point] = r.status.code();
            }
        }
        ReachView { points: U32Buffer(points), summary: reach.summary(), failure }
    }

    /// The reach of the program of `path`, or, where a pose cannot be
    /// reached, of the configuration that got furthest with the failure;
    /// `None` for any other error (a bad request).
    pub fn of_result(path: &Path, result: &Result<Program, ProgramError>) -> Option<ReachView> {
        match result {
            Ok(p) => Some(ReachView::new(path, &p.solved.reach, None)),
            Err(ProgramError::Unreachable { what, why, remedy, spin_free, reach, .. }) => {
                let failure =
                    ReachFailure { pose: what.clone(), why: why.clone(), remedy: *remedy, spin_free: *spin_free };
                Some(ReachView::new(path, reach, Some(failure)))
            }
            Err(_) => None,
        }
    }
}

/// A robot program as the page exports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct ProgramView {
    pub summary: ProgramSummary,
    /// `NAME.src`, `NAME.dat`, then a pair per module of a long program.
    pub files: Vec<KrlFile>,
    /// The timed toolpath as CSV (x, y, z, a, b, c, t, v, then the joints
    /// a1..a6, a pose).
    pub csv: String,
    /// The linked, timed poses in the robot base frame (what a bridge streams).
    pub toolpath: Toolpath,
}

impl ProgramSummary {
    /// The figures and warnings of `program`.
    pub fn new(program: &Program) -> ProgramSummary {
        ProgramSummary {
            name: program.name.clone(),
            cycle_time: program.solved.cycle_time,
            status: program.solved.status,
            poses: program.solved.poses.len(),
            warnings: program.warnings.iter().map(ToString::to_string).collect(),
            robot: RobotView::new(program),
            reach: ReachView::new(&program.linked, &program.solved.reach, None),
        }
    }
}

impl ProgramView {
    /// The view of `program`, taking its texts and toolpath.
    pub fn new(program: Program) -> ProgramView {
        let summary = ProgramSummary::new(&program);
        ProgramView {
            summary,
            files: program.files,
            csv: program.csv,
            toolpath: program.linked.toolpath.unwrap_or_default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::RasterParams;
    use crate::robot::{program, ProgramRequest};
    use crate::testing::plate;

    #[test]
    fn the_view_holds_the_programs_figures_texts_and_timed_toolpath() {
        let (part, bottom, _) = plate();
        let path = crate::plan::raster(&part, &RasterParams::new(bottom, 30.0)).unwrap();
        let mut request = ProgramRequest::default();
        request.cell.part = [900.0, -200.0, 0.0, 0.0, 0.0, 0.0];
        request.motion.speed = 20000.0;
        request.motion.accel = 1e7;
        let p = program(&path, Some(&part.mesh), &request).unwrap();
        assert!(!p.warnings.is_empty(), "20 m/s asks more than the axes give");
        let v = ProgramView::new(p.clone());
        let s = &v.summary;
        assert_eq!((s.name.as_str(), s.cycle_time, s.status), (p.name.as_str(), p.solved.cycle_time, p.solved.status));
        assert_eq!(s.poses, p.solved.poses.len());
        assert_eq!(s.warnings, p.warnings.iter().map(ToString::to_string).collect::<Vec<_>>());
        assert_eq!(s.robot, RobotView::new(&p));
        assert_eq!((&v.files, &v.csv), (&p.files, &p.csv));
        assert_eq!(Some(v.toolpath), p.linked.toolpath);
        assert_eq!(serde_json::to_value(s).unwrap()["cycleTime"], p.solved.cycle_time);
        assert_eq!(s.reach.points.0.len(), path.points().count());
        assert_eq!(s.reach.summary, p.solved.reach.summary());
    }

    #[test]
    fn the_reach_view_marks_the_points_a_program_cannot_reach() {
        use crate::robot::reach::ReachStatus;
        let (part, bottom, _) = plate();
        let path = crate::plan::raster(&part, &RasterParams::new(bottom, 30.0)).unwrap();
        // Within reach at X = 900 mm, beyond it at 2,600 mm.
        let mut request = ProgramRequest::default();
        request.cell.part = [2600.0, -200.0, 0.0, 0.0, 0.0, 0.0];
        let result = program(&path, Some(&part.mesh), &request);
        let v = ReachView::of_result(&path, &result).expect("a reach failure");
        let failure = v.failure.as_ref().expect("the failure");
        assert_eq!(failure.remedy, Remedy::MovePartCloser, "{failure:?}");
        let Err(ProgramError::Unreachable { reach, .. }) = &result else { panic!("solved at 2.6 m") };
        let unreachable = |r: &Reach| r.poses.iter().filter(|p| p.status == ReachStatus::Unreachable).count();
        let scans_unreachable = reach
            .poses
            .iter()
            .zip(&reach.sources)
            .filter(|(p, s)| s.is_some() && p.status == ReachStatus::Unreachable)
            .count();
        assert!(scans_unreachable > 0 && unreachable(reach) == v.summary.unreachable);
        assert_eq!(v.points.0.iter().filter(|&&c| c == 3).count(), scans_unreachable);
        assert_eq!(v.points.0.len(), path.points().count());
        request.cell.part[0] = 900.0;
        let v = ReachView::of_result(&path, &program(&path, Some(&part.mesh), &request)).unwrap();
        assert!(v.failure.is_none() && v.points.0.iter().all(|&c| c != 3));
        request.motion.speed = 0.0;
        assert!(ReachView::of_result(&path, &program(&path, Some(&part.mesh), &request)).is_none());
    }
}
