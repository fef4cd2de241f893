//! The one-dimensional root finders and minimiser the planners share:
//! Illinois regula falsi (the λ refinement of Eq. 30, the sideline
//! tangency of a circle), safeguarded Newton on a bracket (circle crossings
//! of a parallel, roots of the latitude's trigonometric polynomial) and
//! golden-section search (the sidewinder's anchor shift).
//!
//! Each keeps its bracket, so the answer never leaves the interval where
//! the caller proved a root or minimum lies; callers choose the stopping
//! rules, which are part of their numerical contract.

/// Illinois regula falsi on a bracket with `f(a) ≥ 0 > f(b)` (either order
/// of `a` and `b`). Returns the last point found on `a`'s side (`f ≥ 0`),
/// so a caller whose `f ≥ 0` means "still covered" never loses coverage to
/// the last rounding step.
///
/// Each iteration first stops when `|b − a| ≤ width` (when given), then
/// evaluates the chord's zero `x` and stops at `x` when `done(f(x), |b − a|)`.
///
/// # Examples
///
/// ```
/// use stepstare::numerics::illinois;
///
/// // √2 as the root of 2 − x², kept on the side where 2 − x² ≥ 0.
/// let f = |x: f64| 2.0 - x * x;
/// let r = illinois(f, (1.0, f(1.0)), (2.0, f(2.0)), 100, Some(1e-15), |fx, _| (0.0..=1e-14).contains(&fx));
/// assert!((r - 2f64.sqrt()).abs() < 1e-14 && f(r) >= 0.0);
/// ```
pub fn illinois(
    mut f: impl FnMut(f64) -> f64,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    iterations: usize,
    width: Option<f64>,
    done: impl Fn(f64, f64) -> bool,
) -> f64 {
    let mut side = 0;
    for _ in 0..iterations {
        if width.is_some_and(|w| (b - a).abs() <= w) {
            break;
        }
        let x = (a * fb - b * fa) / (fb - fa);
        let fx = f(x);
        if done(fx, (b - a).abs()) {
            a = x;
            break;
        }
        if fx >= 0.0 {
            a = x;
            fa = fx;
            // Illinois: halve the stale end's value when one side repeats.
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            b = x;
            fb = fx;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    a
}

/// Safeguarded Newton for the one root of `f` in `[lo, hi]`, where `f`
/// changes sign once (negative at `lo` when `negative_at_lo`). `f` returns
/// the value and the derivative. Starts at `start`; a Newton step that
/// leaves the bracket is replaced by bisection. Stops when the step or the
/// bracket is below 1e-13 (returning the last step clamped to the bracket)
/// or after `iterations`, returning the next point it would evaluate.
///
/// # Examples
///
/// ```
/// use stepstare::numerics::newton_bracketed;
///
/// let r = newton_bracketed(|t: f64| (t.cos() - t, -t.sin() - 1.0), 0.0, 1.0, false, 0.5, 60);
/// assert!((r.cos() - r).abs() < 1e-12);
/// ```
pub fn newton_bracketed(
    mut f: impl FnMut(f64) -> (f64, f64),
    mut lo: f64,
    mut hi: f64,
    negative_at_lo: bool,
    start: f64,
    iterations: usize,
) -> f64 {
    let mut t = start;
    for _ in 0..iterations {
        let (v, d) = f(t);
        if v == 0.0 {
            return t;
        }
        if (v < 0.0) == negative_at_lo {
            lo = t;
        } else {
            hi = t;
        }
        let step = v / d;
        // 1e-13 of the parameter is far below a micrometre on the ground;
        // asking for the last ulp only makes Newton dither.
        if step.abs() < 1e-13 || hi - lo < 1e-13 {
            return (t - step).clamp(lo, hi);
        }
        let next = t - step;
        t = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
    }
    t
}

/// Minimise `f` on `[lo, hi]` by `iterations` steps of golden-section
/// search (`f` assumed unimodal there), then keep the better of the final
/// interval's midpoint and `lo` itself.
///
/// # Examples
///
/// ```
/// use stepstare::numerics::golden_section;
///
/// let x = golden_section(|x: f64| (x - 0.3).powi(2), 0.0, 1.0, 40);
/// assert!((x - 0.3).abs() < 1e-6);
/// // A minimum at the left end is found exactly.
/// assert_eq!(golden_section(|x: f64| x, 0.0, 1.0, 10), 0.0);
/// ```
pub fn golden_section(mut f: impl FnMut(f64) -> f64, lo: f64, hi: f64, iterations: usize) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let mut x1 = b - r * (b - a);
    let mut x2 = a + r * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..iterations {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - r * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + r * (b - a);
            f2 = f(x2);
        }
    }
    let mid = (a + b) / 2.0;
    [lo, mid].into_iter().min_by(|&x, &y| f(x).total_cmp(&f(y))).unwrap_or(mid)
}
