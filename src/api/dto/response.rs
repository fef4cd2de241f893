//! The plan answer's JSON shape (`api/render/json.rs` fills it in).

use super::{PathCost, PathKind, method_schema, path_kind_schema};
use crate::coverage::Method;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// One cell of an answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct CellDto {
    /// Position in `cells`, referenced by the path's `order`.
    pub index: usize,
    /// Pitch, degrees, full precision (for `yaw_pitch`, MAVLink's: 0 at
    /// the horizon, −90 at nadir).
    pub pitch_deg: f64,
    /// Roll, degrees, full precision (the roll/pitch kinds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_deg: Option<f64>,
    /// Yaw, degrees to the right of the heading (`yaw_pitch`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_deg: Option<f64>,
    /// Zone (row) index, 0 at the smallest pitch.
    pub zone: usize,
    /// Ground footprint corners `[[x, y]; 4]`, counter-clockwise, world metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub footprint_m: Option<[[f64; 2]; 4]>,
    /// Mid-exposure time, seconds from the scan's start (with a timing model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_s: Option<f64>,
    /// Where the platform's nadir is at `time_s`, world metres (with a timing model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platform_m: Option<[f64; 2]>,
    /// On a terrain: where the line of sight meets it, `[x, y, z]` world
    /// metres (z up, on the terrain's datum); absent when it leaves the
    /// terrain's grid first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 3, max_items = 3)]
    pub aim_m: Option<[f64; 3]>,
    /// The same point as `[lon, lat, h]` (WGS84 degrees, height on the
    /// datum), for a geodetic platform.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 3, max_items = 3)]
    pub aim_wgs84: Option<[f64; 3]>,
    /// On a terrain, with `include_footprints`: the footprint on the
    /// terrain, `[x, y, z]` world metres, each side sampled at 8 points
    /// (counter-clockwise from the first corner); a point whose ray leaves
    /// the grid is on the plane of the ROI's lowest point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub footprint_terrain_m: Option<Vec<[f64; 3]>>,
}

/// The rotation path of an answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct PathDto {
    /// `boustrophedon` or `tour`.
    #[schema(schema_with = path_kind_schema)]
    pub kind: PathKind,
    /// Cell indices in visiting order, each once; the start is not repeated.
    pub order: Vec<usize>,
    /// Whether the path returns from the last cell to the first.
    pub closed: bool,
    /// Sum of Chebyshev distances `max(|Δpitch|, |Δroll|)` along the path in
    /// degrees (Eq. 38), the closing leg included when closed.
    pub length_deg: f64,
    /// Whether `length_deg` is proven minimal (exact tours).
    pub optimal: bool,
    /// A proven lower bound on the shortest closed tour, degrees (tours
    /// with `cost: angle` only); `(length_deg − lower_bound_deg) /
    /// lower_bound_deg` bounds the gap.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower_bound_deg: Option<f64>,
    /// What the path minimises: `angle` or `time`; `optimal` and the
    /// lower bound refer to it.
    pub cost: PathCost,
    /// Sum of the gimbal's step times along the path, seconds, the closing
    /// step included when closed (with a timing model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_s: Option<f64>,
    /// A proven lower bound on the fastest closed tour's steps, seconds
    /// (tours with `cost: time` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower_bound_s: Option<f64>,
}

/// Plan metrics (paper Sec. 5.2). Only values that apply are present.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct MetricsDto {
    /// Number of cells (stares).
    pub cell_count: usize,
    /// Covered fraction of the ROI by exact clipping (on a terrain: of the
    /// ROI as the camera sees it, its image on a plane below the camera).
    pub coverage_rate: f64,
    /// On a terrain: the share of the ROI's map area hidden from the
    /// platform (its line of sight passes more than 0.5 m below the
    /// surface), estimated on a lattice of at most 8192 points.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occluded_fraction: Option<f64>,
    /// On a terrain: the largest line-of-sight ground sample distance over
    /// the ROI, metres (slant range × pixel / focal length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_gsd_m: Option<f64>,
    /// A proven lower bound on the cell count of any plan that covers the
    /// ROI completely (`fewest_cells`; absent where it was not computed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell_count_lower_bound: Option<usize>,
    /// True when `cell_count` meets `cell_count_lower_bound`: no complete
    /// plan has fewer cells.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell_count_optimal: Option<bool>,
    /// Path length in degrees, when a path was asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path_length_deg: Option<f64>,
    /// Coverage planning time (validation and the estimate included),
    /// microseconds.
    pub coverage_time_us: f64,
    /// Path planning and scheduling time, microseconds, when a path was
    /// asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path_time_us: Option<f64>,
    /// Time of the footprints and their exact coverage rate, microseconds.
    pub coverage_rate_time_us: f64,
    /// Wall time from the request's validation to the finished plan,
    /// microseconds: the stages above and the few microseconds between
    /// them (not a wait for a planner thread, nor encoding the answer).
    pub total_time_us: f64,
    /// End of the last stare, seconds (with a timing model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scan_time_s: Option<f64>,
    /// Period of the repeated panorama, seconds: scan time plus the step back
    /// and its settling (closed tours with a timing model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub revisit_s: Option<f64>,
}

/// `POST /v1/plans` answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct PlanResponse {
    /// The method used.
    #[schema(schema_with = method_schema)]
    pub method: Method,
    /// The cells, in zone order.
    pub cells: Vec<CellDto>,
    /// The rotation path, unless `path` was `none`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<PathDto>,
    /// Metrics.
    pub metrics: MetricsDto,
}
