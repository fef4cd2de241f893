//! The planning pipeline, once: a request in SI units in, a [`Planned`]
//! (the plan's facts) or a [`PlanError`] out. No HTTP, no JSON: the
//! service, the CLI and the experiments all call this.
//!
//! Planning runs in two steps so that the service can choose where to run
//! the expensive part: [`prepare`] checks everything ([`validate`]) and
//! estimates the work (microseconds, bounded by the cell cap), refusing
//! what cannot be planned; [`Prepared::run`] plans the coverage, solves the
//! path, schedules it and measures the coverage under a [`Budget`], the
//! one way a deadline reaches the planners. [`prepare_quick`] is
//! [`prepare`] for the plans small enough to make on a request's own
//! thread ([`cost`]); [`moving`] plans for a platform that moves.

pub mod cost;
pub mod hidden;
mod kinds;
pub mod moving;
mod planned;
mod request;
pub mod terrain;
pub mod validate;

pub use crate::coverage::PlanError;
pub use cost::{CHEAP_CELLS, CHEAP_VERTICES, Cost, QUICK_CELLS, QUICK_ESTIMATE_CELLS, QUICK_VERTICES, Quick, prepare_quick};
pub use planned::{PathLength, Planned, StageTimes};
pub use request::{Equipment, Limits, Request};
pub use terrain::{Ground, OnTerrain, TerrainFacts};
pub use validate::scene;

use crate::budget::Budget;
use crate::coverage::{self, Coverage, Method, Scene};
use crate::geometry::GimbalKind;
use crate::path::{self, Path, PathCost, PathKind, PathMetric, Timing};
use std::time::{Duration, Instant};

/// A validated request with its scene and estimate, ready to plan.
#[derive(Debug, Clone)]
pub struct Prepared {
    kind: GimbalKind,
    /// Whether the outer axis turns without end (a continuous yaw).
    wraps: bool,
    method: Method,
    path: PathKind,
    path_cost: PathCost,
    timing: Option<Timing>,
    velocity: Option<[f64; 2]>,
    scene: Scene,
    limits: Limits,
    estimate: usize,
    /// The plan of a static `ahg` request, made by the estimate.
    ahg: Option<Coverage>,
    /// The scene's terrain, when the ground is one.
    terrain: Option<OnTerrain>,
    /// The time spent validating and estimating: the stages' clock stops
    /// while a prepared request waits for a lane.
    prepared_in: Duration,
}

/// Check `req` and estimate its work under `limits`, refusing whatever
/// cannot be planned: bad values, an ROI beyond the horizon, the gimbal
/// limits or the resolution disk, a plan over the cell cap.
pub fn prepare(req: &Request, limits: &Limits) -> Result<Prepared, PlanError> {
    checked(req, limits)?.estimated()
}

/// The time since `clock`, which restarts.
fn lap(clock: &mut Instant) -> Duration {
    let now = Instant::now();
    now.duration_since(std::mem::replace(clock, now))
}

/// Everything [`prepare`] checks but the estimate.
fn checked(req: &Request, limits: &Limits) -> Result<Prepared, PlanError> {
    // Coverage time counts validation too: it includes the meridional caliper.
    let start = Instant::now();
    let kind = req.equipment.kind;
    // The gimbal's own limits, by their own names, before its planning
    // problem exchanges them (the paper's kind is checked with the rest).
    let errs = if kind == GimbalKind::RollPitch { validate::kind_axes(&req.equipment) } else { validate::optics(&req.equipment) };
    if !errs.is_empty() {
        return Err(PlanError::Invalid(errs));
    }
    let planning = kinds::planning_request(req);
    let validate::Checked { timing, scene, terrain } = validate::request(&planning).map_err(|e| kinds::true_error(kind, e))?;
    let mut limits = *limits;
    if let Some(seed) = req.seed {
        limits.coverage.pso.seed = seed;
        limits.coverage.fewest.seed = seed;
    }
    let prepared_in = start.elapsed();
    Ok(Prepared {
        kind,
        wraps: validate::outer_axis_wraps(&req.equipment),
        method: req.method,
        path: req.path,
        path_cost: req.path_cost,
        timing,
        velocity: req.moves().then_some(req.velocity),
        scene,
        limits,
        estimate: 0,
        ahg: None,
        terrain,
        prepared_in,
    })
}

impl Prepared {
    /// The checked request with [`prepare`]'s estimate under its limits'
    /// cell cap (for a request [`prepare_quick`] checked and left to a lane).
    pub fn estimated(mut self) -> Result<Prepared, PlanError> {
        self.estimate(self.limits.coverage.max_cells)?;
        Ok(self)
    }

    /// Plan, solve the path and measure the coverage, giving up with
    /// [`PlanError::Cancelled`] when `budget` runs out.
    pub fn run(self, budget: &Budget) -> Result<Planned, PlanError> {
        let started = Instant::now();
        let mut clock = started;
        let mut opts = self.limits.coverage;
        // PSO answers with its best plan when its own budget ends: keep that
        // well inside the request's deadline, leaving time for the tour and
        // the coverage rate.
        if let Some(left) = budget.remaining() {
            opts.pso.time_budget = opts.pso.time_budget.min(left.mul_f64(0.8));
            opts.fewest.time_budget = opts.fewest.time_budget.min(left.mul_f64(0.8));
        }
        if let (Some(velocity), Some(timing)) = (self.velocity, self.timing) {
            let motion = moving::Motion { velocity, timing, path: self.path, path_cost: self.path_cost, wraps: self.wraps };
            let surface = self.terrain.as_ref().map(|on| terrain::MovingTerrain::new(on, budget)).transpose()?;
            let m = moving::plan_moving(&self.scene, &motion, surface.as_ref(), &opts, &self.limits.tour, budget)?;
            let terrain = match (&self.terrain, &surface) {
                (Some(on), Some(t)) => {
                    let cameras: Vec<[f64; 3]> = m.positions.iter().map(|&p| t.camera_at(p)).collect();
                    let (kind, scene) = (self.scene.kind(), &self.scene);
                    Some(terrain::facts(on, kind, scene.camera(), scene.platform().heading, &m.coverage, Some(&cameras)))
                }
                _ => None,
            };
            let total = self.prepared_in + started.elapsed();
            let path_length = m.path.as_ref().map(|p| lengths(p, &m.coverage, self.path_cost, Some(&timing), self.wraps));
            return Ok(Planned {
                kind: self.kind,
                method: self.method,
                scene: self.scene,
                coverage: m.coverage,
                footprints: m.footprints,
                coverage_rate: m.coverage_rate,
                cell_count_lower_bound: None,
                path: m.path,
                path_length,
                path_cost: self.path_cost,
                timing: Some(timing),
                schedule: Some(m.schedule),
                velocity: Some(velocity),
                terrain,
                // Planning, ordering, aiming and checking are one loop: its
                // path solving is the path's time, its coverage rates the
                // rate's, the rest the coverage's.
                times: StageTimes {
                    coverage: total.saturating_sub(m.path_time + m.rate_time),
                    path: m.path_time,
                    coverage_rate: m.rate_time,
                    total,
                },
            });
        }
        let cov = match self.ahg {
            Some(cov) => cov,
            None => coverage::plan_within(self.method, &self.scene, &opts, budget)?,
        };
        // Part of planning, for the method that reports it.
        let cell_count_lower_bound = (self.method == Method::FewestCells).then(|| coverage::cell_count_lower_bound(&self.scene)).flatten();
        let coverage_time = self.prepared_in + lap(&mut clock);
        let metric = self.path_cost.metric(self.timing.as_ref(), self.wraps);
        let path = path::solve(self.path, &cov.cells, metric, &self.limits.tour, budget)?;
        let schedule = self.timing.map(|t| {
            let orientations: Vec<_> = cov.cells.iter().map(|c| c.orientation).collect();
            let order = path::visiting_order(path.as_ref(), orientations.len());
            path::schedule(&orientations, &order, &t, path.as_ref().is_some_and(|p| p.closed))
        });
        let path_length = path.as_ref().map(|p| lengths(p, &cov, self.path_cost, self.timing.as_ref(), self.wraps));
        let path_time = lap(&mut clock);
        let footprints = crate::metrics::footprints(&self.scene, &cov);
        if footprints.len() != cov.cells.len() {
            return Err(PlanError::Bug("a planned cell has no bounded footprint; please report this input"));
        }
        // The area left is the same in any order, the work is not: a
        // yaw_pitch plan's rings run outwards and their footprints grow with
        // the distance, and subtracting the large outer ones first leaves
        // fewer pieces to cut (5 % of such a plan's time; roll_pitch zones
        // gain nothing from another order).
        let coverage_rate = if self.scene.kind() == GimbalKind::YawPitch {
            let outer_first: Vec<_> = footprints.iter().rev().copied().collect();
            crate::metrics::coverage_rate_within(self.scene.roi(), &outer_first, budget)?
        } else {
            crate::metrics::coverage_rate_within(self.scene.roi(), &footprints, budget)?
        };
        let terrain = self
            .terrain
            .as_ref()
            .map(|on| terrain::facts(on, self.scene.kind(), self.scene.camera(), self.scene.platform().heading, &cov, None));
        let rate_time = lap(&mut clock);
        Ok(Planned {
            kind: self.kind,
            method: self.method,
            scene: self.scene,
            coverage: cov,
            footprints,
            coverage_rate,
            cell_count_lower_bound,
            path,
            path_length,
            path_cost: self.path_cost,
            timing: self.timing,
            schedule,
            velocity: None,
            terrain,
            times: StageTimes {
                coverage: coverage_time,
                path: path_time,
                coverage_rate: rate_time,
                total: self.prepared_in + started.elapsed(),
            },
        })
    }
}

/// The length of `p` through `cov` in both units: the solved one as the
/// solver gave it, the other along the same order.
fn lengths(p: &Path, cov: &Coverage, cost: PathCost, timing: Option<&Timing>, wraps: bool) -> PathLength {
    let along = |metric: &dyn PathMetric| path::length_along(metric, &cov.cells, &p.order, p.closed);
    match (cost, timing) {
        (PathCost::Time, _) => PathLength { angle: along(PathCost::Angle.metric(None, wraps)), time: Some(p.length) },
        (PathCost::Angle, Some(t)) => PathLength { angle: p.length, time: Some(along(t)) },
        (PathCost::Angle, None) => PathLength { angle: p.length, time: None },
    }
}

/// Plan `req` under `limits` and `budget`: [`prepare`] then
/// [`Prepared::run`].
///
/// # Examples
///
/// ```
/// use stepstare::budget::Budget;
/// use stepstare::geometry::{Platform, RoiShape};
/// use stepstare::path::PathKind;
/// use stepstare::planner::{Equipment, Limits, Request, plan};
///
/// let roi = RoiShape::Circle { center: [1200.0, -300.0], radius: 900.0 };
/// let req = Request { path: PathKind::Tour, ..Request::new(Equipment::table1(), Platform::table1(), roi) };
/// let planned = plan(&req, &Limits::default(), &Budget::unlimited()).unwrap();
/// assert!(planned.coverage_rate >= 1.0 - 1e-9);
/// assert_eq!(planned.footprints.len(), planned.coverage.cells.len());
/// assert!(planned.path.unwrap().optimal);
/// ```
pub fn plan(req: &Request, limits: &Limits, budget: &Budget) -> Result<Planned, PlanError> {
    prepare(req, limits)?.run(budget)
}
