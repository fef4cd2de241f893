//! Path costs between orientations.

use crate::budget::{Budget, Cancelled};
use crate::coverage::Cell;
use crate::geometry::Orientation;

/// A symmetric, non-negative cost of moving the gimbal between two
/// orientations, non-decreasing in each axis' change (both axes move at
/// once, each taking longer the further it turns): the tour's neighbour
/// search prunes by that. Solvers only see the resulting [`CostMatrix`].
pub trait PathMetric {
    /// Cost of moving from `a` to `b`.
    fn cost(&self, a: Orientation, b: Orientation) -> f64;
}

/// How far the outer axis turns from `a` to `b` (≥ 0): the shorter way
/// round when it `wraps`.
#[inline]
pub fn outer_turn(a: Orientation, b: Orientation, wraps: bool) -> f64 {
    let d = (a.roll - b.roll).abs();
    if wraps { d.rem_euclid(std::f64::consts::TAU).min(std::f64::consts::TAU - d.rem_euclid(std::f64::consts::TAU)) } else { d }
}

/// [`Chebyshev`] for a gimbal whose outer axis turns without end (a
/// continuous yaw): `max(|Δpitch|, Δyaw)` with `Δyaw` the shorter way round.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WrappingChebyshev;

impl PathMetric for WrappingChebyshev {
    fn cost(&self, a: Orientation, b: Orientation) -> f64 {
        (a.pitch - b.pitch).abs().max(outer_turn(a, b, true))
    }
}

/// The paper's path cost (Eq. 38): `max(|Δpitch|, |Δroll|)` in radians,
/// because both gimbal axes move at once.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Chebyshev;

impl PathMetric for Chebyshev {
    fn cost(&self, a: Orientation, b: Orientation) -> f64 {
        (a.pitch - b.pitch).abs().max((a.roll - b.roll).abs())
    }
}

/// Symmetric costs between cells: a dense row-major matrix up to
/// [`DENSE_MAX`] cells, computed from the orientations and the metric on
/// demand beyond (5000 cells would be 200 MB dense, and the heuristic
/// looks at a few dozen entries per cell).
#[derive(Clone)]
pub struct CostMatrix<'m> {
    n: usize,
    /// Row-major values; empty when computed on demand.
    dense: Vec<f64>,
    /// The cells' orientations and the metric, when made from cells.
    points: Option<(Vec<Orientation>, &'m dyn PathMetric)>,
}

/// Cells above which a matrix made from cells keeps their orientations.
const POINTS_MIN: usize = 64;

// A matrix computed on demand needs the orientations.
const _: () = assert!(POINTS_MIN < DENSE_MAX);

/// Most cells whose costs are kept as a dense matrix (8 MB).
pub const DENSE_MAX: usize = 1024;

impl std::fmt::Debug for CostMatrix<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CostMatrix").field("n", &self.n).field("dense", &!self.dense.is_empty()).finish()
    }
}

impl PartialEq for CostMatrix<'_> {
    fn eq(&self, other: &Self) -> bool {
        self.n == other.n && (0..self.n).all(|i| (0..self.n).all(|j| self.get(i, j) == other.get(i, j)))
    }
}

impl<'m> CostMatrix<'m> {
    /// Costs between every pair of `cells` under `metric`.
    pub fn new(cells: &[Cell], metric: &'m dyn PathMetric) -> Self {
        match Self::within(cells, metric, &Budget::unlimited()) {
            Ok(m) => m,
            Err(Cancelled) => unreachable!("an unlimited budget never runs out"),
        }
    }

    /// [`CostMatrix::new`], giving up when `budget` runs out (asked every
    /// few rows: a dense matrix of a thousand cells takes milliseconds).
    pub fn within(cells: &[Cell], metric: &'m dyn PathMetric, budget: &Budget) -> Result<Self, Cancelled> {
        let n = cells.len();
        // The orientations serve the neighbour search of big tours.
        let points = (n > POINTS_MIN).then(|| (cells.iter().map(|c| c.orientation).collect(), metric));
        if n > DENSE_MAX {
            budget.check()?;
            return Ok(CostMatrix { n, dense: Vec::new(), points });
        }
        let mut c = vec![0.0; n * n];
        for i in 0..n {
            budget.check_every(i, n)?;
            for j in (i + 1)..n {
                let v = metric.cost(cells[i].orientation, cells[j].orientation);
                c[i * n + j] = v;
                c[j * n + i] = v;
            }
        }
        Ok(CostMatrix { n, dense: c, points })
    }

    /// A matrix from explicit values (row-major, `n × n`, symmetric).
    ///
    /// # Panics
    /// If `values.len() != n * n`.
    pub fn from_values(n: usize, values: Vec<f64>) -> Self {
        assert_eq!(values.len(), n * n, "cost matrix must be n × n");
        CostMatrix { n, dense: values, points: None }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether there are no cells.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Cost between cells `i` and `j`.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        // One bounds check decides: a matrix computed on demand has no values.
        match self.dense.get(i * self.n + j) {
            Some(&v) => v,
            None => self.computed(i, j),
        }
    }

    /// The cost of a matrix computed on demand (NaN, which no solver
    /// takes, for indices outside a matrix of values).
    fn computed(&self, i: usize, j: usize) -> f64 {
        match &self.points {
            Some((at, metric)) if self.dense.is_empty() => metric.cost(at[i], at[j]),
            _ => f64::NAN,
        }
    }

    /// The cells' orientations and the metric, for a matrix made from
    /// more than 64 cells (not for [`from_values`](Self::from_values)).
    pub fn points(&self) -> Option<(&[Orientation], &'m dyn PathMetric)> {
        self.points.as_ref().map(|(at, m)| (at.as_slice(), *m))
    }
}
