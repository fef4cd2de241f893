//! The plan answer as JSON: the renderer of a [`Planned`] that the other
//! formats (GeoJSON, SVG) share their numbers with.

use super::{PathCost, PathKind, method_schema, path_kind_schema};
use crate::api::error::ApiError;
use crate::api::plan::Planned;
use crate::coverage::Method;
use crate::path::{Chebyshev, PathMetric, length_along};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// One cell of an answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct CellDto {
    /// Position in `cells`, referenced by the path's `order`.
    pub index: usize,
    /// Pitch, degrees, full precision.
    pub pitch_deg: f64,
    /// Roll, degrees, full precision.
    pub roll_deg: f64,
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
    /// Covered fraction of the ROI by exact clipping.
    pub coverage_rate: f64,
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
    /// Coverage planning time (validation included), microseconds.
    pub coverage_time_us: f64,
    /// Path planning time, microseconds, when a path was asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path_time_us: Option<f64>,
    /// Coverage plus path planning time, microseconds.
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

fn finite(field: &str, v: f64) -> Result<f64, ApiError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ApiError::Internal(format!("the planner produced a non-finite {field}; please report this input")))
    }
}

impl PlanResponse {
    /// Render `p` in degrees, refusing to emit a non-finite number.
    pub fn from_planned(p: &Planned) -> Result<Self, ApiError> {
        let mut cells = Vec::with_capacity(p.coverage.cells.len());
        for (index, (c, fp)) in p.coverage.cells.iter().zip(&p.footprints).enumerate() {
            let time_s = p.schedule.as_ref().map(|s| finite("time", s.time[index])).transpose()?;
            cells.push(CellDto {
                index,
                pitch_deg: finite("pitch", c.orientation.pitch.to_degrees())?,
                roll_deg: finite("roll", c.orientation.roll.to_degrees())?,
                zone: c.zone,
                footprint_m: p.include_footprints.then_some(*fp),
                time_s,
                platform_m: time_s.map(|_| p.platform_at(index)),
            });
        }
        let along = |metric: &dyn PathMetric, order: &[usize], closed: bool| length_along(metric, &p.coverage.cells, order, closed);
        let path = match &p.path {
            None => None,
            Some(path) => {
                let by_time = p.path_cost == PathCost::Time;
                let (length_rad, length_s) = match (by_time, &p.timing) {
                    (true, _) => (along(&Chebyshev, &path.order, path.closed), Some(path.length)),
                    (false, Some(t)) => (path.length, Some(along(t, &path.order, path.closed))),
                    (false, None) => (path.length, None),
                };
                Some(PathDto {
                    kind: path.kind,
                    order: path.order.clone(),
                    closed: path.closed,
                    length_deg: finite("path length", length_rad.to_degrees())?,
                    optimal: path.optimal,
                    lower_bound_deg: path.lower_bound.filter(|_| !by_time).map(|b| finite("lower bound", b.to_degrees())).transpose()?,
                    cost: p.path_cost,
                    length_s: length_s.map(|v| finite("path time", v)).transpose()?,
                    lower_bound_s: path.lower_bound.filter(|_| by_time).map(|b| finite("lower bound", b)).transpose()?,
                })
            }
        };
        let coverage_time_us = finite("time", p.coverage_time_us)?;
        let path_time_us = finite("time", p.path_time_us)?;
        Ok(PlanResponse {
            method: p.method,
            cells,
            metrics: MetricsDto {
                cell_count: p.coverage.cells.len(),
                coverage_rate: finite("coverage rate", p.coverage_rate)?,
                cell_count_lower_bound: p.cell_count_lower_bound,
                cell_count_optimal: p.cell_count_lower_bound.map(|b| b >= p.coverage.cells.len()),
                path_length_deg: path.as_ref().map(|p| p.length_deg),
                coverage_time_us,
                path_time_us: path.as_ref().map(|_| path_time_us),
                total_time_us: coverage_time_us + if path.is_some() { path_time_us } else { 0.0 },
                scan_time_s: p.schedule.as_ref().map(|s| finite("scan time", s.scan_time)).transpose()?,
                revisit_s: p.schedule.as_ref().and_then(|s| s.revisit).map(|v| finite("revisit", v)).transpose()?,
            },
            path,
        })
    }
}
