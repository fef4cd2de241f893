//! Exact tours by depth-first branch and bound (the exact range).

use super::{Budget, Cancelled, CostMatrix, one_tree, proves, tolerance};

/// Subgradient iterations of the root penalties.
const ROOT_ITERATIONS: usize = 100;

thread_local! {
    /// The spanning-tree memo's table, kept for the thread's next search.
    static MEMO: std::cell::Cell<Vec<f64>> = const { std::cell::Cell::new(Vec::new()) };
}

struct Bnb<'a> {
    /// The shifted costs, row-major, `n × n`.
    rows: &'a [f64],
    n: usize,
    full: u32,
    best: f64,
    tol: f64,
    best_order: Vec<usize>,
    path: Vec<usize>,
    nodes: usize,
    limit: usize,
    budget: &'a Budget,
    cancelled: bool,
    mst: Vec<f64>,
    known: Vec<u64>,
    neighbours: Vec<Vec<usize>>,
}

impl Bnb<'_> {
    #[inline]
    fn cost(&self, a: usize, b: usize) -> f64 {
        self.rows[a * self.n + b]
    }

    /// Minimum spanning tree weight of the cells in `set` (Prim), memoised.
    fn mst(&mut self, set: u32) -> f64 {
        let key = set as usize;
        if self.known[key / 64] & (1 << (key % 64)) != 0 {
            return self.mst[key];
        }
        let n = self.n;
        let mut members = [0usize; 32];
        let mut k = 0;
        for i in 0..n {
            if set & (1 << i) != 0 {
                members[k] = i;
                k += 1;
            }
        }
        let mut dist = [f64::INFINITY; 32];
        let mut left = k;
        let mut total = 0.0;
        // members[..left] are outside the tree; start from members[0].
        let mut u = members[0];
        left -= 1;
        members.swap(0, left);
        while left > 0 {
            let row = &self.rows[u * n..(u + 1) * n];
            let mut best_k = 0;
            for i in 0..left {
                let w = row[members[i]];
                if w < dist[i] {
                    dist[i] = w;
                }
                if dist[i] < dist[best_k] {
                    best_k = i;
                }
            }
            total += dist[best_k];
            u = members[best_k];
            left -= 1;
            members.swap(best_k, left);
            dist.swap(best_k, left);
        }
        self.mst[key] = total;
        self.known[key / 64] |= 1 << (key % 64);
        total
    }

    /// Lower bound on closing the tour from `v` through every cell of `set` back to 0.
    fn rest_bound(&mut self, v: usize, set: u32) -> f64 {
        let (mut out_v, mut back) = (f64::INFINITY, f64::INFINITY);
        let mut bits = set;
        while bits != 0 {
            let u = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            out_v = out_v.min(self.cost(v, u));
            back = back.min(self.cost(u, 0));
        }
        out_v + self.mst(set) + back
    }

    /// Returns false when the node budget ran out.
    fn dfs(&mut self, v: usize, visited: u32, cost: f64) -> bool {
        if visited == self.full {
            let total = cost + self.cost(v, 0);
            if total < self.best - self.tol {
                self.best = total;
                self.best_order.clone_from(&self.path);
            }
            return true;
        }
        self.nodes += 1;
        if self.nodes > self.limit {
            return false;
        }
        if self.nodes.is_multiple_of(1024) && self.budget.is_spent() {
            self.cancelled = true;
            return false;
        }
        let unvisited = self.full & !visited;
        if cost + self.rest_bound(v, unvisited) >= self.best - self.tol {
            return true;
        }
        for k in 0..self.neighbours[v].len() {
            let u = self.neighbours[v][k];
            if unvisited & (1 << u) == 0 {
                continue;
            }
            self.path.push(u);
            let ok = self.dfs(u, visited | (1 << u), cost + self.cost(v, u));
            self.path.pop();
            if !ok {
                return false;
            }
        }
        true
    }
}

/// Exact tour by branch and bound from the incumbent `order` of length
/// `len`; `None` when more than `limit` nodes would be needed. The
/// incumbent is returned without a search when the root's Held–Karp bound
/// already reaches its length.
///
/// The search runs on the costs `c_ij + π_i + π_j` with the Held–Karp
/// penalties `π` of the root: every tour's length shifts by the same
/// `2 Σ π`, so the optimum is the same tour, but the spanning-tree bounds
/// become much tighter.
pub(super) fn solve(c: &CostMatrix, order: &[usize], len: f64, limit: usize, budget: &Budget) -> Result<Option<Vec<usize>>, Cancelled> {
    // Subgradient steps are O(n²) each, search nodes are many: on the AHG
    // plans of `dataset::generate(1, 10)` (200 paper-sized ROIs), 100 steps
    // instead of 30 cut the nodes of the hardest 15-cell plan from 200 000
    // to 33 000 and the mean tour time by a third, the median unchanged.
    let (root, pi) = one_tree::penalties(c, len, ROOT_ITERATIONS, None, budget)?;
    // The search only takes a tour shorter than the incumbent by more than
    // the tolerance; when the root bound already rules that out, the incumbent is
    // the answer. On the load test's 200 plans this holds for 180 (the
    // 200 searches averaged 45 nodes).
    if proves(root, len) {
        return Ok(Some(order.to_vec()));
    }
    search(c, &pi, order, len, limit, budget)
}

/// The depth-first search of [`solve`] on the costs shifted by `pi`.
fn search(c: &CostMatrix, pi: &[f64], order: &[usize], len: f64, limit: usize, budget: &Budget) -> Result<Option<Vec<usize>>, Cancelled> {
    let n = c.len();
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            if i != j {
                v[i * n + j] = c.get(i, j) + pi[i] + pi[j];
            }
        }
    }
    let cost = |a: usize, b: usize| v[a * n + b];
    let shifted = len + 2.0 * pi.iter().sum::<f64>();
    let neighbours = (0..n)
        .map(|v| {
            let mut nb: Vec<usize> = (1..n).filter(|&u| u != v).collect();
            nb.sort_by(|&a, &b| cost(v, a).total_cmp(&cost(v, b)).then(a.cmp(&b)));
            nb
        })
        .collect();
    // The memo's values are read only where `known` says they were
    // written in this search, so the table is kept between searches on a
    // thread rather than zeroed for each: 512 KB at 16 cells, against the
    // 8 KB of `known`.
    let mut mst = MEMO.take();
    if mst.len() < 1 << n {
        mst.resize(1 << n, 0.0);
    }
    let mut b = Bnb {
        rows: &v,
        n,
        full: ((1u64 << n) - 1) as u32,
        best: shifted,
        tol: tolerance(len),
        best_order: order.to_vec(),
        path: vec![0],
        nodes: 0,
        limit,
        budget,
        cancelled: false,
        mst,
        known: vec![0; (1usize << n).div_ceil(64)],
        neighbours,
    };
    let finished = b.dfs(0, 1, 0.0);
    MEMO.set(std::mem::take(&mut b.mst));
    if b.cancelled {
        return Err(Cancelled);
    }
    Ok(finished.then_some(b.best_order))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::is_permutation;
    use crate::path::oracle::brute_force_tour;
    use crate::path::path_length;
    use crate::path::tour::tests::random_matrix;

    /// The search itself, with no root shortcut: from the identity order as
    /// incumbent, with and without the root penalties, it finds the optimum.
    #[test]
    fn the_search_finds_the_optimum_from_a_poor_incumbent() {
        for n in 4..=9 {
            for seed in 0..8 {
                let c = random_matrix(seed * 13 + n as u64, n, seed % 2 == 0);
                let start: Vec<usize> = (0..n).collect();
                let len = path_length(&c, &start, true);
                let (_, root_pi) = one_tree::penalties(&c, len, ROOT_ITERATIONS, None, &Budget::unlimited()).unwrap();
                for pi in [vec![0.0; n], root_pi] {
                    let order = search(&c, &pi, &start, len, usize::MAX, &Budget::unlimited()).unwrap().unwrap();
                    assert!(is_permutation(&order, n) && order[0] == 0);
                    let want = brute_force_tour(&c);
                    assert!((path_length(&c, &order, true) - want).abs() < 1e-12, "n {n} seed {seed}");
                }
            }
        }
    }
}
