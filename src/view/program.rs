//! What a front end shows and exports of a robot program ([`Program`]):
//! its figures and warnings, its KRL files and CSV, and the timed toolpath
//! a bridge streams.

use serde::Serialize;

use super::robot::RobotView;
use crate::export::krl::KrlFile;
use crate::path::Toolpath;
use crate::robot::Program;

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
    }
}
