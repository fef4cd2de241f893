//! The Held–Karp (1-tree) lower bound on a closed tour.

use super::{Budget, Cancelled, CostMatrix, Instant};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Cells above which the penalties are tuned on the candidate graph: a
/// 1-tree of all pairs is O(n²) per iteration (hundreds of milliseconds
/// for forty iterations on 2000 cells), one of the candidate edges
/// O(n log n).
const SPARSE_MIN: usize = 200;

/// Held–Karp lower bound: the best Lagrangian 1-tree (a spanning tree of
/// cells 1..n plus the two cheapest edges at cell 0, with node penalties
/// tuned by subgradient ascent towards degree 2). `upper` is a known tour
/// length, used for the step size; `nbrs` are the local search's
/// candidate neighbours.
///
/// Beyond [`SPARSE_MIN`] cells the penalties are tuned on 1-trees of the
/// candidate edges (each cell's neighbours and the minimum spanning tree
/// of all pairs, so the graph is connected), which are only estimates; the
/// bound is then the 1-tree of all pairs under the best penalties found,
/// computed once: a lower bound whatever the penalties. Returns the bound
/// and the penalties of its 1-tree.
pub(super) fn bound(
    c: &CostMatrix,
    nbrs: &[Vec<usize>],
    upper: f64,
    iterations: usize,
    deadline: Option<Instant>,
    budget: &Budget,
) -> Result<(f64, Vec<f64>), Cancelled> {
    let n = c.len();
    if n <= SPARSE_MIN {
        return penalties(c, upper, iterations, deadline, budget);
    }
    let mut full = Full::new(n);
    let mut deg = vec![0i32; n];
    let zero = vec![0.0; n];
    let mut edges: Vec<(usize, usize)> = Vec::with_capacity(n * (nbrs.first().map_or(0, Vec::len) + 1));
    full.tree(c, &zero, &mut deg, Some(&mut edges), budget)?;
    edges.extend(nbrs.iter().enumerate().skip(1).flat_map(|(v, nb)| nb.iter().filter(|&&u| u != 0).map(move |&u| (v.min(u), v.max(u)))));
    edges.sort_unstable();
    edges.dedup();
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(a, b) in &edges {
        adj[a].push(b);
        adj[b].push(a);
    }
    let mut sparse = Sparse::new(n);
    let (_, pi) = ascend(n, upper, iterations, deadline, budget, |pi, deg| Ok(sparse.tree(c, &adj, pi, deg)))?;
    let value = full.tree(c, &pi, &mut deg, None, budget)? - 2.0 * pi.iter().sum::<f64>();
    Ok((value, pi))
}

/// The best 1-tree bound over all pairs and the node penalties `π` that
/// achieved it. Stops early, after at least one iteration, at `deadline`:
/// the bound is valid after any number of iterations, only weaker.
/// `budget` running out abandons it with [`Cancelled`].
pub(super) fn penalties(
    c: &CostMatrix,
    upper: f64,
    iterations: usize,
    deadline: Option<Instant>,
    budget: &Budget,
) -> Result<(f64, Vec<f64>), Cancelled> {
    let n = c.len();
    let mut full = Full::new(n);
    ascend(n, upper, iterations, deadline, budget, |pi, deg| full.tree(c, pi, deg, None, budget))
}

/// Subgradient ascent on the penalties: `tree` gives the 1-tree's cost
/// under `c + π` and fills its degrees. The best value (`cost − 2Σπ`) and
/// its penalties.
fn ascend(
    n: usize,
    upper: f64,
    iterations: usize,
    deadline: Option<Instant>,
    budget: &Budget,
    mut tree: impl FnMut(&[f64], &mut [i32]) -> Result<f64, Cancelled>,
) -> Result<(f64, Vec<f64>), Cancelled> {
    let mut pi = vec![0.0; n];
    let mut best_pi = pi.clone();
    let mut best = f64::NEG_INFINITY;
    let mut lambda = 2.0;
    let mut stale = 0;
    let mut deg = vec![0i32; n];
    for it in 0..iterations {
        budget.check_every(it, n * n)?;
        if it > 0 && deadline.is_some_and(|d| Instant::now() > d) {
            break;
        }
        let value = tree(&pi, &mut deg)? - 2.0 * pi.iter().sum::<f64>();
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

/// The two cheapest edges at cell 0 under `c + π` (all pairs: O(n)),
/// added to the degrees; their cost.
fn edges_at_zero(c: &CostMatrix, pi: &[f64], deg: &mut [i32]) -> f64 {
    let (mut a, mut wa, mut b, mut wb) = (0, f64::INFINITY, 0, f64::INFINITY);
    for j in 1..c.len() {
        let w = c.get(0, j) + pi[0] + pi[j];
        if w < wa {
            (b, wb) = (a, wa);
            (a, wa) = (j, w);
        } else if w < wb {
            (b, wb) = (j, w);
        }
    }
    deg[0] = 2;
    deg[a] += 1;
    deg[b] += 1;
    wa + wb
}

/// Prim's algorithm over all pairs, with its buffers.
struct Full {
    dist: Vec<f64>,
    from: Vec<usize>,
    outside: Vec<usize>,
}

impl Full {
    fn new(n: usize) -> Self {
        Full { dist: vec![0.0; n], from: vec![0; n], outside: Vec::with_capacity(n) }
    }

    /// The minimum 1-tree's cost under `c + π` over all pairs, its degrees
    /// in `deg`, and its tree edges (without cell 0's) in `edges` if asked.
    fn tree(
        &mut self,
        c: &CostMatrix,
        pi: &[f64],
        deg: &mut [i32],
        mut edges: Option<&mut Vec<(usize, usize)>>,
        budget: &Budget,
    ) -> Result<f64, Cancelled> {
        let n = c.len();
        let Full { dist, from, outside } = self;
        deg.iter_mut().for_each(|d| *d = 0);
        // Prim over cells 1..n; `outside` shrinks as cells join, so each
        // step only scans the cells still outside, once: the pass that
        // lowers their distances also finds the nearest (the first of
        // equals, as a separate scan would).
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
        let mut step = 0;
        while !outside.is_empty() {
            step += 1;
            budget.check_every(step, 4096)?;
            let u = outside.swap_remove(best_k);
            total += dist[u];
            deg[u] += 1;
            deg[from[u]] += 1;
            if let Some(e) = edges.as_deref_mut() {
                e.push((from[u].min(u), from[u].max(u)));
            }
            let pu = pi[u];
            (best_k, best_d) = (0, f64::INFINITY);
            for (k, &j) in outside.iter().enumerate() {
                let w = c.get(u, j) + pu + pi[j];
                if w < dist[j] {
                    dist[j] = w;
                    from[j] = u;
                }
                if dist[j] < best_d {
                    (best_k, best_d) = (k, dist[j]);
                }
            }
        }
        Ok(total + edges_at_zero(c, pi, deg))
    }
}

/// A penalised distance in Prim's heap, least first.
#[derive(PartialEq)]
struct Key(f64, usize);

impl Eq for Key {}

impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Key {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// Prim's algorithm over the candidate edges, with its buffers.
struct Sparse {
    dist: Vec<f64>,
    from: Vec<usize>,
    done: Vec<bool>,
    heap: BinaryHeap<Key>,
}

impl Sparse {
    fn new(n: usize) -> Self {
        Sparse { dist: vec![0.0; n], from: vec![0; n], done: vec![false; n], heap: BinaryHeap::with_capacity(n) }
    }

    /// The minimum 1-tree's cost under `c + π` on the edges `adj` (cell
    /// 0's two edges from all pairs), its degrees in `deg`.
    fn tree(&mut self, c: &CostMatrix, adj: &[Vec<usize>], pi: &[f64], deg: &mut [i32]) -> f64 {
        let Sparse { dist, from, done, heap } = self;
        deg.iter_mut().for_each(|d| *d = 0);
        dist.iter_mut().for_each(|d| *d = f64::INFINITY);
        done.iter_mut().for_each(|d| *d = false);
        heap.clear();
        let mut total = 0.0;
        dist[1] = 0.0;
        from[1] = 1;
        heap.push(Key(0.0, 1));
        while let Some(Key(d, u)) = heap.pop() {
            if done[u] || d > dist[u] {
                continue;
            }
            done[u] = true;
            if u != 1 {
                total += d;
                deg[u] += 1;
                deg[from[u]] += 1;
            }
            for &j in &adj[u] {
                if done[j] || j == 0 {
                    continue;
                }
                let w = c.get(u, j) + pi[u] + pi[j];
                if w < dist[j] {
                    dist[j] = w;
                    from[j] = u;
                    heap.push(Key(w, j));
                }
            }
        }
        total + edges_at_zero(c, pi, deg)
    }
}
