//! The ROI as seen on the virtual scanning sphere, and the two calipers.
//!
//! Works in body-aligned ground offsets `(a, b)` from the nadir point
//! (`a` forward, `b` right) where a ground point's VSS latitude is
//! `atan2(a, sqrt(b² + h²))` and its longitude `atan2(b, h)`: lines of
//! constant roll are the lines `b = const`, parallels are the hyperbola
//! branches `a = tan(lat) · sqrt(b² + h²)`.

use super::trig::Trig2;
use crate::geometry::{Camera, Platform, Roi};

/// Relative enlargement of circle ROIs before planning, so that the
/// circumscribed polygon the metrics clip against (see
/// [`crate::metrics::CIRCLE_SEGMENTS`]) is covered too: that polygon reaches
/// `R / cos(π/n)`, less than `R (1 + CIRCLE_MARGIN)`.
pub const CIRCLE_MARGIN: f64 = 1e-5;

#[derive(Debug, Clone)]
enum Shape {
    /// `crit`: the parameters `t` (sorted) and latitudes of the points where
    /// the latitude along the circle is stationary; it is monotone between them.
    Circle {
        c: [f64; 2],
        r: f64,
        crit: Vec<(f64, f64)>,
    },
    Polygon {
        pts: Vec<[f64; 2]>,
        lat: Vec<f64>,
        edge_lat: Vec<[f64; 2]>,
    },
}

/// An ROI prepared for the calipers: local coordinates and its extreme
/// latitudes (meridional curved caliper, Sec. 4.2.1) and longitudes.
#[derive(Debug, Clone)]
pub(crate) struct SphereRoi {
    shape: Shape,
    h: f64,
    /// Smallest latitude of the ROI (southern extreme hyperbola).
    pub lat_min: f64,
    /// Largest latitude of the ROI (northern extreme hyperbola).
    pub lat_max: f64,
    /// Smallest longitude (roll) of the ROI.
    pub lon_min: f64,
    /// Largest longitude (roll) of the ROI.
    pub lon_max: f64,
    extreme_pts: [[f64; 2]; 2],
}

/// Latitude and longitude of a local ground point at altitude `h`.
fn sphere(h: f64, p: [f64; 2]) -> (f64, f64) {
    (p[0].atan2(p[1].hypot(h)), p[1].atan2(h))
}

impl SphereRoi {
    /// Prepare a validated ROI seen from `platform`.
    pub fn new(platform: &Platform, roi: &Roi) -> Self {
        let h = platform.altitude;
        match roi {
            Roi::Circle { center, radius } => {
                let c = platform.to_local(*center);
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
            Roi::Polygon { vertices } => {
                let pts: Vec<[f64; 2]> = vertices.iter().map(|&v| platform.to_local(v)).collect();
                let lat: Vec<f64> = pts.iter().map(|&p| sphere(h, p).0).collect();
                let n = pts.len();
                let mut lo = (f64::INFINITY, [0.0; 2]);
                let mut hi = (f64::NEG_INFINITY, [0.0; 2]);
                let mut edge_lat = Vec::with_capacity(n);
                for i in 0..n {
                    let (p0, p1) = (pts[i], pts[(i + 1) % n]);
                    let mut e = [lat[i].min(lat[(i + 1) % n]), lat[i].max(lat[(i + 1) % n])];
                    let mut consider = |l: f64, p: [f64; 2]| {
                        if l < lo.0 {
                            lo = (l, p);
                        }
                        if l > hi.0 {
                            hi = (l, p);
                        }
                    };
                    consider(lat[i], p0);
                    // An edge is a great-circle arc on the VSS: its latitude can
                    // peak inside it (Theorem 3, the tangent case). The stationary
                    // point of a/|(a,b,h)| along a + τ da, b + τ db is linear in τ.
                    let (da, db) = (p1[0] - p0[0], p1[1] - p0[1]);
                    let den = db * (da * p0[1] - p0[0] * db);
                    if den != 0.0 {
                        let tau = -(da * (p0[1] * p0[1] + h * h) - p0[0] * p0[1] * db) / den;
                        if tau > 0.0 && tau < 1.0 {
                            let p = [p0[0] + tau * da, p0[1] + tau * db];
                            let l = sphere(h, p).0;
                            e = [e[0].min(l), e[1].max(l)];
                            consider(l, p);
                        }
                    }
                    edge_lat.push(e);
                }
                let lon = pts.iter().map(|p| p[1].atan2(h));
                let (lon_min, lon_max) = lon.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), l| (a.min(l), b.max(l)));
                SphereRoi {
                    shape: Shape::Polygon { pts, lat, edge_lat },
                    h,
                    lat_min: lo.0,
                    lat_max: hi.0,
                    lon_min,
                    lon_max,
                    extreme_pts: [lo.1, hi.1],
                }
            }
        }
    }

    /// Zonal straight caliper (Sec. 4.2.3) of the zonal slice between the
    /// parallels `lo` and `hi`, for cameras at pitch `pitch`.
    ///
    /// Returns `(roll_w, roll_e)`: the rolls of the extreme cameras by the
    /// Step 3 formula with the half-width on the inside of each support point
    /// (geometry.md, reading 1), `roll_w = min(lon + g(lat)/2)` and
    /// `roll_e = max(lon − g(lat)/2)` over the candidate support points
    /// (reading 6): vertices inside the band, crossings of the boundary with
    /// the two parallels, the latitude extremes, and for a circle the points
    /// where it is tangent to an outer sideline. `None` if the slice is empty.
    pub fn zonal_caliper(&self, cam: &Camera, lo: f64, hi: f64, pitch: f64) -> Option<(f64, f64)> {
        if hi < self.lat_min || lo > self.lat_max {
            return None;
        }
        let h = self.h;
        let mut west = f64::INFINITY;
        let mut east = f64::NEG_INFINITY;
        let mut add = |lat: f64, b: f64| {
            let lon = b.atan2(h);
            let half = cam.zonal_step(lat) / 2.0;
            west = west.min(lon + half);
            east = east.max(lon - half);
        };
        for p in self.extreme_pts {
            let lat = sphere(h, p).0;
            if lat >= lo && lat <= hi {
                add(lat, p[1]);
            }
        }
        let parallels = [lo, hi].into_iter().filter(|&c| c > self.lat_min && c < self.lat_max);
        match &self.shape {
            Shape::Polygon { pts, lat, edge_lat } => {
                let n = pts.len();
                for i in 0..n {
                    if lat[i] >= lo && lat[i] <= hi {
                        add(lat[i], pts[i][1]);
                    }
                }
                for c in parallels {
                    for i in 0..n {
                        if edge_lat[i][0] <= c && c <= edge_lat[i][1] {
                            edge_crossings(pts[i], pts[(i + 1) % n], h, c, |b| add(c, b));
                        }
                    }
                }
            }
            Shape::Circle { c: ctr, r, crit } => {
                for c in parallels {
                    circle_crossings(*ctr, *r, h, crit, c, |b| add(c, b));
                }
                let half_w = cam.width() / 2.0;
                let f = cam.focal_length;
                for mirror in [1.0, -1.0] {
                    let m = [ctr[0], mirror * ctr[1]];
                    if let Some(p) = sideline_tangency(m, *r, h, f, half_w, pitch, cam) {
                        let lat = sphere(h, p).0;
                        if lat >= lo && lat <= hi {
                            add(lat, mirror * p[1]);
                        }
                    }
                }
            }
        }
        (west.is_finite() && east.is_finite()).then_some((west, east))
    }
}

impl SphereRoi {
    /// Whether the convex quadrilateral `quad` (local coordinates) overlaps
    /// the ROI with positive area: the collision test of the fill planners.
    pub fn meets(&self, quad: &[[f64; 2]; 4]) -> bool {
        match &self.shape {
            Shape::Polygon { pts, .. } => !separated(quad, pts) && !separated(pts, quad),
            Shape::Circle { c, r, .. } => {
                let n = quad.len();
                let mut inside = true;
                let mut sign = 0.0;
                let mut nearest = f64::INFINITY;
                for i in 0..n {
                    let (p, q) = (quad[i], quad[(i + 1) % n]);
                    let e = [q[0] - p[0], q[1] - p[1]];
                    let cross = e[0] * (c[1] - p[1]) - e[1] * (c[0] - p[0]);
                    if sign == 0.0 {
                        sign = cross.signum();
                    } else if cross * sign < 0.0 {
                        inside = false;
                    }
                    let len2 = e[0] * e[0] + e[1] * e[1];
                    let t = (((c[0] - p[0]) * e[0] + (c[1] - p[1]) * e[1]) / len2).clamp(0.0, 1.0);
                    nearest = nearest.min((p[0] + t * e[0] - c[0]).hypot(p[1] + t * e[1] - c[1]));
                }
                inside || nearest < *r
            }
        }
    }
}

/// Separating-axis test: is there an edge of `a` whose line has all of `b`
/// on or beyond its outer side? Works for either winding of `a`.
fn separated(a: &[[f64; 2]], b: &[[f64; 2]]) -> bool {
    let n = a.len();
    let orient = {
        let o = a[0];
        (1..n - 1).map(|i| (a[i][0] - o[0]) * (a[i + 1][1] - o[1]) - (a[i + 1][0] - o[0]) * (a[i][1] - o[1])).sum::<f64>().signum()
    };
    (0..n).any(|i| {
        let (p, q) = (a[i], a[(i + 1) % n]);
        let e = [q[0] - p[0], q[1] - p[1]];
        b.iter().all(|v| orient * (e[0] * (v[1] - p[1]) - e[1] * (v[0] - p[0])) <= 0.0)
    })
}

/// Points where the segment `p0 → p1` meets the parallel at latitude `c`
/// (valid branch only); calls `found(b)` with each point's `b`.
///
/// On the ground the parallel is `a = T sqrt(b² + h²)`, `T = tan c`; squared
/// along the segment this is a quadratic in the segment parameter.
fn edge_crossings(p0: [f64; 2], p1: [f64; 2], h: f64, c: f64, mut found: impl FnMut(f64)) {
    let (da, db) = (p1[0] - p0[0], p1[1] - p0[1]);
    let t = c.tan();
    let at = |tau: f64| p0[0] + tau * da;
    let mut take = |tau: f64| {
        if (-1e-12..=1.0 + 1e-12).contains(&tau) {
            let tau = tau.clamp(0.0, 1.0);
            if at(tau) * t >= 0.0 || at(tau).abs() <= 1e-9 * h {
                found(p0[1] + tau * db);
            }
        }
    };
    if t == 0.0 {
        if da != 0.0 {
            take(-p0[0] / da);
        }
        return;
    }
    let t2 = t * t;
    let qa = da * da - t2 * db * db;
    let qb = 2.0 * (p0[0] * da - t2 * p0[1] * db);
    let qc = p0[0] * p0[0] - t2 * (p0[1] * p0[1] + h * h);
    let scale = qb.abs().max(qc.abs()).max(qa.abs());
    if qa.abs() <= 1e-14 * scale {
        if qb != 0.0 {
            take(-qc / qb);
        }
        return;
    }
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        // A grazing edge: keep its closest approach, which is conservative.
        if disc > -1e-12 * qb * qb {
            take(-qb / (2.0 * qa));
        }
        return;
    }
    let sq = disc.sqrt();
    let q = -0.5 * (qb + qb.signum() * sq);
    if q != 0.0 {
        take(qc / q);
        take(q / qa);
    } else {
        take(0.0);
    }
}

/// Points where the circle `(ctr, r)` meets the parallel at latitude `c`;
/// calls `found(b)` with each point's `b`.
///
/// Between consecutive stationary points `crit` the latitude is monotone, so
/// each such arc crosses the parallel at most once, exactly when its end
/// latitudes straddle `c`; the crossing is found by bracketed Newton on
/// `sin(lat(t)) − sin(c)`.
fn circle_crossings(ctr: [f64; 2], r: f64, h: f64, crit: &[(f64, f64)], c: f64, mut found: impl FnMut(f64)) {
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
        let (mut lo, mut hi) = (t0, t1);
        let mut t = 0.5 * (lo + hi);
        let mut b_at = 0.0;
        for _ in 0..60 {
            let (v, d, b) = f(t);
            b_at = b;
            if (v < 0.0) == rising {
                lo = t;
            } else {
                hi = t;
            }
            let step = v / d;
            if step.abs() < 1e-13 || hi - lo < 1e-13 {
                b_at = f((t - step).clamp(lo, hi)).2;
                break;
            }
            let next = t - step;
            t = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
        }
        found(b_at);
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
fn sideline_tangency(ctr: [f64; 2], r: f64, h: f64, f: f64, w: f64, pitch: f64, cam: &Camera) -> Option<[f64; 2]> {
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
    let mut side = 0;
    for _ in 0..60 {
        let x = (lo * d_hi - hi * d_lo) / (d_hi - d_lo);
        let dx = dist(x);
        if dx.abs() <= tol || (hi - lo).abs() < 1e-14 {
            lo = x;
            break;
        }
        if dx > 0.0 {
            lo = x;
            d_lo = dx;
            if side == 1 {
                d_hi *= 0.5;
            }
            side = 1;
        } else {
            hi = x;
            d_hi = dx;
            if side == -1 {
                d_lo *= 0.5;
            }
            side = -1;
        }
    }
    let n = normal(lo);
    let norm = n[0].hypot(n[1]);
    let p = [ctr[0] + r * n[0] / norm, ctr[1] + r * n[1] / norm];
    (p[0].is_finite() && p[1].is_finite()).then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute_lat_range(pf: &Platform, roi: &Roi) -> (f64, f64) {
        let h = pf.altitude;
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut see = |p: [f64; 2]| {
            let l = sphere(h, pf.to_local(p)).0;
            lo = lo.min(l);
            hi = hi.max(l);
        };
        match roi {
            Roi::Circle { center, radius } => {
                let r = radius * (1.0 + CIRCLE_MARGIN);
                for k in 0..200_000 {
                    let t = std::f64::consts::TAU * f64::from(k) / 200_000.0;
                    see([center[0] + r * t.cos(), center[1] + r * t.sin()]);
                }
            }
            Roi::Polygon { vertices } => {
                let n = vertices.len();
                for i in 0..n {
                    let (p, q) = (vertices[i], vertices[(i + 1) % n]);
                    for k in 0..=20_000 {
                        let s = f64::from(k) / 20_000.0;
                        see([p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])]);
                    }
                }
            }
        }
        (lo, hi)
    }

    #[test]
    fn meridional_caliper_matches_dense_sampling() {
        let pf = Platform::table1();
        let rois = [
            Roi::Circle { center: [1200.0, -300.0], radius: 900.0 },
            Roi::Circle { center: [-4000.0, 3000.0], radius: 2500.0 },
            Roi::Circle { center: [9000.0, 30000.0], radius: 12000.0 },
            Roi::Polygon { vertices: vec![[-3000.0, 2000.0], [4000.0, 2500.0], [500.0, 6000.0]] },
            Roi::Polygon { vertices: vec![[-6000.0, -1000.0], [6000.0, -1500.0], [6000.0, -900.0], [-6000.0, -400.0]] },
        ];
        for roi in &rois {
            let s = SphereRoi::new(&pf, roi);
            let (lo, hi) = brute_lat_range(&pf, roi);
            assert!(s.lat_min <= lo + 1e-12 && s.lat_min >= lo - 1e-9, "{roi:?}: {} vs {lo}", s.lat_min);
            assert!(s.lat_max >= hi - 1e-12 && s.lat_max <= hi + 1e-9, "{roi:?}: {} vs {hi}", s.lat_max);
        }
    }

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
            circle_crossings(ctr, r, h, crit, c, |b| bs.push(b));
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
