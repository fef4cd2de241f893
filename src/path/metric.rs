//! Path costs between orientations.

use crate::budget::{Budget, Cancelled};
use crate::coverage::Cell;
use crate::geometry::Orientation;

/// A symmetric, non-negative cost of moving the gimbal between two
/// orientations. Solvers only see the resulting [`CostMatrix`].
pub trait PathMetric {
    /// Cost of moving from `a` to `b`.
    fn cost(&self, a: Orientation, b: Orientation) -> f64;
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

/// Dense symmetric cost matrix, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct CostMatrix {
    n: usize,
    c: Vec<f64>,
}

impl CostMatrix {
    /// Costs between every pair of `cells` under `metric`.
    pub fn new(cells: &[Cell], metric: &dyn PathMetric) -> Self {
        match Self::within(cells, metric, &Budget::unlimited()) {
            Ok(m) => m,
            Err(Cancelled) => unreachable!("an unlimited budget never runs out"),
        }
    }

    /// [`CostMatrix::new`], giving up when `budget` runs out (asked every
    /// few rows: on thousands of cells the matrix alone takes milliseconds).
    pub fn within(cells: &[Cell], metric: &dyn PathMetric, budget: &Budget) -> Result<Self, Cancelled> {
        let n = cells.len();
        let mut c = vec![0.0; n * n];
        for i in 0..n {
            budget.check_every(i, n)?;
            for j in (i + 1)..n {
                let v = metric.cost(cells[i].orientation, cells[j].orientation);
                c[i * n + j] = v;
                c[j * n + i] = v;
            }
        }
        Ok(CostMatrix { n, c })
    }

    /// A matrix from explicit values (row-major, `n × n`, symmetric).
    ///
    /// # Panics
    /// If `values.len() != n * n`.
    pub fn from_values(n: usize, values: Vec<f64>) -> Self {
        assert_eq!(values.len(), n * n, "cost matrix must be n × n");
        CostMatrix { n, c: values }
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
        self.c[i * self.n + j]
    }

    /// Row `i`.
    #[inline]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.c[i * self.n..(i + 1) * self.n]
    }
}
