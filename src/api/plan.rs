//! The one planning entry point: a request and its profile in, a
//! [`Planned`] out (scene, cells, path, footprints, coverage rate, timings).
//! The JSON, GeoJSON and SVG renderers only format a `Planned`; the HTTP
//! service and the CLI call nothing else.
//!
//! Planning runs in two steps so that the service can choose a lane before
//! the expensive part: [`prepare`] validates everything and estimates the
//! work (microseconds, bounded by the cell cap), refusing what cannot be
//! planned; [`Prepared::run`] plans, solves the path and measures the
//! coverage under a [`Budget`]. [`prepare_quick`] is [`prepare`] for the
//! plans small enough to make on the request's own thread (`cost.rs`).

use super::dto::{OutputFormat, PathCost, PlanRequest, Pointing, Profile};
use super::error::ApiError;
use crate::budget::Budget;
use crate::coverage::{self, Coverage, FewestOptions, Method, PlanOptions, PsoOptions, Scene};
use crate::geometry::{FieldError, LocalPlane};
use crate::path::{self, Chebyshev, Path, PathKind, PathMetric, Schedule, Timing, TourOptions};
use std::time::Instant;

mod cost;
pub use cost::{CHEAP_CELLS, CHEAP_VERTICES, Cost, QUICK_CELLS, QUICK_ESTIMATE_CELLS, QUICK_VERTICES, Quick, prepare_quick};

/// Limits of planning that are configuration, not request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Refuse plans with more cells than this (estimated before planning).
    pub max_cells: usize,
    /// Tunables of `pso` (its seed comes from the request).
    pub pso: PsoOptions,
    /// Tunables of `fewest_cells` (its seed comes from the request).
    pub fewest: FewestOptions,
    /// Limits of the tour solver.
    pub tour: TourOptions,
}

impl Default for Limits {
    fn default() -> Self {
        let p = PlanOptions::default();
        Limits { max_cells: p.max_cells, pso: p.pso, fewest: p.fewest, tour: TourOptions::default() }
    }
}

/// Where a request's profile comes from.
#[derive(Debug, Clone, Copy)]
pub enum ProfileSource<'a> {
    /// Carried inline as `profile`.
    Inline(&'a Profile),
    /// A stored profile's id (`profile_id`).
    Stored(&'a str),
}

/// Which profile `req` names; refuses both or neither (HTTP and CLI alike).
pub fn profile_source(req: &PlanRequest) -> Result<ProfileSource<'_>, ApiError> {
    match (&req.profile, &req.profile_id) {
        (Some(p), None) => {
            if p.name.as_ref().is_some_and(|n| n.trim().is_empty() || n.chars().count() > 200) {
                return Err(ApiError::invalid("profile.name", "when given, 1 to 200 characters"));
            }
            Ok(ProfileSource::Inline(p))
        }
        (Some(_), Some(_)) => Err(ApiError::invalid("profile_id", "give either \"profile_id\" or an inline \"profile\", not both")),
        (None, Some(id)) => Ok(ProfileSource::Stored(id)),
        (None, None) => Err(ApiError::invalid("profile", "give either \"profile_id\" or an inline \"profile\"")),
    }
}

/// A validated request with its scene, ready to plan.
#[derive(Debug, Clone)]
pub struct Prepared {
    method: Method,
    path: PathKind,
    include_footprints: bool,
    format: OutputFormat,
    path_cost: PathCost,
    timing: Option<Timing>,
    velocity: Option<[f64; 2]>,
    pointing: Pointing,
    scene: Scene,
    plane: Option<LocalPlane>,
    opts: PlanOptions,
    tour: TourOptions,
    estimate: usize,
    /// The plan of a static `ahg` request, made by the estimate.
    ahg: Option<Coverage>,
    start: Instant,
}

/// A plan and everything it was planned in: what the renderers format.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The coverage method used.
    pub method: Method,
    /// Whether JSON answers carry footprints.
    pub include_footprints: bool,
    /// The answer format asked for in the body.
    pub format: OutputFormat,
    /// The validated scene.
    pub scene: Scene,
    /// The platform's tangent plane, for geodetic requests.
    pub plane: Option<LocalPlane>,
    /// The cells.
    pub coverage: Coverage,
    /// The rotation path, unless `none` was asked for; its `length` is in
    /// the unit of `path_cost` (radians or seconds).
    pub path: Option<Path>,
    /// What the path minimises.
    pub path_cost: PathCost,
    /// The profile's timing model, if it has one.
    pub timing: Option<Timing>,
    /// When each cell is stared at (with a timing model), in the path's
    /// order, or in cell order without a path.
    pub schedule: Option<Schedule>,
    /// The platform's ground velocity, m/s, when it moves; `footprints` are
    /// then seen from [`Planned::platform_at`] each cell's time.
    pub velocity: Option<[f64; 2]>,
    /// How a mission export points the gimbal.
    pub pointing: Pointing,
    /// The ground footprint of every cell, in cell order (world metres).
    pub footprints: Vec<[[f64; 2]; 4]>,
    /// Covered fraction of the ROI by exact clipping.
    pub coverage_rate: f64,
    /// A proven lower bound on the cells of any complete plan
    /// (`fewest_cells` answers).
    pub cell_count_lower_bound: Option<usize>,
    /// Validation + coverage planning, microseconds.
    pub coverage_time_us: f64,
    /// Path planning, microseconds.
    pub path_time_us: f64,
}

/// The 422 of a geodetic answer format without a geodetic platform.
pub fn needs_wgs84(format: OutputFormat) -> ApiError {
    let why = match format {
        OutputFormat::QgcPlan => "a QGroundControl mission is in latitude and longitude",
        _ => "a GeoJSON answer is in WGS84 longitude/latitude (RFC 7946 allows no other coordinates)",
    };
    ApiError::invalid("platform.position_wgs84", format!("{why}: give the platform's position as position_wgs84"))
}

impl Planned {
    /// Where the platform's nadir is when cell `i` is stared at (its start
    /// position for a platform that holds still).
    pub fn platform_at(&self, i: usize) -> [f64; 2] {
        let p = self.scene.platform().position;
        match (self.velocity, &self.schedule) {
            (Some(v), Some(s)) => [p[0] + v[0] * s.time[i], p[1] + v[1] * s.time[i]],
            _ => p,
        }
    }
}

fn profile_fields(errs: Vec<FieldError>) -> Vec<FieldError> {
    errs.into_iter()
        .map(|e| {
            if e.field.starts_with("camera") || e.field.starts_with("gimbal") || e.field.starts_with("resolution") {
                FieldError { field: format!("profile.{}", e.field), message: e.message }
            } else {
                e
            }
        })
        .collect()
}

/// Errors of a GeoJSON ROI are named by its coordinates, not by the
/// `vertices_m` and `holes_m` they were converted to, in the field and in
/// the message (which may name another ring).
fn geojson_fields(errs: Vec<FieldError>, req: &PlanRequest) -> Vec<FieldError> {
    let super::dto::RoiDto::Geojson { geometry } = &req.roi else {
        return errs;
    };
    let multi = geometry.kind == "MultiPolygon";
    let rename = |name: &str| -> String {
        let c = "roi.geometry.coordinates";
        let (part, rest) = match name.strip_prefix("roi.polygons[").and_then(|r| r.split_once("].")) {
            Some((p, rest)) => (format!("[{p}]"), rest.to_string()),
            None => match name.strip_prefix("roi.") {
                Some(rest) if multi => ("[0]".to_string(), rest.to_string()),
                Some(rest) => (String::new(), rest.to_string()),
                None => return name.to_string(),
            },
        };
        if let Some(tail) = rest.strip_prefix("vertices_m") {
            return format!("{c}{part}[0]{tail}");
        }
        if let Some((k, tail)) = rest.strip_prefix("holes_m[").and_then(|r| r.split_once(']'))
            && let Ok(k) = k.parse::<usize>()
        {
            return format!("{c}{part}[{}]{tail}", k + 1);
        }
        if name == "roi.polygons" {
            return c.to_string();
        }
        name.to_string()
    };
    errs.into_iter()
        .map(|e| {
            let message =
                e.message.split(' ').map(|w| if w.starts_with("roi.") { rename(w) } else { w.to_string() }).collect::<Vec<_>>().join(" ");
            FieldError { field: rename(&e.field), message }
        })
        .collect()
}

fn rename(e: coverage::PlanError, req: &PlanRequest) -> ApiError {
    match e {
        coverage::PlanError::Invalid(errs) => ApiError::Invalid(geojson_fields(profile_fields(errs), req)),
        other => other.into(),
    }
}

/// Validate `req` with `profile` and estimate its work, refusing with a
/// 422 naming the field whatever cannot be planned: bad values, an ROI
/// beyond the horizon, the gimbal limits or the resolution disk, a plan
/// over the cell cap.
pub fn prepare(req: &PlanRequest, profile: &Profile, limits: &Limits) -> Result<Prepared, ApiError> {
    validate(req, profile, limits)?.estimated(req, limits)
}

/// Everything [`prepare`] checks but the estimate: values, profile, scene.
fn validate(req: &PlanRequest, profile: &Profile, limits: &Limits) -> Result<Prepared, ApiError> {
    // Coverage time counts validation too: it includes the meridional caliper.
    let start = Instant::now();
    let format = req.format.unwrap_or(OutputFormat::Json);
    if format != OutputFormat::Json && req.platform.position_wgs84.is_none() {
        return Err(needs_wgs84(format));
    }
    if req.seed.is_some_and(|s| s > i64::MAX as u64) {
        return Err(ApiError::invalid("seed", format!("an integer from 0 to {} (int64)", i64::MAX)));
    }
    let timing = profile.timing().map_err(|e| ApiError::Invalid(profile_fields(e)))?;
    let path_cost = req.path_cost.unwrap_or_default();
    if path_cost == PathCost::Time && timing.is_none() {
        return Err(ApiError::invalid("path_cost", "\"time\" needs the gimbal's rates: give profile.gimbal.max_rate_deg_s"));
    }
    let velocity = req.platform.velocity_m_s.filter(|v| *v != [0.0, 0.0]);
    if let Some(v) = velocity {
        let field = "platform.velocity_m_s";
        if !v.iter().all(|x| x.is_finite() && x.abs() <= 1000.0) {
            return Err(ApiError::invalid(field, "components must be finite numbers within ±1000 m/s"));
        }
        if timing.is_none() {
            return Err(ApiError::invalid(
                field,
                "a moving platform needs the gimbal's rates (profile.gimbal.max_rate_deg_s) to know when each stare happens",
            ));
        }
        if req.method != Method::Ahg {
            return Err(ApiError::invalid(field, format!("{} plans for a platform that holds still; use \"ahg\"", req.method.name())));
        }
    }
    let plane = req.platform.plane().map_err(ApiError::Invalid)?;
    let roi = req.roi.to_domain(plane.as_ref()).map_err(ApiError::Invalid)?;
    let scene =
        Scene::new(profile.camera.to_domain(), req.platform.to_domain(), profile.gimbal_limits(), profile.resolution_threshold_m, &roi)
            .map_err(|e| rename(e, req))?;
    if req.method == Method::Pso && req.path == PathKind::Boustrophedon {
        return Err(ApiError::invalid(
            "path",
            "pso places its cells freely, not in rows, so it has no boustrophedon path: use \"tour\" or \"none\"",
        ));
    }
    let mut opts = PlanOptions { max_cells: limits.max_cells, pso: limits.pso, fewest: limits.fewest, budget: Budget::unlimited() };
    if let Some(seed) = req.seed {
        opts.pso.seed = seed;
        opts.fewest.seed = seed;
    }
    Ok(Prepared {
        method: req.method,
        path: req.path,
        include_footprints: req.include_footprints,
        format,
        path_cost,
        timing,
        velocity,
        pointing: req.mission.as_ref().and_then(|m| m.pointing).unwrap_or_default(),
        scene,
        plane,
        opts,
        tour: limits.tour,
        estimate: 0,
        ahg: None,
        start,
    })
}

impl Prepared {
    /// The validated `req` with [`prepare`]'s estimate under `limits`
    /// (for a request [`prepare_quick`] validated and left to a lane).
    pub fn estimated(mut self, req: &PlanRequest, limits: &Limits) -> Result<Prepared, ApiError> {
        self.estimate(limits.max_cells).map_err(|e| rename(e, req))?;
        Ok(self)
    }

    /// Estimate the work by AHG's plan, refusing plans of more than
    /// `max_cells`: for a static AHG request the estimate is the plan
    /// itself, kept for [`Prepared::run`] rather than made twice.
    fn estimate(&mut self, max_cells: usize) -> Result<(), coverage::PlanError> {
        let opts = PlanOptions { max_cells, ..self.opts.clone() };
        if self.method == Method::Ahg && self.velocity.is_none() {
            let cov = coverage::plan(Method::Ahg, &self.scene, &opts)?;
            self.estimate = cov.cells.len();
            self.ahg = Some(cov);
        } else {
            self.estimate = coverage::estimate(self.method, &self.scene, &opts)?;
        }
        Ok(())
    }

    /// Plan, solve the path and measure the coverage, giving up with a 504
    /// when `budget` runs out.
    pub fn run(self, budget: &Budget) -> Result<Planned, ApiError> {
        let mut opts = self.opts;
        opts.budget = budget.clone();
        // PSO answers with its best plan when its own budget ends: keep that
        // well inside the request's deadline, leaving time for the tour and
        // the coverage rate.
        if let Some(left) = budget.remaining() {
            opts.pso.time_budget = opts.pso.time_budget.min(left.mul_f64(0.8));
            opts.fewest.time_budget = opts.fewest.time_budget.min(left.mul_f64(0.8));
        }
        let start = self.start;
        if let (Some(velocity), Some(timing)) = (self.velocity, self.timing) {
            let motion = crate::motion::Motion { velocity, timing, path: self.path, by_time: self.path_cost == PathCost::Time };
            let moving = crate::motion::plan(&self.scene, &motion, &opts, &self.tour, budget)?;
            let total_us = start.elapsed().as_secs_f64() * 1e6;
            return Ok(Planned {
                method: self.method,
                include_footprints: self.include_footprints,
                format: self.format,
                scene: self.scene,
                plane: self.plane,
                coverage: moving.coverage,
                path: moving.path,
                path_cost: self.path_cost,
                timing: self.timing,
                schedule: Some(moving.schedule),
                velocity: Some(velocity),
                pointing: self.pointing,
                footprints: moving.footprints,
                coverage_rate: moving.coverage_rate,
                cell_count_lower_bound: None,
                // Planning, ordering and aiming are one loop here.
                coverage_time_us: total_us,
                path_time_us: 0.0,
            });
        }
        let cov = match self.ahg {
            Some(cov) => cov,
            None => coverage::plan(self.method, &self.scene, &opts)?,
        };
        // Part of planning, for the method that reports it.
        let cell_count_lower_bound = (self.method == Method::FewestCells).then(|| coverage::cell_count_lower_bound(&self.scene)).flatten();
        let coverage_time_us = start.elapsed().as_secs_f64() * 1e6;
        let start = Instant::now();
        let metric: &dyn PathMetric = match (self.path_cost, &self.timing) {
            (PathCost::Time, Some(t)) => t,
            _ => &Chebyshev,
        };
        let path = path::solve(self.path, &cov.cells, metric, &self.tour, budget)?;
        let schedule = self.timing.map(|t| {
            let orientations: Vec<_> = cov.cells.iter().map(|c| c.orientation).collect();
            let order: Vec<usize> = path.as_ref().map_or_else(|| (0..orientations.len()).collect(), |p| p.order.clone());
            path::schedule(&orientations, &order, &t, path.as_ref().is_some_and(|p| p.closed))
        });
        let path_time_us = start.elapsed().as_secs_f64() * 1e6;
        let footprints = crate::metrics::footprints(&self.scene, &cov);
        if footprints.len() != cov.cells.len() {
            return Err(ApiError::Internal("a planned cell has no bounded footprint; please report this input".into()));
        }
        let coverage_rate = crate::metrics::coverage_rate_within(self.scene.roi(), &footprints, budget)?;
        Ok(Planned {
            method: self.method,
            include_footprints: self.include_footprints,
            format: self.format,
            scene: self.scene,
            plane: self.plane,
            coverage: cov,
            path,
            path_cost: self.path_cost,
            timing: self.timing,
            schedule,
            velocity: None,
            pointing: self.pointing,
            footprints,
            coverage_rate,
            cell_count_lower_bound,
            coverage_time_us,
            path_time_us,
        })
    }
}

/// Plan `req` with `profile` under `limits` and `budget`: [`prepare`] then
/// [`Prepared::run`].
///
/// # Examples
///
/// ```
/// use stepstare::api::{parse_plan_request, plan::{Limits, plan}};
/// use stepstare::budget::Budget;
///
/// let req = parse_plan_request(r#"{
///     "profile": {"camera": {"focal_length_mm": 50, "pixel_size_um": 12, "pixels_x": 640, "pixels_y": 480}},
///     "platform": {"altitude_m": 5000, "heading_deg": 20},
///     "roi": {"type": "circle", "center_m": [1200, -300], "radius_m": 900},
///     "path": "tour"
/// }"#).unwrap();
/// let profile = req.profile.clone().unwrap();
/// let planned = plan(&req, &profile, &Limits::default(), &Budget::unlimited()).unwrap();
/// assert!(planned.coverage_rate >= 1.0 - 1e-9);
/// assert_eq!(planned.footprints.len(), planned.coverage.cells.len());
/// assert!(planned.path.unwrap().optimal);
/// ```
pub fn plan(req: &PlanRequest, profile: &Profile, limits: &Limits, budget: &Budget) -> Result<Planned, ApiError> {
    prepare(req, profile, limits)?.run(budget)
}
