//! Closed tours of minimum cost (paper Sec. 4.3, the symmetric TSP of Eq. 37).
//!
//! Up to [`TourOptions::exact_max`] cells the tour is exact: depth-first
//! branch and bound from a local-search incumbent, pruned by a bound on the
//! rest of the tour (cheapest edge out of the current cell + a minimum
//! spanning tree of the unvisited cells + cheapest edge back to the start),
//! with Held–Karp dynamic programming if the node budget runs out. Beyond
//! that, the local-search tour is returned with a Held–Karp (1-tree with
//! subgradient ascent) lower bound, so the gap is known.

use super::{CostMatrix, Path, PathKind, path_length};
use std::time::{Duration, Instant};

/// Limits of the tour solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TourOptions {
    /// Largest cell count solved exactly (at most 20).
    pub exact_max: usize,
    /// Branch-and-bound nodes before switching to Held–Karp.
    pub node_limit: usize,
    /// Perturbation rounds of the heuristic beyond `exact_max`.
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
pub fn tour(costs: &CostMatrix, opts: &TourOptions) -> Path {
    tour_from(costs, opts, None)
}

/// [`tour`] with an optional starting order for the heuristic (for example
/// the boustrophedon order, already a good tour on a grid); the better of it
/// and nearest neighbour after local search is kept.
pub fn tour_from(costs: &CostMatrix, opts: &TourOptions, seed: Option<&[usize]>) -> Path {
    let n = costs.len();
    let done = |order: Vec<usize>| {
        let length = path_length(costs, &order, true);
        Path { kind: PathKind::Tour, order, closed: true, length, optimal: true, lower_bound: Some(length) }
    };
    if n <= 3 {
        return done((0..n).collect());
    }
    // One wall-clock budget for the heuristic's kicks and the bound's
    // iterations: on thousands of cells each bound iteration is O(n²).
    let deadline = Instant::now() + opts.time_budget;
    let (order, len) = local_search_tour(costs, opts, n > opts.exact_max.min(20), seed, deadline);
    if n <= opts.exact_max.min(20) {
        let order = match branch_and_bound(costs, &order, len, opts.node_limit) {
            Some(o) => o,
            None => held_karp(costs).0,
        };
        return done(order);
    }
    let lb = one_tree_bound(costs, len, opts.bound_iterations, Some(deadline));
    let optimal = lb >= len * (1.0 - 1e-12);
    let lower_bound = Some(if optimal { len } else { lb });
    Path { kind: PathKind::Tour, order, closed: true, length: len, optimal, lower_bound }
}

// ---------------------------------------------------------------- heuristic

fn is_permutation(order: &[usize], n: usize) -> bool {
    let mut seen = vec![false; n];
    order.len() == n && order.iter().all(|&v| v < n && !std::mem::replace(&mut seen[v], true))
}

/// Candidate neighbours per cell for the local search.
const NEIGHBOURS: usize = 10;

/// A tour as an order and the position of each cell in it.
struct Tour {
    order: Vec<usize>,
    pos: Vec<usize>,
}

impl Tour {
    fn new(order: Vec<usize>) -> Self {
        let mut pos = vec![0; order.len()];
        for (i, &v) in order.iter().enumerate() {
            pos[v] = i;
        }
        Tour { order, pos }
    }
    fn n(&self) -> usize {
        self.order.len()
    }
    fn succ(&self, v: usize) -> usize {
        self.order[(self.pos[v] + 1) % self.n()]
    }
    fn pred(&self, v: usize) -> usize {
        self.order[(self.pos[v] + self.n() - 1) % self.n()]
    }
    /// Reverse the cyclic stretch of positions `i..=j`, or its complement
    /// when that is shorter (the same cyclic tour either way).
    fn reverse(&mut self, i: usize, j: usize) {
        let n = self.n();
        let len = (j + n - i) % n + 1;
        let (mut a, mut b, len) = if 2 * len > n { ((j + 1) % n, (i + n - 1) % n, n - len) } else { (i, j, len) };
        for _ in 0..len / 2 {
            self.order.swap(a, b);
            self.pos[self.order[a]] = a;
            self.pos[self.order[b]] = b;
            a = (a + 1) % n;
            b = (b + n - 1) % n;
        }
    }
    fn rebuild(&mut self, order: Vec<usize>) {
        *self = Tour::new(order);
    }
}

/// Nearest neighbour from cell 0, then 2-opt and Or-opt over candidate
/// neighbour lists to a local optimum; with `perturb`, double-bridge kicks
/// from a fixed-seed generator, each followed by local search, keeping
/// improvements.
fn local_search_tour(c: &CostMatrix, opts: &TourOptions, perturb: bool, seed: Option<&[usize]>, deadline: Instant) -> (Vec<usize>, f64) {
    let n = c.len();
    let k = NEIGHBOURS.min(n - 1);
    let nbrs: Vec<Vec<usize>> = (0..n)
        .map(|v| {
            let mut nb: Vec<usize> = (0..n).filter(|&u| u != v).collect();
            let by_cost = |a: &usize, b: &usize| c.get(v, *a).total_cmp(&c.get(v, *b)).then(a.cmp(b));
            if nb.len() > k {
                nb.select_nth_unstable_by(k, by_cost);
                nb.truncate(k);
            }
            nb.sort_by(by_cost);
            nb
        })
        .collect();
    let mut order = Vec::with_capacity(n);
    let mut used = vec![false; n];
    let mut cur = 0;
    used[0] = true;
    order.push(0);
    for _ in 1..n {
        let row = c.row(cur);
        let next = (0..n).filter(|&j| !used[j]).min_by(|&a, &b| row[a].total_cmp(&row[b]).then(a.cmp(&b))).expect("unvisited cell");
        used[next] = true;
        order.push(next);
        cur = next;
    }
    let mut t = Tour::new(order);
    improve(c, &nbrs, &mut t);
    let mut best_len = path_length(c, &t.order, true);
    if let Some(seed) = seed.filter(|s| is_permutation(s, n)) {
        let mut st = Tour::new(seed.to_vec());
        improve(c, &nbrs, &mut st);
        let len = path_length(c, &st.order, true);
        if len < best_len {
            best_len = len;
            t = st;
        }
    }
    if perturb && n >= 8 {
        let mut rng = 0x9E37_79B9_7F4A_7C15_u64;
        let mut rand = |m: usize| {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng % m as u64) as usize
        };
        for _ in 0..opts.kicks {
            if Instant::now() > deadline {
                break;
            }
            // A local double bridge: three cuts within a short window, so the
            // kick perturbs one neighbourhood that local search can repair.
            let w = (n / 3).clamp(2, 25);
            let c0 = 1 + rand(n - 2 * w);
            let c1 = c0 + 1 + rand(w);
            let c2 = c1 + 1 + rand(w);
            let cut = [c0, c1, c2.min(n - 1)];
            if cut[1] >= cut[2] {
                continue;
            }
            let o = &t.order;
            let mut cand = Vec::with_capacity(n);
            cand.extend_from_slice(&o[..cut[0]]);
            cand.extend_from_slice(&o[cut[1]..cut[2]]);
            cand.extend_from_slice(&o[cut[0]..cut[1]]);
            cand.extend_from_slice(&o[cut[2]..]);
            let touched = [o[cut[0] - 1], o[cut[0]], o[cut[1] - 1], o[cut[1]], o[cut[2] - 1], o[cut[2] % n]];
            let mut ct = Tour::new(cand);
            improve_from(c, &nbrs, &mut ct, &touched);
            let len = path_length(c, &ct.order, true);
            if len < best_len - 1e-12 * best_len {
                best_len = len;
                t = ct;
            }
        }
    }
    let mut order = t.order;
    let p0 = order.iter().position(|&v| v == 0).unwrap_or(0);
    order.rotate_left(p0);
    (order, best_len)
}

/// 2-opt and Or-opt (segments of 1–3 cells, either orientation) over the
/// candidate lists `nbrs` until neither finds an improvement. Cells whose
/// neighbourhood has not changed are not looked at again ("don't-look
/// bits"), so after a kick only the few cells it touched are re-examined.
fn improve(c: &CostMatrix, nbrs: &[Vec<usize>], t: &mut Tour) {
    let all: Vec<usize> = t.order.clone();
    improve_from(c, nbrs, t, &all);
}

fn improve_from(c: &CostMatrix, nbrs: &[Vec<usize>], t: &mut Tour, start: &[usize]) {
    let n = t.n();
    if n < 5 {
        return;
    }
    let mut queue: std::collections::VecDeque<usize> = start.iter().copied().collect();
    let mut queued = vec![false; n];
    for &v in start {
        queued[v] = true;
    }
    let mut touched = Vec::with_capacity(8);
    while let Some(a) = queue.pop_front() {
        queued[a] = false;
        touched.clear();
        if two_opt_at(c, nbrs, t, a, &mut touched) || or_opt_at(c, nbrs, t, a, &mut touched) {
            touched.push(a);
            for &v in &touched {
                if !queued[v] {
                    queued[v] = true;
                    queue.push_back(v);
                }
            }
        }
    }
}

/// One improving 2-opt move with a new edge `(a, x)`, `x` among `a`'s
/// neighbours: on the successor side the other new edge is
/// `(succ a, succ x)`, on the predecessor side `(pred a, pred x)`.
fn two_opt_at(c: &CostMatrix, nbrs: &[Vec<usize>], t: &mut Tour, a: usize, touched: &mut Vec<usize>) -> bool {
    let eps = 1e-12;
    for forward in [true, false] {
        let b = if forward { t.succ(a) } else { t.pred(a) };
        for &x in &nbrs[a] {
            let gain_edge = c.get(a, b) - c.get(a, x);
            if gain_edge <= eps {
                break;
            }
            let d = if forward { t.succ(x) } else { t.pred(x) };
            if x != b && d != a && gain_edge + c.get(x, d) - c.get(b, d) > eps {
                let (i, j) = if forward { (t.pos[b], t.pos[x]) } else { (t.pos[x], t.pos[b]) };
                t.reverse(i, j);
                touched.extend([b, x, d]);
                return true;
            }
        }
    }
    false
}

/// One improving Or-opt move of a segment of 1–3 cells starting at `a`,
/// reinserted next to a neighbour of one of its ends, either way round.
fn or_opt_at(c: &CostMatrix, nbrs: &[Vec<usize>], t: &mut Tour, a: usize, touched: &mut Vec<usize>) -> bool {
    let n = t.n();
    let eps = 1e-12;
    let i = t.pos[a];
    for len in 1..=3usize {
        if n < len + 3 {
            break;
        }
        let seg: [usize; 3] = std::array::from_fn(|k| t.order[(i + k.min(len - 1)) % n]);
        let (s0, s1) = (seg[0], seg[len - 1]);
        let p = t.order[(i + n - 1) % n];
        let q = t.order[(i + len) % n];
        let removed = c.get(p, s0) + c.get(s1, q) - c.get(p, q);
        if removed <= eps {
            continue;
        }
        let in_seg = |v: usize| (t.pos[v] + n - i) % n < len;
        let mut best: Option<(f64, usize, bool, usize)> = None;
        for &end in &[s0, s1] {
            let other = if end == s0 { s1 } else { s0 };
            for &x in &nbrs[end] {
                if in_seg(x) {
                    continue;
                }
                for y in [t.succ(x), t.pred(x)] {
                    if in_seg(y) {
                        continue;
                    }
                    // Insert between x and y with `end` next to x.
                    let add = c.get(x, end) + c.get(other, y) - c.get(x, y);
                    if add - removed < -eps && best.is_none_or(|(b, ..)| add < b) {
                        // Write the insertion point as the ordered edge (left, succ left).
                        let (left, first) = if y == t.succ(x) { (x, end) } else { (y, other) };
                        best = Some((add, left, first == s1 && len > 1, if y == t.succ(x) { y } else { x }));
                    }
                }
            }
        }
        if let Some((_, left, reversed, right)) = best {
            let mut segv: Vec<usize> = seg[..len].to_vec();
            if reversed {
                segv.reverse();
            }
            let mut order = Vec::with_capacity(n);
            for k in 0..n - len {
                let v = t.order[(i + len + k) % n];
                order.push(v);
                if v == left {
                    order.extend_from_slice(&segv);
                }
            }
            t.rebuild(order);
            touched.extend([p, q, s0, s1, left, right]);
            return true;
        }
    }
    false
}

// ---------------------------------------------------------- branch & bound

struct Bnb<'a> {
    c: &'a CostMatrix,
    full: u32,
    best: f64,
    tol: f64,
    best_order: Vec<usize>,
    path: Vec<usize>,
    nodes: usize,
    limit: usize,
    mst: Vec<f64>,
    known: Vec<u64>,
    neighbours: Vec<Vec<usize>>,
}

impl Bnb<'_> {
    /// Minimum spanning tree weight of the cells in `set` (Prim), memoised.
    fn mst(&mut self, set: u32) -> f64 {
        let key = set as usize;
        if self.known[key / 64] & (1 << (key % 64)) != 0 {
            return self.mst[key];
        }
        let n = self.c.len();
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
            let row = self.c.row(u);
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
            out_v = out_v.min(self.c.get(v, u));
            back = back.min(self.c.get(u, 0));
        }
        out_v + self.mst(set) + back
    }

    /// Returns false when the node budget ran out.
    fn dfs(&mut self, v: usize, visited: u32, cost: f64) -> bool {
        if visited == self.full {
            let total = cost + self.c.get(v, 0);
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
            let ok = self.dfs(u, visited | (1 << u), cost + self.c.get(v, u));
            self.path.pop();
            if !ok {
                return false;
            }
        }
        true
    }
}

/// Exact tour by branch and bound from the incumbent `order` of length
/// `len`; `None` when more than `limit` nodes would be needed.
///
/// The search runs on the costs `c_ij + π_i + π_j` with the Held–Karp
/// penalties `π` of the root: every tour's length shifts by the same
/// `2 Σ π`, so the optimum is the same tour, but the spanning-tree bounds
/// become much tighter.
fn branch_and_bound(c: &CostMatrix, order: &[usize], len: f64, limit: usize) -> Option<Vec<usize>> {
    let n = c.len();
    let (_, pi) = one_tree_penalties(c, len, 30, None);
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            if i != j {
                v[i * n + j] = c.get(i, j) + pi[i] + pi[j];
            }
        }
    }
    let ct = CostMatrix::from_values(n, v);
    let shifted = len + 2.0 * pi.iter().sum::<f64>();
    let neighbours = (0..n)
        .map(|v| {
            let mut nb: Vec<usize> = (1..n).filter(|&u| u != v).collect();
            nb.sort_by(|&a, &b| ct.get(v, a).total_cmp(&ct.get(v, b)).then(a.cmp(&b)));
            nb
        })
        .collect();
    let mut b = Bnb {
        c: &ct,
        full: ((1u64 << n) - 1) as u32,
        best: shifted,
        tol: 1e-12 * len.abs().max(f64::MIN_POSITIVE),
        best_order: order.to_vec(),
        path: vec![0],
        nodes: 0,
        limit,
        mst: vec![0.0; 1 << n],
        known: vec![0; (1usize << n).div_ceil(64)],
        neighbours,
    };
    b.dfs(0, 1, 0.0).then_some(b.best_order)
}

/// Exact tour by Held–Karp dynamic programming, `O(n² 2ⁿ)`: the reference
/// for tests and the fallback of branch and bound. Returns the order
/// (starting at 0) and its length.
///
/// # Panics
/// If the matrix has more than 20 cells.
pub fn held_karp(c: &CostMatrix) -> (Vec<usize>, f64) {
    let n = c.len();
    assert!(n <= 20, "Held–Karp is for small instances");
    if n <= 3 {
        let order: Vec<usize> = (0..n).collect();
        let len = path_length(c, &order, true);
        return (order, len);
    }
    // Subsets of cells 1..n as bit masks over m = n − 1 bits; dp[mask][j]
    // is the cheapest path from 0 through `mask` ending at cell j + 1.
    let m = n - 1;
    let size = 1usize << m;
    let mut dp = vec![f64::INFINITY; size * m];
    let mut parent = vec![u8::MAX; size * m];
    for j in 0..m {
        dp[(1 << j) * m + j] = c.get(0, j + 1);
    }
    for mask in 1..size {
        for j in 0..m {
            if mask & (1 << j) == 0 {
                continue;
            }
            let cur = dp[mask * m + j];
            if !cur.is_finite() {
                continue;
            }
            let row = c.row(j + 1);
            for k in 0..m {
                if mask & (1 << k) != 0 {
                    continue;
                }
                let next = mask | (1 << k);
                let v = cur + row[k + 1];
                if v < dp[next * m + k] {
                    dp[next * m + k] = v;
                    parent[next * m + k] = j as u8;
                }
            }
        }
    }
    let all = size - 1;
    let (mut last, mut best) = (0, f64::INFINITY);
    for j in 0..m {
        let v = dp[all * m + j] + c.get(j + 1, 0);
        if v < best {
            (last, best) = (j, v);
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut mask = all;
    let mut j = last;
    loop {
        order.push(j + 1);
        let p = parent[mask * m + j];
        mask &= !(1 << j);
        if p == u8::MAX {
            break;
        }
        j = p as usize;
    }
    order.push(0);
    order.reverse();
    (order, best)
}

// -------------------------------------------------------------- lower bound

/// Held–Karp lower bound: the best Lagrangian 1-tree (a spanning tree of
/// cells 1..n plus the two cheapest edges at cell 0, with node penalties
/// tuned by subgradient ascent towards degree 2). `upper` is a known tour
/// length, used for the step size.
fn one_tree_bound(c: &CostMatrix, upper: f64, iterations: usize, deadline: Option<Instant>) -> f64 {
    one_tree_penalties(c, upper, iterations, deadline).0
}

/// [`one_tree_bound`] and the node penalties `π` that achieved it.
/// Stops early, after at least one iteration, at `deadline`: the bound is
/// valid after any number of iterations, only weaker.
fn one_tree_penalties(c: &CostMatrix, upper: f64, iterations: usize, deadline: Option<Instant>) -> (f64, Vec<f64>) {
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
        if it > 0 && deadline.is_some_and(|d| Instant::now() > d) {
            break;
        }
        deg.iter_mut().for_each(|d| *d = 0);
        // Prim over cells 1..n with costs c_ij + π_i + π_j; `outside` shrinks
        // as cells join, so each step only scans the cells still outside.
        let mut total = 0.0;
        outside.clear();
        outside.extend(2..n);
        for j in 2..n {
            dist[j] = c.get(1, j) + pi[1] + pi[j];
            from[j] = 1;
        }
        while !outside.is_empty() {
            let mut best_k = 0;
            for k in 1..outside.len() {
                if dist[outside[k]] < dist[outside[best_k]] {
                    best_k = k;
                }
            }
            let u = outside.swap_remove(best_k);
            total += dist[u];
            deg[u] += 1;
            deg[from[u]] += 1;
            let row = c.row(u);
            let pu = pi[u];
            for &j in &outside {
                let w = row[j] + pu + pi[j];
                if w < dist[j] {
                    dist[j] = w;
                    from[j] = u;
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
    (best, best_pi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_matrix(seed: u64, n: usize, grid: bool) -> CostMatrix {
        let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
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

    fn brute_force(c: &CostMatrix) -> f64 {
        fn go(c: &CostMatrix, path: &mut Vec<usize>, used: &mut [bool], cost: f64, best: &mut f64) {
            let n = c.len();
            if path.len() == n {
                *best = best.min(cost + c.get(*path.last().unwrap(), 0));
                return;
            }
            for u in 1..n {
                if !used[u] {
                    used[u] = true;
                    let last = *path.last().unwrap();
                    path.push(u);
                    go(c, path, used, cost + c.get(last, u), best);
                    path.pop();
                    used[u] = false;
                }
            }
        }
        let mut best = f64::INFINITY;
        let mut used = vec![false; c.len()];
        used[0] = true;
        go(c, &mut vec![0], &mut used, 0.0, &mut best);
        best
    }

    fn is_permutation(order: &[usize], n: usize) -> bool {
        let mut o = order.to_vec();
        o.sort_unstable();
        o == (0..n).collect::<Vec<_>>()
    }

    #[test]
    fn exact_tour_equals_brute_force() {
        for n in 0..=9 {
            for seed in 0..12 {
                let c = random_matrix(seed * 31 + n as u64, n, seed % 2 == 0);
                let p = tour(&c, &TourOptions::default());
                assert!(is_permutation(&p.order, n));
                assert!(p.optimal && p.closed);
                let want = if n <= 1 { 0.0 } else { brute_force(&c) };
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
                let p = tour(&c, &TourOptions::default());
                let (hk_order, hk) = held_karp(&c);
                assert!(is_permutation(&hk_order, n));
                assert!((path_length(&c, &hk_order, true) - hk).abs() < 1e-12);
                assert!((p.length - hk).abs() < 1e-12, "n {n} seed {seed}: {} vs {hk}", p.length);
                // With no node budget at all, Held–Karp answers.
                let fallback = tour(&c, &TourOptions { node_limit: 0, ..TourOptions::default() });
                assert!((fallback.length - hk).abs() < 1e-12 && fallback.optimal);
            }
        }
    }

    #[test]
    fn heuristic_is_a_tour_with_a_valid_bound_and_deterministic() {
        for (n, seed) in [(40, 1u64), (60, 2), (25, 3)] {
            let c = random_matrix(seed, n, seed == 2);
            let p = tour(&c, &TourOptions::default());
            assert!(is_permutation(&p.order, n) && p.order[0] == 0);
            assert!(!p.optimal || p.lower_bound == Some(p.length));
            let lb = p.lower_bound.unwrap();
            assert!(lb <= p.length + 1e-12 && lb > 0.5 * p.length, "bound {lb} vs {}", p.length);
            assert_eq!(tour(&c, &TourOptions::default()), p);
        }
        // The bound never exceeds the optimum (checked where it is known).
        for seed in 0..10 {
            let c = random_matrix(seed + 100, 11, seed % 2 == 0);
            let lb = one_tree_bound(&c, held_karp(&c).1 * 1.05, 60, None);
            assert!(lb <= held_karp(&c).1 + 1e-12);
        }
    }
}
