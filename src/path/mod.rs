//! Rotation paths through the cells of a coverage (paper Sec. 4.3).
//!
//! Costs come from a [`PathMetric`] (the paper's Chebyshev distance, Eq. 38,
//! now; a slew-time model can be added beside it) through a [`CostMatrix`],
//! so the solvers never see angles.
//!
//! - [`boustrophedon`]: open path, zone by zone in pitch order with
//!   alternating roll direction, the best of four variants.
//! - [`tour`]: closed tour of minimum cost: exact by branch and bound (Held–Karp
//!   dynamic programming as a fallback) up to [`TourOptions::exact_max`]
//!   cells, a local-search heuristic with a Held–Karp lower bound beyond.

mod boustrophedon;
mod metric;
pub mod oracle;
mod timing;
mod tour;

pub use boustrophedon::boustrophedon;
pub use metric::{Chebyshev, CostMatrix, DENSE_MAX, PathMetric, WrappingChebyshev, outer_turn};
pub use timing::{Schedule, Timing, schedule};
pub use tour::{TourOptions, held_karp, tour, tour_from};

use crate::budget::{Budget, Cancelled};
use crate::coverage::Cell;

/// Which path to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PathKind {
    /// No path.
    #[default]
    None,
    /// Open boustrophedon path (scanning several ROIs in sequence).
    Boustrophedon,
    /// Closed tour (periodic revisits).
    Tour,
}

/// What a path minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum PathCost {
    /// Chebyshev angle (Eq. 38).
    #[default]
    Angle,
    /// Seconds of the gimbal's steps (rest-to-rest moves, both axes at once).
    Time,
}

impl PathCost {
    /// The metric that measures this cost: the timing model's steps for
    /// `Time` (validation makes sure there is one), else Chebyshev angle,
    /// the outer axis the shorter way round when it `wraps` (a timing
    /// model knows whether its own does).
    pub fn metric(self, timing: Option<&Timing>, wraps: bool) -> &dyn PathMetric {
        match (self, timing) {
            (PathCost::Time, Some(t)) => t,
            _ if wraps => &WrappingChebyshev,
            _ => &Chebyshev,
        }
    }
}

/// The order `path` visits `n` cells in: its own, or cell order without a
/// path.
pub fn visiting_order(path: Option<&Path>, n: usize) -> Vec<usize> {
    path.map_or_else(|| (0..n).collect(), |p| p.order.clone())
}

/// Whether `order` visits each of the cells `0..n` exactly once.
///
/// # Examples
///
/// ```
/// use stepstare::path::is_permutation;
/// assert!(is_permutation(&[2, 0, 1], 3));
/// assert!(!is_permutation(&[0, 0, 1], 3) && !is_permutation(&[0, 1], 3));
/// ```
pub fn is_permutation(order: &[usize], n: usize) -> bool {
    let mut seen = vec![false; n];
    order.len() == n && order.iter().all(|&v| v < n && !std::mem::replace(&mut seen[v], true))
}

/// A path through the cells.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// Which solver made it.
    pub kind: PathKind,
    /// Cell indices in visiting order, each once; a closed path returns from
    /// the last to the first.
    pub order: Vec<usize>,
    /// Whether the path returns to its start.
    pub closed: bool,
    /// Total cost in the metric's unit (radians for [`Chebyshev`]).
    pub length: f64,
    /// Whether `length` is proven minimal for this kind of path.
    pub optimal: bool,
    /// A proven lower bound on the minimal length (equal to `length` when
    /// optimal), where the solver computes one.
    pub lower_bound: Option<f64>,
}

/// Compute the path of `kind` through `cells` with `metric`; `None` for
/// [`PathKind::None`]. Gives up with [`Cancelled`] when `budget` runs out.
///
/// # Examples
///
/// ```
/// use stepstare::budget::Budget;
/// use stepstare::coverage::Cell;
/// use stepstare::geometry::Orientation;
/// use stepstare::path::{Chebyshev, PathKind, TourOptions, solve};
///
/// let at = |pitch: f64, roll: f64, zone| Cell { orientation: Orientation { pitch, roll }, zone };
/// let cells = [at(0.0, 0.0, 0), at(0.0, 0.1, 0), at(0.1, 0.1, 1), at(0.1, 0.0, 1)];
/// let path = solve(PathKind::Tour, &cells, &Chebyshev, &TourOptions::default(), &Budget::unlimited()).unwrap().unwrap();
/// assert!(path.closed && path.optimal);
/// assert!((path.length - 0.4).abs() < 1e-12); // radians: the square's rim
/// ```
pub fn solve(
    kind: PathKind,
    cells: &[Cell],
    metric: &dyn PathMetric,
    opts: &TourOptions,
    budget: &Budget,
) -> Result<Option<Path>, Cancelled> {
    match kind {
        PathKind::None => Ok(None),
        PathKind::Boustrophedon => Ok(Some(boustrophedon(cells, &CostMatrix::within(cells, metric, budget)?))),
        PathKind::Tour => {
            let costs = CostMatrix::within(cells, metric, budget)?;
            let seed = boustrophedon(cells, &costs).order;
            tour_from(&costs, opts, Some(&seed), budget).map(Some)
        }
    }
}

/// Length of `order` through `cells` under `metric`, with the closing leg
/// when `closed`: [`path_length`] without building a cost matrix (an
/// answer's length under another metric than its path was solved for).
pub fn length_along(metric: &dyn PathMetric, cells: &[Cell], order: &[usize], closed: bool) -> f64 {
    let leg = |a: usize, b: usize| metric.cost(cells[a].orientation, cells[b].orientation);
    let open: f64 = order.windows(2).map(|w| leg(w[0], w[1])).sum();
    match (closed, order.first(), order.last()) {
        (true, Some(&a), Some(&b)) if order.len() > 1 => open + leg(b, a),
        _ => open,
    }
}

/// Length of `order` under `costs`, with the closing leg when `closed`.
pub fn path_length(costs: &CostMatrix, order: &[usize], closed: bool) -> f64 {
    let open: f64 = order.windows(2).map(|w| costs.get(w[0], w[1])).sum();
    match (closed, order.first(), order.last()) {
        (true, Some(&a), Some(&b)) if order.len() > 1 => open + costs.get(b, a),
        _ => open,
    }
}
