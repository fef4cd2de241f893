//! Real roots of a trigonometric polynomial of degree two on `[0, 2π)`.
//!
//! Circle ROIs need the points where the ground circle meets a parallel's
//! hyperbola and where it is tangent to one; both reduce to such a
//! polynomial in the circle's angle parameter. Sampling alone can miss a
//! pair of close roots, so intervals are kept or dropped by bounds on the
//! first and second derivatives: an interval is discarded only when it
//! provably holds no root, and refined only when it provably holds one.

use std::f64::consts::TAU;

/// `p(t) = c0 + c1 cos t + s1 sin t + c2 cos 2t + s2 sin 2t`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Trig2 {
    pub c0: f64,
    pub c1: f64,
    pub s1: f64,
    pub c2: f64,
    pub s2: f64,
}

/// Number of initial sample intervals. Samples come from a table, so many
/// are cheap; each one shrinks the derivative bounds' slack quadratically.
const SAMPLES: usize = 32;
const STEP: f64 = TAU / SAMPLES as f64;

/// `(sin, cos)` of the half-step angles `k · π / SAMPLES`, `k = 0..=2·SAMPLES`:
/// the initial samples and the midpoints of the initial intervals.
fn sample_table() -> &'static [(f64, f64); 2 * SAMPLES + 1] {
    static TABLE: std::sync::OnceLock<[(f64, f64); 2 * SAMPLES + 1]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(|k| if k == 2 * SAMPLES { (0.0, 1.0) } else { (STEP / 2.0 * k as f64).sin_cos() }))
}

/// Width below which an undecided interval is taken as a (near-)double root.
const MIN_WIDTH: f64 = 1e-9;
/// Halvings from a sample interval down to [`MIN_WIDTH`].
const MAX_DEPTH: usize = 30;

impl Trig2 {
    fn eval_sc(&self, s: f64, c: f64) -> (f64, f64) {
        let (s2t, c2t) = (2.0 * s * c, c * c - s * s);
        let v = self.c0 + self.c1 * c + self.s1 * s + self.c2 * c2t + self.s2 * s2t;
        let d = -self.c1 * s + self.s1 * c - 2.0 * self.c2 * s2t + 2.0 * self.s2 * c2t;
        (v, d)
    }

    /// Value and derivative at `t`.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let (s, c) = t.sin_cos();
        self.eval_sc(s, c)
    }

    /// Append every root in `[0, 2π)` to `out` (a double root once, approximately).
    pub fn roots(&self, out: &mut Vec<f64>) {
        let a1 = self.c1.abs() + self.s1.abs();
        let a2 = self.c2.abs() + self.s2.abs();
        let m2 = a1 + 4.0 * a2; // bound on |p''|
        let scale = self.c0.abs() + a1 + a2;
        if scale == 0.0 {
            return;
        }
        let table = sample_table();
        let value = |k: usize| self.eval_sc(table[2 * k].0, table[2 * k].1).0;
        // Depth-first subdivision needs at most two entries per halving.
        let mut stack = [(0.0, 0.0, 0.0, 0.0); 2 * MAX_DEPTH + 2];
        let mut prev = value(0);
        for k in 1..=SAMPLES {
            let v = value(k);
            stack[0] = (STEP * (k - 1) as f64, prev, STEP * k as f64, v);
            prev = v;
            let mut top = 1;
            while top > 0 {
                top -= 1;
                let (t0, v0, t1, v1) = stack[top];
                let w = t1 - t0;
                if v0 == 0.0 {
                    if t0 < TAU {
                        out.push(t0);
                    }
                    continue;
                }
                if v1 == 0.0 {
                    continue; // reported as the left end of the next interval
                }
                let change = (v0 < 0.0) != (v1 < 0.0);
                // With |p''| <= m2 the curve stays within m2 w²/8 of its chord.
                if !change && v0.abs().min(v1.abs()) > m2 * w * w / 8.0 {
                    continue;
                }
                let tm = 0.5 * (t0 + t1);
                let (vm, dm) = if w > 0.75 * STEP {
                    let (sm, cm) = table[(tm / (STEP / 2.0)).round() as usize];
                    self.eval_sc(sm, cm)
                } else {
                    self.eval(tm)
                };
                // |p'| > m2 w/2 at the midpoint keeps p' of one sign on the interval.
                if change && dm.abs() > m2 * w / 2.0 {
                    out.push(self.refine(t0, v0, t1, v1));
                    continue;
                }
                if w < MIN_WIDTH {
                    // Cannot separate further: a tangency. Reporting its location is
                    // what callers need (they only ever add candidate points).
                    if vm.abs() <= m2 * w * w + 1e-15 * scale {
                        out.push(tm);
                    }
                    continue;
                }
                if top + 2 > stack.len() {
                    out.push(tm);
                    continue;
                }
                stack[top] = (t0, v0, tm, vm);
                stack[top + 1] = (tm, vm, t1, v1);
                top += 2;
            }
        }
    }

    /// Safeguarded Newton on a bracket with a sign change and one root,
    /// from the chord's zero: the interval is short and `p` monotone on it.
    fn refine(&self, lo: f64, vlo: f64, hi: f64, vhi: f64) -> f64 {
        let start = lo - vlo * (hi - lo) / (vhi - vlo);
        crate::numerics::newton_bracketed(|t| self.eval(t), lo, hi, vlo < 0.0, start, 40)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(p: &Trig2) -> usize {
        let n = 200_000;
        let mut count = 0;
        let mut prev = p.eval(0.0).0;
        for k in 1..=n {
            let v = p.eval(TAU * k as f64 / n as f64).0;
            if (v < 0.0) != (prev < 0.0) {
                count += 1;
            }
            prev = v;
        }
        count
    }

    #[test]
    fn finds_all_simple_roots() {
        let mut rng = 0x1234_5678_u64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..300 {
            let p = Trig2 { c0: next() * 0.5, c1: next(), s1: next(), c2: next(), s2: next() };
            let mut r = Vec::new();
            p.roots(&mut r);
            for &t in &r {
                assert!(p.eval(t).0.abs() < 1e-9, "{p:?} at {t}");
            }
            assert!(r.len() >= brute(&p), "{p:?}: {r:?}");
        }
    }

    #[test]
    fn close_roots_are_not_merged() {
        // cos(t − 1) − cos(0.001): two roots 0.002 apart inside one sample interval.
        let p = Trig2 { c0: -(1e-3f64).cos(), c1: 1f64.cos(), s1: 1f64.sin(), c2: 0.0, s2: 0.0 };
        let mut r = Vec::new();
        p.roots(&mut r);
        r.sort_by(f64::total_cmp);
        assert_eq!(r.len(), 2, "{r:?}");
        assert!((r[0] - 0.999).abs() < 1e-9 && (r[1] - 1.001).abs() < 1e-9, "{r:?}");
    }
}
