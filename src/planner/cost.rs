//! How much work a plan is, and so where the service makes it: on the
//! request's own worker thread (quick), in the interactive planner lane
//! (cheap) or in the expensive lane.

use super::{Limits, PlanError, Prepared, Request, checked};
use crate::coverage::{self, Cap, Method, Needed, Oversize, PlanOptions, Scene};
use crate::geometry::{Roi, RoiShape};

/// How much work a prepared plan is, for choosing its lane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cost {
    /// A grid method on at most [`CHEAP_CELLS`] estimated cells of a region
    /// of at most [`CHEAP_VERTICES`] vertices: tens to hundreds of microseconds.
    Cheap,
    /// Anything else: a baseline that searches or clips per cell, or a big plan.
    Expensive,
}

/// Largest estimated cell count of a [`Cost::Cheap`] plan.
pub const CHEAP_CELLS: usize = 200;

/// Most vertices of a region in a [`Cost::Cheap`] plan: every zone of every
/// stack tried walks all the rings, and the coverage rate clips them.
pub const CHEAP_VERTICES: usize = 500;

/// Most cells of a quick plan ([`prepare_quick`]): the exact tour's range,
/// where a whole plan answer is tens of microseconds.
pub const QUICK_CELLS: usize = 16;

/// Most cells [`prepare_quick`]'s estimate plans before it leaves the
/// request to a lane to estimate anew. A region's AHG plan tries several
/// groupings and stacks, each up to the cap, so an attempt stopped at
/// [`QUICK_CELLS`] cost about what the whole plan costs, and a lane then
/// made it again: past `QUICK_CELLS`, an estimate up to this cap is kept.
pub const QUICK_ESTIMATE_CELLS: usize = 64;

/// How far past the cell cap the estimate counts, to say how many cells a
/// refused plan needs: AHG's count takes microseconds per cell.
pub const RECOUNT_FACTOR: usize = 8;

/// Most vertices of a quick plan's region (a circle counts as none): its
/// validation and clipping stay within microseconds.
pub const QUICK_VERTICES: usize = 64;

fn grid(method: Method) -> bool {
    matches!(method, Method::Ahg | Method::GridDco | Method::ShgFill | Method::GridFill)
}

impl Prepared {
    /// Estimate the work by AHG's plan, refusing plans of more than
    /// `max_cells`: for a static AHG request the estimate is the plan
    /// itself, kept for [`Prepared::run`] rather than made twice.
    pub(super) fn estimate(&mut self, max_cells: usize) -> Result<(), PlanError> {
        let start = std::time::Instant::now();
        let result = match self.estimate_once(max_cells) {
            // Over the configured cap (not a quick attempt's): say by how much.
            Err(PlanError::TooManyCells { limit }) if limit == self.limits.coverage.max_cells => Err(self.recount(limit)),
            r => r,
        };
        self.prepared_in += start.elapsed();
        result
    }

    /// The refusal of a plan over the cell cap `limit`: AHG's count up to
    /// [`RECOUNT_FACTOR`] times the cap.
    fn recount(&self, limit: usize) -> PlanError {
        let far = limit.saturating_mul(RECOUNT_FACTOR);
        let needed = match coverage::plan(Method::Ahg, &self.scene, &PlanOptions { max_cells: far, ..self.limits.coverage }) {
            Ok(cov) => Needed::About(cov.cells.len().max(limit + 1)),
            Err(PlanError::TooManyCells { .. }) => Needed::MoreThan(far),
            Err(e) => return e,
        };
        PlanError::Oversized(Oversize { needed, limit, cap: Cap::MaxCells })
    }

    fn estimate_once(&mut self, max_cells: usize) -> Result<(), PlanError> {
        let opts = PlanOptions { max_cells, ..self.limits.coverage };
        if self.method == Method::Ahg && self.velocity.is_none() {
            let cov = coverage::plan(Method::Ahg, &self.scene, &opts)?;
            self.estimate = cov.cells.len();
            self.ahg = Some(cov);
        } else {
            self.estimate = estimate(self.method, &self.scene, &opts)?;
        }
        Ok(())
    }

    /// How expensive planning this will be.
    pub fn cost(&self) -> Cost {
        let vertices = match self.scene.roi() {
            Roi::Region(r) => r.rings().map(<[_]>::len).sum(),
            _ => 0,
        };
        if grid(self.method) && self.estimate <= CHEAP_CELLS && vertices <= CHEAP_VERTICES && self.velocity.is_none() {
            Cost::Cheap
        } else {
            Cost::Expensive
        }
    }
}

/// Estimate the cells of planning `scene` with `method` before doing it,
/// refusing what cannot be planned: the estimate runs AHG's zone stack and
/// calipers (microseconds, bounded by the cell cap), so an ROI whose stack
/// stalls at the horizon, whose cells would leave the gimbal limits or
/// reach the horizon, or whose AHG plan is over the cap is a
/// [`PlanError`] here, in the time AHG takes. `sidewinder` tiles the ground
/// with nadir footprints, so its estimate is also the ROI's area over one
/// tile's.
///
/// The estimate is AHG's count for every method; the other methods differ
/// from it by tens of percent on ordinary ROIs, and refuse during planning
/// (bounded by the same cap and the budget) when they need more.
///
/// # Examples
///
/// ```
/// use stepstare::coverage::{Method, PlanError, PlanOptions};
/// use stepstare::planner::cost::estimate;
/// use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};
///
/// let scene = |radius| {
///     let roi = RoiShape::Circle { center: [0.0, 0.0], radius };
///     stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), None, &roi).unwrap()
/// };
/// let n = estimate(Method::Ahg, &scene(900.0), &PlanOptions::default()).unwrap();
/// assert!((4..=20).contains(&n), "{n}");
/// // A disk that reaches far past the horizon is refused at once.
/// assert!(matches!(estimate(Method::Ahg, &scene(1e8), &PlanOptions::default()), Err(PlanError::Invalid(_))));
/// ```
pub fn estimate(method: Method, scene: &Scene, opts: &PlanOptions) -> Result<usize, PlanError> {
    // Bounded by the cap, not by a deadline: the estimate is what decides
    // whether the work is worth a deadline at all.
    let mut n = coverage::plan(Method::Ahg, scene, opts)?.cells.len();
    if method == Method::Sidewinder {
        let tiles = coverage::nadir_tiles(scene)?;
        if tiles > opts.max_cells as f64 {
            return Err(PlanError::TooManyCells { limit: opts.max_cells });
        }
        n = n.max(tiles as usize);
        // It replans the remaining area after every stare, clipping every
        // tile of it with general boolean operations: on a 2-core machine
        // 83 cells took 0.36 s, 165 cells 1.0 s and 638 cells 21 s, so the
        // default limit (150) keeps it within the default deadline (4.5 s).
        if n > opts.sidewinder_max_cells {
            let cap = Cap::Method(Method::Sidewinder);
            return Err(PlanError::Oversized(Oversize { needed: Needed::About(n), limit: opts.sidewinder_max_cells, cap }));
        }
    }
    Ok(n)
}

/// Vertices of the ROI as the request gives it (a circle has none).
fn vertex_count(roi: &RoiShape) -> usize {
    let rings = |outer: &[[f64; 2]], holes: &[Vec<[f64; 2]>]| outer.len() + holes.iter().map(Vec::len).sum::<usize>();
    match roi {
        RoiShape::Circle { .. } => 0,
        RoiShape::Polygon { vertices, holes } => rings(vertices, holes),
        RoiShape::MultiPolygon { polygons } => polygons.iter().map(|p| rings(&p.vertices, &p.holes)).sum(),
    }
}

/// Where [`prepare_quick`] leaves a request.
#[derive(Debug)]
pub enum Quick {
    /// Validated and estimated within [`QUICK_CELLS`]: plan it here.
    Ready(Box<Prepared>),
    /// Validated and estimated, over [`QUICK_CELLS`] cells but within
    /// [`QUICK_ESTIMATE_CELLS`]: a lane plans it with [`Prepared::run`]
    /// (neither validation nor the estimate is repeated).
    Estimated(Box<Prepared>),
    /// Validated, small on its face, but over [`QUICK_ESTIMATE_CELLS`]
    /// cells: a lane finishes it with [`Prepared::estimated`] (validation
    /// is not repeated).
    Validated(Box<Prepared>),
    /// Not small on its face (a searching method, a moving platform, many
    /// vertices): a lane prepares it with [`super::prepare`].
    No,
}

// A quick plan is a cheap one: it never needs the lanes' choice.
const _: () = assert!(QUICK_CELLS <= CHEAP_CELLS && QUICK_VERTICES <= CHEAP_VERTICES);
const _: () = assert!(QUICK_CELLS <= QUICK_ESTIMATE_CELLS);

/// [`super::prepare`] for a request that is small on its face (a grid
/// method, a static platform, at most [`QUICK_VERTICES`] vertices) and
/// turns out to plan within [`QUICK_CELLS`] cells.
///
/// Handing a plan of tens of microseconds to a planner thread and back
/// costs more than making it (two thread wake-ups and context switches on
/// a loaded 2-core machine), so the service makes quick plans on the
/// request's own worker thread. What that thread can be held for is
/// bounded before any planning: the vertex cap bounds validation, and the
/// estimate stops at [`QUICK_ESTIMATE_CELLS`], so a request that is not
/// quick costs only an AHG attempt of at most that many cells before it
/// moves to a lane, which keeps the estimate when it finished. Validation
/// refusals are final here as in a lane.
pub fn prepare_quick(req: &Request, limits: &Limits) -> Result<Quick, PlanError> {
    if !grid(req.method) || req.moves() || vertex_count(&req.roi) > QUICK_VERTICES {
        return Ok(Quick::No);
    }
    let mut prepared = Box::new(checked(req, limits)?);
    match prepared.estimate(QUICK_ESTIMATE_CELLS.min(limits.coverage.max_cells)) {
        Ok(()) if prepared.estimate <= QUICK_CELLS => Ok(Quick::Ready(prepared)),
        Ok(()) => Ok(Quick::Estimated(prepared)),
        Err(PlanError::TooManyCells { .. }) => Ok(Quick::Validated(prepared)),
        Err(e) => Err(e),
    }
}
