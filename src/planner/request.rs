//! What the planner takes: a request in SI units, before validation, and
//! the limits that are configuration.

use super::terrain::Ground;
use crate::coverage::{Method, PlanOptions};
use crate::geometry::{Camera, GimbalKind, GimbalLimits, Platform, RoiShape};
use crate::path::{PathCost, PathKind, TourOptions};

/// A camera and gimbal, what a profile holds, in SI units (metres,
/// radians, seconds), before validation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Equipment {
    /// The camera's intrinsics.
    pub camera: Camera,
    /// Duration of one stare, seconds (0 when absent).
    pub exposure: Option<f64>,
    /// The gimbal's kinematics.
    pub kind: GimbalKind,
    /// The gimbal's ranges.
    pub gimbal: GimbalLimits,
    /// Rate limits `[pitch, other axis]`, rad/s; none means no timing model.
    pub max_rate: Option<[f64; 2]>,
    /// Acceleration limits `[pitch, roll]`, rad/s²; none means the rate is
    /// reached at once.
    pub max_accel: Option<[f64; 2]>,
    /// Settling after each step, seconds (0 when absent).
    pub settle: Option<f64>,
    /// Largest acceptable ground sample distance of the line of sight, metres.
    pub resolution_threshold: Option<f64>,
}

impl Equipment {
    /// The camera alone: default gimbal ranges, no timing model, no
    /// resolution constraint.
    pub fn camera(camera: Camera) -> Self {
        Equipment {
            camera,
            exposure: None,
            kind: GimbalKind::RollPitch,
            gimbal: GimbalLimits::default(),
            max_rate: None,
            max_accel: None,
            settle: None,
            resolution_threshold: None,
        }
    }

    /// The paper's Sec. 5.1 equipment: the Table 1 camera with the 2 m
    /// resolution threshold.
    pub fn table1() -> Self {
        Equipment { resolution_threshold: Some(2.0), ..Equipment::camera(Camera::table1()) }
    }
}

/// One plan request in SI units, before validation.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// Camera and gimbal.
    pub equipment: Equipment,
    /// The platform at time 0.
    pub platform: Platform,
    /// Ground velocity `[v_east, v_north]`, m/s; `[0, 0]` holds still.
    pub velocity: [f64; 2],
    /// The region to cover, world metres.
    pub roi: RoiShape,
    /// The coverage method.
    pub method: Method,
    /// The rotation path.
    pub path: PathKind,
    /// What the path minimises.
    pub path_cost: PathCost,
    /// Seed of `pso` and `fewest_cells`; their defaults when absent.
    pub seed: Option<u64>,
    /// The ground the ROI lies on; the paper's plane at 0 by default.
    pub ground: Ground,
    /// The platform's height on the ground's datum, metres, instead of
    /// `platform.altitude` (above the ground under it) when given.
    pub altitude_amsl: Option<f64>,
}

impl Request {
    /// AHG with no path for a platform that holds still.
    pub fn new(equipment: Equipment, platform: Platform, roi: RoiShape) -> Self {
        Request {
            equipment,
            platform,
            velocity: [0.0, 0.0],
            roi,
            method: Method::Ahg,
            path: PathKind::None,
            path_cost: PathCost::Angle,
            seed: None,
            ground: Ground::default(),
            altitude_amsl: None,
        }
    }

    /// Whether the platform moves during the scan.
    pub fn moves(&self) -> bool {
        self.velocity != [0.0, 0.0]
    }
}

/// Limits of planning that are configuration, not request.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Limits {
    /// The coverage planners' cap and tunables (the request's seed
    /// replaces theirs).
    pub coverage: PlanOptions,
    /// Limits of the tour solver.
    pub tour: TourOptions,
}
