//! Reference answers to check the solvers against: exhaustive search and
//! a seeded generator of random instances. Exponential, for small
//! instances only; the unit and integration tests share them, and no
//! production code calls them.

use super::{CostMatrix, path_length};

/// The length of the shortest closed tour by trying every order of the
/// cells after cell 0 (Heap's algorithm): `(n − 1)!` tours.
///
/// # Examples
///
/// ```
/// use stepstare::path::{CostMatrix, oracle::brute_force_tour};
/// let c = CostMatrix::from_values(3, vec![0., 1., 2., 1., 0., 1., 2., 1., 0.]);
/// assert_eq!(brute_force_tour(&c), 4.0);
/// ```
///
/// # Panics
/// Past 12 cells, where it would run for hours.
pub fn brute_force_tour(c: &CostMatrix) -> f64 {
    assert!(c.len() <= 12, "brute force is for small instances");
    let n = c.len();
    if n <= 1 {
        return 0.0;
    }
    fn heap(k: usize, a: &mut Vec<usize>, c: &CostMatrix, best: &mut f64) {
        if k <= 1 {
            let mut order = vec![0];
            order.extend_from_slice(a);
            *best = best.min(path_length(c, &order, true));
            return;
        }
        for i in 0..k {
            heap(k - 1, a, c, best);
            if k.is_multiple_of(2) { a.swap(i, k - 1) } else { a.swap(0, k - 1) }
        }
    }
    let mut rest: Vec<usize> = (1..n).collect();
    let mut best = f64::INFINITY;
    let k = rest.len();
    heap(k, &mut rest, c, &mut best);
    best
}

/// A small deterministic generator of uniform numbers in `[0, 1)` (xorshift
/// over a scrambled seed), for the tests' random instances.
///
/// # Examples
///
/// ```
/// let mut a = stepstare::path::oracle::uniform(7);
/// let mut b = stepstare::path::oracle::uniform(7);
/// let x = a();
/// assert!((0.0..1.0).contains(&x) && x == b());
/// ```
pub fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}
