//! What the planner gives: a plan's facts, which every renderer formats.

use super::TerrainFacts;
use crate::coverage::{Coverage, Method, Scene};
use crate::geometry::{GimbalKind, Orientation, PitchRollFrame, Platform};
use crate::path::{Path, PathCost, Schedule, Timing};
use nalgebra::Matrix3;
use std::time::Duration;

/// A path's length in both units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathLength {
    /// Sum of the Chebyshev distances (Eq. 38), radians.
    pub angle: f64,
    /// Sum of the gimbal's step times, seconds (with a timing model).
    pub time: Option<f64>,
}

/// How long each stage took: wall time on the planning thread, not
/// counting a wait for a planner lane between validation and planning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StageTimes {
    /// Validation, the estimate and coverage planning.
    pub coverage: Duration,
    /// Path planning and scheduling (zero without a path).
    pub path: Duration,
    /// The footprints and their exact coverage rate.
    pub coverage_rate: Duration,
    /// From the request's validation to the finished plan: the stages'
    /// sum and the little between them.
    pub total: Duration,
}

/// A plan and what it was planned in: the facts every renderer formats.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The gimbal's kinematics. The scene and the cells are those of the
    /// problem it was planned as (`planner::kinds`): read the gimbal's
    /// angles with [`Planned::angles`], its heading with
    /// [`Planned::heading`].
    pub kind: GimbalKind,
    /// The coverage method used.
    pub method: Method,
    /// The validated scene.
    pub scene: Scene,
    /// The cells.
    pub coverage: Coverage,
    /// The ground footprint of every cell, in cell order (world metres),
    /// each seen from where the platform is at its stare.
    pub footprints: Vec<[[f64; 2]; 4]>,
    /// Covered fraction of the ROI by exact clipping.
    pub coverage_rate: f64,
    /// A proven lower bound on the cells of any complete plan
    /// (`fewest_cells`).
    pub cell_count_lower_bound: Option<usize>,
    /// The rotation path, unless none was asked for; its `length` and
    /// `lower_bound` are in the unit of `path_cost` (radians or seconds).
    pub path: Option<Path>,
    /// The path's length in both units.
    pub path_length: Option<PathLength>,
    /// What the path minimises.
    pub path_cost: PathCost,
    /// The timing model, if the equipment has one.
    pub timing: Option<Timing>,
    /// When each cell is stared at (with a timing model), in the path's
    /// order, or in cell order without a path.
    pub schedule: Option<Schedule>,
    /// The platform's ground velocity, m/s, when it moves.
    pub velocity: Option<[f64; 2]>,
    /// On a terrain: where the stares meet it, what is hidden, the finest
    /// detail. The scene is then the ROI's image on a plane below the
    /// camera, and `footprints` and `coverage_rate` are on that plane.
    pub terrain: Option<TerrainFacts>,
    /// How long each stage took.
    pub times: StageTimes,
}

impl Planned {
    /// The platform when cell `i` is stared at (where it starts, for a
    /// platform that holds still).
    pub fn platform_at(&self, i: usize) -> Platform {
        let t = self.schedule.as_ref().map_or(0.0, |s| s.time[i]);
        self.platform_after(t)
    }

    /// The platform `t` seconds into the scan.
    pub fn platform_after(&self, t: f64) -> Platform {
        let p = self.scene.platform();
        self.velocity.map_or(*p, |v| p.moved(v, t))
    }

    /// Where the platform's nadir is when the scan ends, for a moving
    /// platform with a schedule.
    pub fn track_end(&self) -> Option<[f64; 2]> {
        match (self.velocity, &self.schedule) {
            (Some(_), Some(s)) => Some(self.platform_after(s.scan_time).position),
            _ => None,
        }
    }

    /// Cell `i`'s angles on the gimbal ([`GimbalKind`]'s terms).
    pub fn angles(&self, i: usize) -> Orientation {
        let o = self.coverage.cells[i].orientation;
        match self.kind {
            GimbalKind::PitchRoll => PitchRollFrame::angles(o),
            _ => o,
        }
    }

    /// Cell `i`'s camera in the platform's body frame: the columns are its
    /// height and width axes and its boresight (docs/geometry.md, "Gimbal
    /// kinematics").
    pub fn camera_axes(&self, i: usize) -> Matrix3<f64> {
        self.kind.rotation(self.angles(i))
    }

    /// Where cell `i`'s line of sight meets the ground (world metres), seen
    /// from where the platform is at its stare; `None` when it does not.
    pub fn sight(&self, i: usize) -> Option<[f64; 2]> {
        self.platform_at(i).sight_point(&self.scene.kind().rotation(self.coverage.cells[i].orientation))
    }

    /// The platform's heading, radians clockwise from north.
    pub fn heading(&self) -> f64 {
        let h = self.scene.platform().heading;
        match self.kind {
            GimbalKind::PitchRoll => PitchRollFrame::true_heading(h),
            _ => h,
        }
    }

    /// The visiting order: the path's, or cell order without a path.
    pub fn order(&self) -> Vec<usize> {
        crate::path::visiting_order(self.path.as_ref(), self.coverage.cells.len())
    }
}
