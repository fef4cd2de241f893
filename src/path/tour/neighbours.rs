//! The local search's candidate neighbours and its first tour: each cell's
//! cheapest others (by a grid search for big tours) and nearest neighbour
//! through them.

use super::{Budget, Cancelled, CostMatrix};
use crate::geometry::Orientation;
use crate::path::PathMetric;

/// Candidate neighbours per cell for the local search.
pub(super) const NEIGHBOURS: usize = 10;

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
pub(super) fn nearest_neighbour(c: &CostMatrix, nbrs: &[Vec<usize>], budget: &Budget) -> Result<Vec<usize>, Cancelled> {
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
