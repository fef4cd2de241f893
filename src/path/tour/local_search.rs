//! The tour heuristic: nearest neighbour, 2-opt and Or-opt over candidate
//! neighbour lists, then local double-bridge kicks (used beyond the exact
//! range, and as the incumbent of branch and bound).

use super::neighbours::nearest_neighbour;
use super::{Budget, Cancelled, CostMatrix, Instant, TourOptions, path_length, tolerance};
use crate::path::is_permutation;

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
