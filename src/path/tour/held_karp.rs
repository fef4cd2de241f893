//! Exact tours by Held–Karp dynamic programming.

use super::{Budget, Cancelled, CostMatrix, path_length};

/// Exact tour by Held–Karp dynamic programming, `O(n² 2ⁿ)`: the reference
/// for tests and the fallback of branch and bound. Returns the order
/// (starting at 0) and its length.
///
/// # Panics
/// If the matrix has more than 20 cells.
pub fn held_karp(c: &CostMatrix) -> (Vec<usize>, f64) {
    match solve(c, &Budget::unlimited()) {
        Ok(r) => r,
        Err(Cancelled) => unreachable!("an unlimited budget never runs out"),
    }
}

/// [`held_karp`] that gives up when `budget` runs out (checked every 1024
/// subsets: at 16 cells the table has 2¹⁵ rows of 15 entries).
pub(super) fn solve(c: &CostMatrix, budget: &Budget) -> Result<(Vec<usize>, f64), Cancelled> {
    let n = c.len();
    assert!(n <= 20, "Held–Karp is for small instances");
    if n <= 3 {
        let order: Vec<usize> = (0..n).collect();
        let len = path_length(c, &order, true);
        return Ok((order, len));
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
        if mask.is_multiple_of(1024) {
            budget.check()?;
        }
        for j in 0..m {
            if mask & (1 << j) == 0 {
                continue;
            }
            let cur = dp[mask * m + j];
            if !cur.is_finite() {
                continue;
            }
            for k in 0..m {
                if mask & (1 << k) != 0 {
                    continue;
                }
                let next = mask | (1 << k);
                let v = cur + c.get(j + 1, k + 1);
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
    Ok((order, best))
}
