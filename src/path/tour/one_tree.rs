//! The Held–Karp (1-tree) lower bound on a closed tour.

use super::{Budget, Cancelled, CostMatrix, Instant};

/// Held–Karp lower bound: the best Lagrangian 1-tree (a spanning tree of
/// cells 1..n plus the two cheapest edges at cell 0, with node penalties
/// tuned by subgradient ascent towards degree 2). `upper` is a known tour
/// length, used for the step size.
pub(super) fn bound(c: &CostMatrix, upper: f64, iterations: usize, deadline: Option<Instant>, budget: &Budget) -> Result<f64, Cancelled> {
    penalties(c, upper, iterations, deadline, budget).map(|r| r.0)
}

/// [`bound`] and the node penalties `π` that achieved it.
/// Stops early, after at least one iteration, at `deadline`: the bound is
/// valid after any number of iterations, only weaker.
/// `budget` running out abandons it with [`Cancelled`].
pub(super) fn penalties(
    c: &CostMatrix,
    upper: f64,
    iterations: usize,
    deadline: Option<Instant>,
    budget: &Budget,
) -> Result<(f64, Vec<f64>), Cancelled> {
    let n = c.len();
    let mut pi = vec![0.0; n];
    let mut best_pi = pi.clone();
    let mut best = f64::NEG_INFINITY;
    let mut lambda = 2.0;
    let mut stale = 0;
    let mut dist = vec![0.0; n];
    let mut from = vec![0usize; n];
    let mut deg = vec![0i32; n];
    let mut outside: Vec<usize> = Vec::with_capacity(n);
    for it in 0..iterations {
        budget.check_every(it, n * n)?;
        if it > 0 && deadline.is_some_and(|d| Instant::now() > d) {
            break;
        }
        deg.iter_mut().for_each(|d| *d = 0);
        // Prim over cells 1..n with costs c_ij + π_i + π_j; `outside` shrinks
        // as cells join, so each step only scans the cells still outside,
        // once: the pass that lowers their distances also finds the nearest
        // (the first of equals, as a separate scan would).
        let mut total = 0.0;
        outside.clear();
        outside.extend(2..n);
        let mut best_k = 0;
        let mut best_d = f64::INFINITY;
        for (k, j) in (2..n).enumerate() {
            dist[j] = c.get(1, j) + pi[1] + pi[j];
            from[j] = 1;
            if dist[j] < best_d {
                (best_k, best_d) = (k, dist[j]);
            }
        }
        while !outside.is_empty() {
            let u = outside.swap_remove(best_k);
            total += dist[u];
            deg[u] += 1;
            deg[from[u]] += 1;
            let row = c.row(u);
            let pu = pi[u];
            (best_k, best_d) = (0, f64::INFINITY);
            for (k, &j) in outside.iter().enumerate() {
                let w = row[j] + pu + pi[j];
                if w < dist[j] {
                    dist[j] = w;
                    from[j] = u;
                }
                if dist[j] < best_d {
                    (best_k, best_d) = (k, dist[j]);
                }
            }
        }
        // The two cheapest edges at cell 0.
        let (mut a, mut wa, mut b, mut wb) = (0, f64::INFINITY, 0, f64::INFINITY);
        for j in 1..n {
            let w = c.get(0, j) + pi[0] + pi[j];
            if w < wa {
                (b, wb) = (a, wa);
                (a, wa) = (j, w);
            } else if w < wb {
                (b, wb) = (j, w);
            }
        }
        total += wa + wb;
        deg[0] = 2;
        deg[a] += 1;
        deg[b] += 1;
        let value = total - 2.0 * pi.iter().sum::<f64>();
        if best == f64::NEG_INFINITY || value > best + 1e-12 * best.abs() {
            best = value;
            best_pi.clone_from(&pi);
            stale = 0;
        } else {
            stale += 1;
            if stale >= 5 {
                lambda /= 2.0;
                stale = 0;
            }
        }
        let norm: f64 = deg.iter().map(|&d| f64::from((d - 2) * (d - 2))).sum();
        if norm == 0.0 {
            break; // the 1-tree is a tour: the bound is exact
        }
        let step = lambda * (upper - value).max(0.0) / norm;
        if step <= 1e-15 {
            break;
        }
        for (p, d) in pi.iter_mut().zip(&deg) {
            *p += step * f64::from(d - 2);
        }
    }
    Ok((best, best_pi))
}
