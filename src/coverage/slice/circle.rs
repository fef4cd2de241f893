//! A circle seen on the VSS: its latitude extremes, its crossings with a
//! parallel and its tangency with a camera's outer sideline.

use super::{CIRCLE_MARGIN, Shape, SphereRoi, sphere};
use crate::coverage::trig::Trig2;
use crate::geometry::Camera;

/// The circle of centre `c` (local offsets) and `radius`, enlarged by
/// [`CIRCLE_MARGIN`], at altitude `h`.
pub(super) fn prepare(h: f64, c: [f64; 2], radius: f64) -> SphereRoi {
    let r = radius * (1.0 + CIRCLE_MARGIN);
    // Latitude is stationary where d/dt [a / |(a, b, h)|] = 0, i.e.
    // a'(b² + h²) − a b b' = 0 on (a, b) = c + r (cos t, sin t).
    // Divided by r this is the degree-2 trigonometric polynomial below
    // (the sin 3t terms cancel), so all extremes are among its roots.
    let (ac, bc) = (c[0], c[1]);
    let crit = Trig2 { c0: -1.5 * bc * r, c1: -ac * bc, s1: -(bc * bc + h * h + r * r), c2: 0.5 * bc * r, s2: -0.5 * ac * r };
    let mut ts = Vec::with_capacity(4);
    crit.roots(&mut ts);
    ts.sort_by(f64::total_cmp);
    let point = |t: f64| [ac + r * t.cos(), bc + r * t.sin()];
    let crit: Vec<(f64, f64)> = ts.iter().map(|&t| (t, sphere(h, point(t)).0)).collect();
    let mut lo = (f64::INFINITY, [0.0; 2]);
    let mut hi = (f64::NEG_INFINITY, [0.0; 2]);
    // The forward- and rear-most points bound the search even if a
    // root were lost to rounding.
    for t in ts.into_iter().chain([0.0, std::f64::consts::PI]) {
        let p = point(t);
        let lat = sphere(h, p).0;
        if lat < lo.0 {
            lo = (lat, p);
        }
        if lat > hi.0 {
            hi = (lat, p);
        }
    }
    SphereRoi {
        shape: Shape::Circle { c, r, crit },
        h,
        lat_min: lo.0,
        lat_max: hi.0,
        lon_min: (bc - r).atan2(h),
        lon_max: (bc + r).atan2(h),
        extreme_pts: [lo.1, hi.1],
    }
}

/// Points where the circle `(ctr, r)` meets the parallel at latitude `c`;
/// calls `found(b)` with each point's `b`.
///
/// Between consecutive stationary points `crit` the latitude is monotone, so
/// each such arc crosses the parallel at most once, exactly when its end
/// latitudes straddle `c`; the crossing is found by bracketed Newton on
/// `sin(lat(t)) − sin(c)`.
pub(super) fn crossings(ctr: [f64; 2], r: f64, h: f64, crit: &[(f64, f64)], c: f64, mut found: impl FnMut(f64)) {
    let (ac, bc) = (ctr[0], ctr[1]);
    let sc = c.sin();
    let n = crit.len();
    for i in 0..n {
        let (t0, l0) = crit[i];
        let (mut t1, l1) = crit[(i + 1) % n];
        if i + 1 == n {
            t1 += std::f64::consts::TAU;
        }
        if (l0 - c) * (l1 - c) >= 0.0 {
            continue;
        }
        // f(t) = a/ρ − sin c and f'(t) = (a'(b² + h²) − a b b') / ρ³.
        let f = |t: f64| {
            let (s, co) = t.sin_cos();
            let (a, b) = (ac + r * co, bc + r * s);
            let rho2 = a * a + b * b + h * h;
            let rho = rho2.sqrt();
            let d = (-r * s * (b * b + h * h) - a * b * r * co) / (rho2 * rho);
            (a / rho - sc, d, b)
        };
        let rising = l1 > l0;
        // Bracketed Newton from the arc's middle; latitude rises along it
        // exactly when `f` is negative at its start.
        let value = |t: f64| {
            let (v, d, _) = f(t);
            (v, d)
        };
        let t = crate::numerics::newton_bracketed(value, t0, t1, rising, 0.5 * (t0 + t1), 60);
        found(f(t).2);
    }
}

/// Point of the circle `(ctr, r)` that is extreme for the east outer
/// sidelines of cameras at pitch `pitch`: where such a sideline is tangent
/// to the circle with the circle on its camera side.
///
/// The east side edge of a camera at roll `φ` lies in the plane through the
/// centre of projection with normal `n(φ) = R_x(φ) R_y(pitch) (0, f, −w)`;
/// on the ground that is the line `n_x a + n_y b + n_z h = 0`. The circle is
/// tangent on the camera side when the centre's signed distance is `−r`.
pub(super) fn sideline_tangency(ctr: [f64; 2], r: f64, h: f64, f: f64, w: f64, pitch: f64, cam: &Camera) -> Option<[f64; 2]> {
    let (sp, cp) = pitch.sin_cos();
    let n0 = [-w * sp, f, -w * cp];
    let normal = |phi: f64| {
        let (s, c) = phi.sin_cos();
        [n0[0], c * n0[1] + s * n0[2], -s * n0[1] + c * n0[2]]
    };
    let dist = |phi: f64| {
        let n = normal(phi);
        (n[0] * ctr[0] + n[1] * ctr[1] + n[2] * h) / n[0].hypot(n[1]) + r
    };
    // Start at the sideline through the circle's rightmost point, where the
    // centre is at most r inside, then step east until the circle is inside.
    let right = [ctr[0], ctr[1] + r];
    let (lat_r, lon_r) = sphere(h, right);
    let mut lo = lon_r - cam.side_half_width(pitch, lat_r);
    let mut d_lo = dist(lo);
    if d_lo < 0.0 {
        // Rounding at a grazing start; step back a little.
        lo -= 1e-6;
        d_lo = dist(lo);
    }
    let mut step = 1e-3;
    let mut hi = lo + step;
    let mut d_hi = dist(hi);
    while d_hi > 0.0 {
        step *= 2.0;
        if step > 4.0 {
            return None;
        }
        lo = hi;
        d_lo = d_hi;
        hi = lo + step;
        d_hi = dist(hi);
    }
    // Illinois regula falsi on the bracket. The tangency point only has to
    // be close: the extreme is flat there, and its value is re-evaluated
    // with the conservative formula by the caller.
    let tol = 1e-9 * (r + h);
    let lo = crate::numerics::illinois(dist, (lo, d_lo), (hi, d_hi), 60, None, |dx, width| dx.abs() <= tol || width < 1e-14);
    let n = normal(lo);
    let norm = n[0].hypot(n[1]);
    let p = [ctr[0] + r * n[0] / norm, ctr[1] + r * n[1] / norm];
    (p[0].is_finite() && p[1].is_finite()).then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Platform, Roi};

    #[test]
    fn circle_crossings_lie_on_the_parallel_and_the_circle() {
        let (ctr, r, h) = ([3000.0, 800.0], 2000.0, 5000.0);
        for &(c, ctr) in &[(0.2, ctr), (0.35, ctr), (0.5, ctr), (0.0, [500.0, -300.0]), (-0.1, [-200.0, 4000.0])] {
            let roi = SphereRoi::new(
                &Platform { position: [0.0, 0.0], altitude: h, heading: 0.0 },
                &Roi::Circle { center: [ctr[1], ctr[0]], radius: r / (1.0 + CIRCLE_MARGIN) },
            );
            let Shape::Circle { crit, .. } = &roi.shape else { unreachable!() };
            let mut bs = Vec::new();
            crossings(ctr, r, h, crit, c, |b| bs.push(b));
            assert_eq!(bs.len(), 2, "lat {c}: {bs:?}");
            for b in bs {
                let a = c.tan() * b.hypot(h);
                assert!(((a - ctr[0]).hypot(b - ctr[1]) - r).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn sideline_tangency_is_the_extreme_of_the_true_sideline() {
        let cam = Camera::table1();
        let h = 5000.0;
        let (ctr, r, pitch) = ([2500.0, -1200.0], 1500.0, 0.45);
        let p = sideline_tangency(ctr, r, h, cam.focal_length, cam.width() / 2.0, pitch, &cam).unwrap();
        let phi_star = |q: [f64; 2]| {
            let (lat, lon) = sphere(h, q);
            lon - cam.side_half_width(pitch, lat)
        };
        let best = (0..100_000)
            .map(|k| {
                let t = std::f64::consts::TAU * f64::from(k) / 100_000.0;
                phi_star([ctr[0] + r * t.cos(), ctr[1] + r * t.sin()])
            })
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((phi_star(p) - best).abs() < 1e-9, "{} vs {best}", phi_star(p));
    }
}
