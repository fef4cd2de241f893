//! The tour heuristic: nearest neighbour, 2-opt and Or-opt over candidate
//! neighbour lists, then local double-bridge kicks (used beyond the exact
//! range, and as the incumbent of branch and bound).

use super::{Budget, Cancelled, CostMatrix, Instant, TourOptions, path_length, tolerance};
use crate::geometry::Orientation;
use crate::path::{PathMetric, is_permutation};

/// Candidate neighbours per cell for the local search.
pub(super) const NEIGHBOURS: usize = 10;

/// `i` taken modulo `n`, for `i < 2n`: the moves' position arithmetic
/// without a division (with `%`, the divisions were the exact tour's
/// largest single cost on paper-sized plans).
fn wrap(i: usize, n: usize) -> usize {
    debug_assert!(i < 2 * n);
    if i >= n { i - n } else { i }
}

/// A tour as an order and the position of each cell in it, with a spare
/// order to build the next one in (a kick and an Or-opt move each write a
/// whole new order: hundreds of times per heuristic tour).
struct Tour {
    order: Vec<usize>,
    pos: Vec<usize>,
    spare: Vec<usize>,
}

impl Tour {
    fn new(order: Vec<usize>) -> Self {
        let mut t = Tour { pos: vec![0; order.len()], spare: Vec::with_capacity(order.len()), order };
        t.index();
        t
    }
    /// The positions, anew from the order.
    fn index(&mut self) {
        for (i, &v) in self.order.iter().enumerate() {
            self.pos[v] = i;
        }
    }
    /// The spare order becomes the tour.
    fn take_spare(&mut self) {
        std::mem::swap(&mut self.order, &mut self.spare);
        self.index();
    }
    fn n(&self) -> usize {
        self.order.len()
    }
    fn succ(&self, v: usize) -> usize {
        self.order[wrap(self.pos[v] + 1, self.n())]
    }
    fn pred(&self, v: usize) -> usize {
        self.order[wrap(self.pos[v] + self.n() - 1, self.n())]
    }
    /// Move the cells at positions `i..i + seg.len()` to just after cell
    /// `left` (not among them), in the order `seg` gives them. The cells
    /// between the segment and `left` shift the other way: on whichever
    /// side of the cycle is shorter, the same cyclic tour either way.
    fn move_segment(&mut self, i: usize, seg: &[usize], left: usize) {
        let (n, len) = (self.n(), seg.len());
        let l = self.pos[left];
        // Cells from just after the segment to `left`, and from just after
        // `left` to just before the segment.
        let forward = (l + n - (i + len) % n) % n + 1;
        let backward = n - len - forward;
        self.spare.clear();
        let from = if forward <= backward {
            self.spare.extend((0..forward).map(|k| self.order[(i + len + k) % n]));
            self.spare.extend_from_slice(seg);
            i
        } else {
            self.spare.extend_from_slice(seg);
            self.spare.extend((0..backward).map(|k| self.order[(l + 1 + k) % n]));
            (l + 1) % n
        };
        for (k, &v) in self.spare.iter().enumerate() {
            let at = (from + k) % n;
            self.order[at] = v;
            self.pos[v] = at;
        }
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
            a = wrap(a + 1, n);
            b = wrap(b + n - 1, n);
        }
    }
}

/// Every cell's [`NEIGHBOURS`] cheapest other cells, cheapest first (ties
/// by index). From cells' orientations beyond [`GRID_MIN`] cells, by a
/// search on a grid of pitch and roll that stops when no cell outside
/// the rings searched can be cheaper (the metric grows with each axis'
/// turn): the same lists as comparing every pair, in near-linear time.
pub(super) fn neighbours(c: &CostMatrix, budget: &Budget) -> Result<Vec<Vec<usize>>, Cancelled> {
    let n = c.len();
    let k = NEIGHBOURS.min(n.saturating_sub(1));
    if let Some((at, metric)) = c.points().filter(|_| n > GRID_MIN) {
        return grid_neighbours(at, metric, k, budget);
    }
    (0..n)
        .map(|v| {
            budget.check_every(v, n)?;
            let mut nb: Vec<usize> = (0..n).filter(|&u| u != v).collect();
            let by_cost = |a: &usize, b: &usize| c.get(v, *a).total_cmp(&c.get(v, *b)).then(a.cmp(b));
            if nb.len() > k {
                nb.select_nth_unstable_by(k, by_cost);
                nb.truncate(k);
            }
            nb.sort_by(by_cost);
            Ok(nb)
        })
        .collect()
}

/// Cells above which [`neighbours`] searches a grid.
pub(super) const GRID_MIN: usize = 64;

fn grid_neighbours(at: &[Orientation], metric: &dyn PathMetric, k: usize, budget: &Budget) -> Result<Vec<Vec<usize>>, Cancelled> {
    let n = at.len();
    let xy = |o: &Orientation| [o.pitch, o.roll];
    let (lo, hi) = at.iter().fold(([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]), |(lo, hi), o| {
        let p = xy(o);
        ([lo[0].min(p[0]), lo[1].min(p[1])], [hi[0].max(p[0]), hi[1].max(p[1])])
    });
    let ext = [hi[0] - lo[0], hi[1] - lo[1]];
    // About two cells per square tile.
    let tiles = (n / 2).max(1) as f64;
    let side = if ext[0] > 0.0 && ext[1] > 0.0 { (ext[0] * ext[1] / tiles).sqrt() } else { ext[0].max(ext[1]) / tiles };
    if !(side.is_finite() && side > 0.0) {
        // Every cell at one orientation: any k others are the nearest.
        return Ok((0..n).map(|v| (0..n).filter(|&u| u != v).take(k).collect()).collect());
    }
    let dims = [0, 1].map(|a| ((ext[a] / side).floor() as usize + 1).min(n));
    let tile_of = |p: [f64; 2]| [0, 1].map(|a| (((p[a] - lo[a]) / side).floor().max(0.0) as usize).min(dims[a] - 1));
    // The cells by tile (a counting sort), each tile's run in `items`.
    let mut start = vec![0usize; dims[0] * dims[1] + 1];
    let tile: Vec<usize> = at.iter().map(|o| tile_of(xy(o))).map(|t| t[0] * dims[1] + t[1]).collect();
    for &t in &tile {
        start[t + 1] += 1;
    }
    for t in 0..dims[0] * dims[1] {
        start[t + 1] += start[t];
    }
    let mut fill = start.clone();
    let mut items = vec![0usize; n];
    for (v, &t) in tile.iter().enumerate() {
        items[fill[t]] = v;
        fill[t] += 1;
    }
    let mut best: Vec<(f64, usize)> = Vec::with_capacity(k + 1);
    let mut out = Vec::with_capacity(n);
    for v in 0..n {
        budget.check_every(v, n)?;
        let (o, p) = (at[v], xy(&at[v]));
        let home = tile_of(p);
        best.clear();
        let offer = |u: usize, best: &mut Vec<(f64, usize)>| {
            if u == v {
                return;
            }
            let cand = (metric.cost(o, at[u]), u);
            let worse = |a: &(f64, usize), b: &(f64, usize)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
            if best.len() == k && best.last().is_none_or(|last| worse(&cand, last).is_ge()) {
                return;
            }
            let at = best.partition_point(|b| worse(b, &cand).is_lt());
            best.insert(at, cand);
            best.truncate(k);
        };
        for r in 0.. {
            // The ring of tiles at Chebyshev distance r from the home tile.
            let span = |a: usize| (home[a].saturating_sub(r), (home[a] + r).min(dims[a] - 1));
            let ((x0, x1), (y0, y1)) = (span(0), span(1));
            for x in x0..=x1 {
                for y in y0..=y1 {
                    if x.abs_diff(home[0]) != r && y.abs_diff(home[1]) != r {
                        continue;
                    }
                    let t = x * dims[1] + y;
                    for &u in &items[start[t]..start[t + 1]] {
                        offer(u, &mut best);
                    }
                }
            }
            // Any cell not yet seen lies beyond the searched box along
            // one axis at least: it costs at least the cheaper of the two
            // turns to the box's nearer sides (less a hair for rounding).
            let reach = |a: usize, lo_t: usize, hi_t: usize| {
                let below = if lo_t == 0 { f64::INFINITY } else { p[a] - (lo[a] + lo_t as f64 * side) };
                let above = if hi_t == dims[a] - 1 { f64::INFINITY } else { lo[a] + (hi_t + 1) as f64 * side - p[a] };
                (below.min(above) - 1e-9 * side).max(0.0)
            };
            let (dp, dr) = (reach(0, x0, x1), reach(1, y0, y1));
            if dp == f64::INFINITY && dr == f64::INFINITY {
                break;
            }
            let turn = |d: [f64; 2]| {
                if d[0] == f64::INFINITY || d[1] == f64::INFINITY {
                    f64::INFINITY
                } else {
                    metric.cost(o, Orientation { pitch: o.pitch + d[0], roll: o.roll + d[1] })
                }
            };
            let bound = turn([dp, 0.0]).min(turn([0.0, dr]));
            if best.len() == k && best.last().is_some_and(|b| bound > b.0) {
                break;
            }
        }
        out.push(best.iter().map(|b| b.1).collect());
    }
    Ok(out)
}

/// Nearest neighbour from cell 0: each step to the cheapest cell not yet
/// visited (ties by index): the first unvisited of the current cell's
/// [`neighbours`] when there is one (they are its cheapest), else the
/// cheapest of all the unvisited.
fn nearest_neighbour(c: &CostMatrix, nbrs: &[Vec<usize>], budget: &Budget) -> Result<Vec<usize>, Cancelled> {
    let n = c.len();
    let mut order = Vec::with_capacity(n);
    if n == 0 {
        return Ok(order);
    }
    let mut used = vec![false; n];
    if n <= GRID_MIN {
        // Few cells: a scan of them all is cheaper than keeping lists.
        let mut cur = 0;
        used[0] = true;
        order.push(0);
        for _ in 1..n {
            let cheapest = (0..n).filter(|&j| !used[j]).min_by(|&a, &b| c.get(cur, a).total_cmp(&c.get(cur, b)).then(a.cmp(&b)));
            let Some(next) = cheapest else { break };
            used[next] = true;
            order.push(next);
            cur = next;
        }
        return Ok(order);
    }
    // The unvisited cells, and each one's place among them.
    let mut unvisited: Vec<usize> = (1..n).collect();
    let mut place = vec![0; n];
    for (i, &v) in unvisited.iter().enumerate() {
        place[v] = i;
    }
    used[0] = true;
    order.push(0);
    let mut cur = 0;
    for step in 1..n {
        budget.check_every(step, n)?;
        let listed = nbrs[cur].iter().copied().find(|&u| !used[u]);
        let cheapest = || unvisited.iter().copied().min_by(|&a, &b| c.get(cur, a).total_cmp(&c.get(cur, b)).then(a.cmp(&b)));
        let Some(next) = listed.or_else(cheapest) else { break };
        used[next] = true;
        order.push(next);
        let at = place[next];
        unvisited.swap_remove(at);
        if let Some(&moved) = unvisited.get(at) {
            place[moved] = at;
        }
        cur = next;
    }
    Ok(order)
}

/// Cells per round of `kicks` (see [`TourOptions::kicks`]).
pub(super) const KICK_CELLS: usize = 100;

/// The kicks for `n` cells: `per_hundred` for each [`KICK_CELLS`] cells or
/// part of them, so that a big tour gets as many kicks per cell as a small
/// one (each kick perturbs a window of at most 75 positions); the
/// heuristic's time budget still ends them.
fn kicks(per_hundred: usize, n: usize) -> usize {
    per_hundred.saturating_mul(n.div_ceil(KICK_CELLS).max(1))
}

/// Nearest neighbour from cell 0, then 2-opt and Or-opt over candidate
/// neighbour lists to a local optimum; with `perturb`, double-bridge kicks
/// from a fixed-seed generator, each followed by local search, keeping
/// improvements.
pub(super) fn tour(
    c: &CostMatrix,
    nbrs: &[Vec<usize>],
    opts: &TourOptions,
    perturb: bool,
    seed: Option<&[usize]>,
    deadline: Instant,
    budget: &Budget,
) -> Result<(Vec<usize>, f64), Cancelled> {
    let n = c.len();
    let order = nearest_neighbour(c, nbrs, budget)?;
    let seed = seed.filter(|s| is_permutation(s, n));
    // Without kicks (the exact range, where branch and bound only needs a
    // good incumbent) one local search from the shorter start is enough.
    let order = match seed {
        Some(s) if !perturb && path_length(c, s, true) < path_length(c, &order, true) => s.to_vec(),
        _ => order,
    };
    let mut scratch = Scratch::new(n);
    let mut t = Tour::new(order);
    improve(c, nbrs, &mut t, &mut scratch, budget)?;
    let mut best_len = path_length(c, &t.order, true);
    if let Some(seed) = seed.filter(|_| perturb) {
        let mut st = Tour::new(seed.to_vec());
        improve(c, nbrs, &mut st, &mut scratch, budget)?;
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
        // The kicked tour, in one buffer for all the kicks.
        let mut ct = Tour::new(t.order.clone());
        for _ in 0..kicks(opts.kicks, n) {
            budget.check()?;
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
            let cand = &mut ct.spare;
            cand.clear();
            cand.extend_from_slice(&o[..cut[0]]);
            cand.extend_from_slice(&o[cut[1]..cut[2]]);
            cand.extend_from_slice(&o[cut[0]..cut[1]]);
            cand.extend_from_slice(&o[cut[2]..]);
            let touched = [o[cut[0] - 1], o[cut[0]], o[cut[1] - 1], o[cut[1]], o[cut[2] - 1], o[cut[2] % n]];
            ct.take_spare();
            // Only the kicks' searches prune (see `or_opt_at`).
            improve_from(c, nbrs, &mut ct, &touched, true, &mut scratch, budget)?;
            let len = path_length(c, &ct.order, true);
            if len < best_len - tolerance(best_len) {
                best_len = len;
                std::mem::swap(&mut t, &mut ct);
            }
        }
    }
    let mut order = t.order;
    let p0 = order.iter().position(|&v| v == 0).unwrap_or(0);
    order.rotate_left(p0);
    Ok((order, best_len))
}

/// 2-opt and Or-opt (segments of 1–3 cells, either orientation) over the
/// candidate lists `nbrs` until neither finds an improvement. Cells whose
/// neighbourhood has not changed are not looked at again ("don't-look
/// bits"), so after a kick only the few cells it touched are re-examined.
fn improve(c: &CostMatrix, nbrs: &[Vec<usize>], t: &mut Tour, scratch: &mut Scratch, budget: &Budget) -> Result<(), Cancelled> {
    let all: Vec<usize> = t.order.clone();
    improve_from(c, nbrs, t, &all, false, scratch, budget)
}

/// The local search's work lists, kept between its calls (every kick is
/// one): the cells to look at, which of them are listed, and the cells
/// a move touched.
struct Scratch {
    queue: std::collections::VecDeque<usize>,
    /// All false between calls.
    queued: Vec<bool>,
    touched: Vec<usize>,
}

impl Scratch {
    fn new(n: usize) -> Self {
        Scratch { queue: std::collections::VecDeque::with_capacity(n), queued: vec![false; n], touched: Vec::with_capacity(8) }
    }
}

fn improve_from(
    c: &CostMatrix,
    nbrs: &[Vec<usize>],
    t: &mut Tour,
    start: &[usize],
    prune: bool,
    scratch: &mut Scratch,
    budget: &Budget,
) -> Result<(), Cancelled> {
    let n = t.n();
    if n < 5 {
        return Ok(());
    }
    let Scratch { queue, queued, touched } = scratch;
    queue.clear();
    queue.extend(start.iter().copied());
    for &v in start {
        queued[v] = true;
    }
    let mut moves = 0u32;
    while let Some(a) = queue.pop_front() {
        moves = moves.wrapping_add(1);
        if moves.is_multiple_of(256) {
            budget.check()?;
        }
        queued[a] = false;
        touched.clear();
        if two_opt_at(c, nbrs, t, a, touched) || or_opt_at(c, nbrs, t, a, touched, prune) {
            touched.push(a);
            for &v in touched.iter() {
                if !queued[v] {
                    queued[v] = true;
                    queue.push_back(v);
                }
            }
        }
    }
    Ok(())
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
/// With `prune`, a neighbour is tried only while the edge it would make
/// with the end is shorter than what taking the segment out saves (the
/// gain criterion, like 2-opt's break); the lists are sorted, so every
/// later neighbour's edge is longer still. That misses moves whose other
/// two edges make up for a longer first one, so only the kicks prune:
/// the first descent, and so branch and bound's incumbent, tries every
/// insertion.
fn or_opt_at(c: &CostMatrix, nbrs: &[Vec<usize>], t: &mut Tour, a: usize, touched: &mut Vec<usize>, prune: bool) -> bool {
    let n = t.n();
    let eps = 1e-12;
    let i = t.pos[a];
    for len in 1..=3usize {
        if n < len + 3 {
            break;
        }
        let seg: [usize; 3] = std::array::from_fn(|k| t.order[wrap(i + k.min(len - 1), n)]);
        let (s0, s1) = (seg[0], seg[len - 1]);
        let p = t.order[wrap(i + n - 1, n)];
        let q = t.order[wrap(i + len, n)];
        let removed = c.get(p, s0) + c.get(s1, q) - c.get(p, q);
        if removed <= eps {
            continue;
        }
        let in_seg = |v: usize| wrap(t.pos[v] + n - i, n) < len;
        let mut best: Option<(f64, usize, bool, usize)> = None;
        for &end in &[s0, s1] {
            let other = if end == s0 { s1 } else { s0 };
            for &x in &nbrs[end] {
                let joined = c.get(x, end);
                if prune && joined >= removed {
                    break;
                }
                if in_seg(x) {
                    continue;
                }
                for y in [t.succ(x), t.pred(x)] {
                    if in_seg(y) {
                        continue;
                    }
                    // Insert between x and y with `end` next to x.
                    let add = joined + c.get(other, y) - c.get(x, y);
                    if add - removed < -eps && best.is_none_or(|(b, ..)| add < b) {
                        // Write the insertion point as the ordered edge (left, succ left).
                        let (left, first) = if y == t.succ(x) { (x, end) } else { (y, other) };
                        best = Some((add, left, first == s1 && len > 1, if y == t.succ(x) { y } else { x }));
                    }
                }
            }
        }
        if let Some((_, left, reversed, right)) = best {
            let mut segv = seg;
            if reversed {
                segv[..len].reverse();
            }
            t.move_segment(i, &segv[..len], left);
            touched.extend([p, q, s0, s1, left, right]);
            return true;
        }
    }
    false
}
