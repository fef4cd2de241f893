//! A polygon seen on the VSS: its latitude extremes (vertices and edge
//! peaks, Theorem 3) and its edges' crossings with a parallel.

use super::{Shape, SphereRoi, sphere};

/// The polygon of local vertices `pts` at altitude `h`.
pub(super) fn prepare(h: f64, pts: Vec<[f64; 2]>) -> SphereRoi {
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
        // peak inside it (Theorem 3, the tangent case).
        if let Some(p) = super::region::edge_peak(p0, p1, h) {
            let l = sphere(h, p).0;
            e = [e[0].min(l), e[1].max(l)];
            consider(l, p);
        }
        edge_lat.push(e);
    }
    let lon = pts.iter().map(|p| p[1].atan2(h));
    let (lon_min, lon_max) = lon.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), l| (a.min(l), b.max(l)));
    SphereRoi { shape: Shape::Polygon { pts, lat, edge_lat }, h, lat_min: lo.0, lat_max: hi.0, lon_min, lon_max, extreme_pts: [lo.1, hi.1] }
}

/// Points where the segment `p0 → p1` meets the parallel at latitude `c`
/// (valid branch only); calls `found(b)` with each point's `b`.
///
/// On the ground the parallel is `a = T sqrt(b² + h²)`, `T = tan c`; squared
/// along the segment this is a quadratic in the segment parameter.
pub(super) fn edge_crossings(p0: [f64; 2], p1: [f64; 2], h: f64, c: f64, mut found: impl FnMut(f64)) {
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
