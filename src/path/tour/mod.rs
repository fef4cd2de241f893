//! Closed tours of minimum cost (paper Sec. 4.3, the symmetric TSP of Eq. 37).
//!
//! Up to [`TourOptions::exact_max`] cells the tour is exact: depth-first
//! branch and bound from a local-search incumbent, pruned by a bound on the
//! rest of the tour (cheapest edge out of the current cell + a minimum
//! spanning tree of the unvisited cells + cheapest edge back to the start),
//! with Held–Karp dynamic programming if the node budget runs out. Beyond
//! that, the local-search tour is returned with a Held–Karp (1-tree with
//! subgradient ascent) lower bound, so the gap is known.

mod branch_bound;
mod held_karp;
mod local_search;
mod neighbours;
mod one_tree;

pub use held_karp::held_karp;

use super::{CostMatrix, Path, PathKind, path_length};
use crate::budget::{Budget, Cancelled};
use std::time::{Duration, Instant};

/// Limits of the tour solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TourOptions {
    /// Largest cell count solved exactly (at most 20).
    pub exact_max: usize,
    /// Branch-and-bound nodes before switching to Held–Karp.
    pub node_limit: usize,
    /// Perturbation rounds of the heuristic beyond `exact_max`, per hundred
    /// cells or part of them (100 kicks for 60 cells, 2100 for 2068).
    pub kicks: usize,
    /// Subgradient iterations of the lower bound.
    pub bound_iterations: usize,
    /// Wall-clock cap on the heuristic's perturbation rounds. Only a
    /// safety net: within it the answer depends on the input alone.
    pub time_budget: Duration,
}

impl Default for TourOptions {
    fn default() -> Self {
        TourOptions { exact_max: 16, node_limit: 200_000, kicks: 100, bound_iterations: 40, time_budget: Duration::from_millis(200) }
    }
}

/// Closed tour through all cells of `costs` (see the module docs). The
/// order starts at cell 0.
///
/// # Examples
///
/// ```
/// use stepstare::budget::Budget;
/// use stepstare::path::{CostMatrix, TourOptions, tour};
///
/// // Four orientations on a unit square (Chebyshev costs): the best closed
/// // tour walks its rim, length 4.
/// let c = CostMatrix::from_values(4, vec![0., 1., 1., 1., 1., 0., 1., 1., 1., 1., 0., 1., 1., 1., 1., 0.]);
/// let p = tour(&c, &TourOptions::default(), &Budget::unlimited()).unwrap();
/// assert!(p.optimal && p.closed);
/// assert_eq!(p.length, 4.0);
/// ```
pub fn tour(costs: &CostMatrix, opts: &TourOptions, budget: &Budget) -> Result<Path, Cancelled> {
    tour_from(costs, opts, None, budget)
}

/// [`tour`] with an optional starting order for the heuristic (for example
/// the boustrophedon order, already a good tour on a grid); the better of it
/// and nearest neighbour after local search is kept.
///
/// `opts.time_budget` only ends the heuristic's improvement early (the
/// answer is still a tour); `budget` running out abandons the search with
/// [`Cancelled`].
pub fn tour_from(costs: &CostMatrix, opts: &TourOptions, seed: Option<&[usize]>, budget: &Budget) -> Result<Path, Cancelled> {
    let n = costs.len();
    let done = |order: Vec<usize>| {
        let length = path_length(costs, &order, true);
        Path { kind: PathKind::Tour, order, closed: true, length, optimal: true, lower_bound: Some(length) }
    };
    if n <= 3 {
        return Ok(done((0..n).collect()));
    }
    // One wall-clock budget for the heuristic's kicks and the bound's
    // iterations: on thousands of cells each bound iteration is O(n²).
    let deadline = Instant::now() + opts.time_budget;
    let nbrs = neighbours::neighbours(costs, budget)?;
    let (order, len) = local_search::tour(costs, &nbrs, opts, n > opts.exact_max.min(20), seed, deadline, budget)?;
    if n <= opts.exact_max.min(20) {
        let order = match branch_bound::solve(costs, &order, len, opts.node_limit, budget)? {
            Some(o) => o,
            None => held_karp::solve(costs, budget)?.0,
        };
        return Ok(done(order));
    }
    let (lb, _) = one_tree::bound(costs, &nbrs, len, opts.bound_iterations, Some(deadline), budget)?;
    let optimal = proves(lb, len);
    let lower_bound = Some(if optimal { len } else { lb });
    Ok(Path { kind: PathKind::Tour, order, closed: true, length: len, optimal, lower_bound })
}

/// How much shorter than a known tour another must be to count as
/// shorter: the heuristic's kicks and branch and bound both ask.
fn tolerance(len: f64) -> f64 {
    1e-12 * len.abs().max(f64::MIN_POSITIVE)
}

/// Whether lower bound `bound` shows that no tour is shorter than `len`
/// by more than the [`tolerance`].
fn proves(bound: f64, len: f64) -> bool {
    bound >= len - tolerance(len)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::is_permutation;
    use crate::path::oracle::brute_force_tour as brute_force;
    use one_tree::penalties;

    fn one_tree_bound(c: &CostMatrix, upper: f64, iterations: usize, deadline: Option<Instant>, budget: &Budget) -> Result<f64, Cancelled> {
        penalties(c, upper, iterations, deadline, budget).map(|r| r.0)
    }

    pub(super) fn random_matrix(seed: u64, n: usize, grid: bool) -> CostMatrix<'static> {
        let mut next = crate::path::oracle::uniform(seed);
        let pts: Vec<(f64, f64)> =
            (0..n).map(|i| if grid { ((i / 4) as f64 * 0.1, (i % 4) as f64 * 0.08 + next() * 0.01) } else { (next(), next()) }).collect();
        let mut v = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                v[i * n + j] = (pts[i].0 - pts[j].0).abs().max((pts[i].1 - pts[j].1).abs());
            }
        }
        CostMatrix::from_values(n, v)
    }

    #[test]
    fn exact_tour_equals_brute_force() {
        for n in 0..=9 {
            for seed in 0..12 {
                let c = random_matrix(seed * 31 + n as u64, n, seed % 2 == 0);
                let p = tour(&c, &TourOptions::default(), &Budget::unlimited()).unwrap();
                assert!(is_permutation(&p.order, n));
                assert!(p.optimal && p.closed);
                let want = brute_force(&c);
                assert!((p.length - want).abs() < 1e-12, "n {n} seed {seed}: {} vs {want}", p.length);
                assert!((p.length - path_length(&c, &p.order, true)).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn exact_tour_equals_held_karp_up_to_13() {
        for n in 10..=13 {
            for seed in 0..6 {
                let c = random_matrix(seed * 7 + n as u64, n, seed % 2 == 1);
                let p = tour(&c, &TourOptions::default(), &Budget::unlimited()).unwrap();
                let (hk_order, hk) = held_karp(&c);
                assert!(is_permutation(&hk_order, n));
                assert!((path_length(&c, &hk_order, true) - hk).abs() < 1e-12);
                assert!((p.length - hk).abs() < 1e-12, "n {n} seed {seed}: {} vs {hk}", p.length);
                // With no node budget at all, Held–Karp answers.
                let fallback = tour(&c, &TourOptions { node_limit: 0, ..TourOptions::default() }, &Budget::unlimited()).unwrap();
                assert!((fallback.length - hk).abs() < 1e-12 && fallback.optimal);
            }
        }
    }

    #[test]
    fn heuristic_is_a_tour_with_a_valid_bound_and_deterministic() {
        for (n, seed) in [(40, 1u64), (60, 2), (25, 3)] {
            let c = random_matrix(seed, n, seed == 2);
            let p = tour(&c, &TourOptions::default(), &Budget::unlimited()).unwrap();
            assert!(is_permutation(&p.order, n) && p.order[0] == 0);
            assert!(!p.optimal || p.lower_bound == Some(p.length));
            let lb = p.lower_bound.unwrap();
            assert!(lb <= p.length + 1e-12 && lb > 0.5 * p.length, "bound {lb} vs {}", p.length);
            assert_eq!(tour(&c, &TourOptions::default(), &Budget::unlimited()).unwrap(), p);
        }
        // The bound never exceeds the optimum (checked where it is known).
        for seed in 0..10 {
            let c = random_matrix(seed + 100, 11, seed % 2 == 0);
            let lb = one_tree_bound(&c, held_karp(&c).1 * 1.05, 60, None, &Budget::unlimited()).unwrap();
            assert!(lb <= held_karp(&c).1 + 1e-12);
        }
    }

    /// Cells on a jittered grid in pitch and roll, `rows × cols`.
    fn grid_cells(rows: usize, cols: usize, seed: u64) -> Vec<crate::coverage::Cell> {
        let mut next = crate::path::oracle::uniform(seed);
        (0..rows * cols)
            .map(|i| {
                let (r, k) = ((i / cols) as f64, (i % cols) as f64);
                let orientation = crate::geometry::Orientation { pitch: 0.02 * r + 0.002 * next(), roll: 0.015 * k + 0.002 * next() };
                crate::coverage::Cell { orientation, zone: i / cols }
            })
            .collect()
    }

    #[test]
    fn neighbour_lists_from_the_grid_equal_those_of_all_pairs() {
        use crate::path::{Chebyshev, Timing};
        let timing = Timing { rate: [1.0, 0.5], accel: Some([2.0, 4.0]), settle: 0.01, exposure: 0.0, wraps: false };
        for (metric, seed) in [(&Chebyshev as &dyn crate::path::PathMetric, 1), (&timing, 2)] {
            let cells = grid_cells(13, 23, seed);
            let c = CostMatrix::new(&cells, metric);
            let grid = neighbours::neighbours(&c, &Budget::unlimited()).unwrap();
            // The same costs without orientations: every pair compared.
            let n = c.len();
            let values = (0..n * n).map(|k| c.get(k / n, k % n)).collect();
            let all = neighbours::neighbours(&CostMatrix::from_values(n, values), &Budget::unlimited()).unwrap();
            assert_eq!(grid, all);
        }
    }

    #[test]
    fn a_big_tour_has_a_valid_bound() {
        // 1200 cells: costs computed on demand, neighbours from the grid,
        // penalties tuned on the candidate edges. The bound must be the
        // 1-tree of all pairs under its penalties: checked against Kruskal
        // over every pair.
        let cells = grid_cells(30, 40, 3);
        let c = CostMatrix::new(&cells, &crate::path::Chebyshev);
        assert!(c.points().is_some() && c.len() > crate::path::DENSE_MAX);
        let p = tour(&c, &TourOptions::default(), &Budget::unlimited()).unwrap();
        assert!(is_permutation(&p.order, c.len()) && !p.optimal);
        assert!((p.length - path_length(&c, &p.order, true)).abs() < 1e-9);
        let lb = p.lower_bound.unwrap();
        assert!(lb <= p.length && lb > 0.9 * p.length, "bound {lb}, tour {}", p.length);
        let nbrs = neighbours::neighbours(&c, &Budget::unlimited()).unwrap();
        let (value, pi) = one_tree::bound(&c, &nbrs, p.length, 40, None, &Budget::unlimited()).unwrap();
        let n = c.len();
        let mut edges: Vec<(f64, usize, usize)> =
            (1..n).flat_map(|i| (i + 1..n).map(move |j| (i, j))).map(|(i, j)| (c.get(i, j) + pi[i] + pi[j], i, j)).collect();
        edges.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut root: Vec<usize> = (0..n).collect();
        fn find(root: &mut [usize], v: usize) -> usize {
            let mut r = v;
            while root[r] != r {
                r = root[r];
            }
            root[v] = r;
            r
        }
        let mut tree = 0.0;
        for (w, i, j) in edges {
            let (a, b) = (find(&mut root, i), find(&mut root, j));
            if a != b {
                root[a] = b;
                tree += w;
            }
        }
        let mut at_zero: Vec<f64> = (1..n).map(|j| c.get(0, j) + pi[0] + pi[j]).collect();
        at_zero.sort_by(f64::total_cmp);
        let kruskal = tree + at_zero[0] + at_zero[1] - 2.0 * pi.iter().sum::<f64>();
        assert!((value - kruskal).abs() <= 1e-9 * kruskal.abs(), "bound {value}, Kruskal {kruskal}");
    }

    #[test]
    fn a_spent_budget_abandons_every_stage() {
        let spent = Budget::until(Instant::now());
        for n in [8, 14, 40] {
            let c = random_matrix(5, n, false);
            assert_eq!(tour(&c, &TourOptions::default(), &spent), Err(Cancelled), "n {n}");
        }
        let c = random_matrix(5, 12, false);
        assert!(held_karp::solve(&c, &spent).is_err());
        assert!(one_tree_bound(&c, 1.0, 10, None, &spent).is_err());
    }
}
