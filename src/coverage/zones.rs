//! Zones of the seamless hyperbolic grid (paper Sec. 4.1.3–4.1.4).
//!
//! A zone is a row of cameras at one pitch `θ`. Its sensors' base-edge
//! midpoints sit at `θ ± θ_y/2` (Eq. 15) and their corners at the Eq. 11
//! latitudes; the union of a zone's cameras surely covers the band of
//! Eq. 13 between the outer sidelines.

use crate::geometry::Camera;

/// Zone geometry derived from one camera.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ZoneModel {
    half_fov: f64,
    k: f64,
}

impl ZoneModel {
    pub fn new(cam: &Camera) -> Self {
        ZoneModel { half_fov: cam.fov_pitch() / 2.0, k: cam.corner_ratio() }
    }

    fn corner(&self, mid: f64) -> f64 {
        (mid.sin() * self.k).asin()
    }

    /// Inscribed band `[lo, hi]` of the zone at pitch `theta` (Eq. 13):
    /// the pole-side boundary is the corner latitude, the equator-side one
    /// the base midpoint in a hemisphere and the corner when the zone
    /// straddles the equator.
    pub fn band(&self, theta: f64) -> (f64, f64) {
        let (s, n) = (theta - self.half_fov, theta + self.half_fov);
        let lo = if s > 0.0 { s } else { self.corner(s) };
        let hi = if n < 0.0 { n } else { self.corner(n) };
        (lo, hi)
    }

    /// The pitch whose band starts at latitude `lo` (inverse of `band().0`).
    pub fn pitch_for_band_start(&self, lo: f64) -> f64 {
        let s = if lo > 0.0 { lo } else { (lo.sin() / self.k).clamp(-1.0, 1.0).asin() };
        s + self.half_fov
    }

    /// The pitch whose band ends at latitude `hi` (inverse of `band().1`).
    pub fn pitch_for_band_end(&self, hi: f64) -> f64 {
        let n = if hi < 0.0 { hi } else { (hi.sin() / self.k).clamp(-1.0, 1.0).asin() };
        n - self.half_fov
    }

    /// Meridional recursion of Eq. 17: the next zone north, whose band
    /// starts where this one's ends, so that the stack is seamless.
    pub fn next(&self, theta: f64) -> f64 {
        self.pitch_for_band_start(self.band(theta).1)
    }

    /// Corner latitude on the side nearer the equator, `θ_base_l` of Eq. 9b:
    /// adjacent cameras of a zone meet at their corners on this side.
    pub fn base_low(&self, theta: f64) -> f64 {
        let s = self.corner(theta - self.half_fov);
        let n = self.corner(theta + self.half_fov);
        if s.abs() <= n.abs() { s } else { n }
    }
}

/// The seamless stack from `first` northwards until a band reaches `lat_max`
/// (Sec. 4.2.2, first step). Fails when the stack cannot advance (too near a
/// pole) or would exceed `max_zones`.
pub(crate) fn seamless_stack(model: &ZoneModel, first: f64, lat_max: f64, max_zones: usize) -> Result<Vec<f64>, StackError> {
    let mut zones = vec![first];
    let mut theta = first;
    while model.band(theta).1 < lat_max {
        let next = model.next(theta);
        if next.is_nan() || next <= theta + 1e-12 {
            return Err(StackError::Stalled);
        }
        if zones.len() >= max_zones {
            return Err(StackError::TooMany);
        }
        theta = next;
        zones.push(theta);
    }
    Ok(zones)
}

/// Why a zone stack could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum StackError {
    /// Bands stop growing near the pole: the ROI is too close to the horizon ahead/behind.
    Stalled,
    /// More zones than the cell cap allows.
    TooMany,
}

/// Meridional stride optimisation (Eq. 30): with `n` zones from `first`,
/// shift every step south by the same `λ ≥ 0` so that the last zone lands on
/// `last` exactly. Returns the zone pitches.
///
/// The root is bracketed by `[0, θ_n(0) − last]`: at that λ the stack cannot
/// reach `last` any more, because every term of the recursion is monotone
/// (docs/geometry.md, reading 4). Illinois regula falsi keeps the side that still
/// reaches `last`, so coverage never depends on the last rounding step.
pub(crate) fn refine_stack(model: &ZoneModel, first: f64, last: f64, n: usize) -> Vec<f64> {
    let run = |lambda: f64, out: &mut Vec<f64>| {
        out.clear();
        let mut t = first;
        out.push(t);
        for _ in 1..n {
            t = model.next(t) - lambda;
            out.push(t);
        }
        t - last
    };
    let mut zones = Vec::with_capacity(n);
    let f0 = run(0.0, &mut zones);
    if n < 2 || f0 <= 0.0 {
        return zones;
    }
    let fb = run(f0, &mut zones);
    if fb >= 0.0 {
        run(f0, &mut zones);
        return zones;
    }
    let a = crate::numerics::illinois(|x| run(x, &mut zones), (0.0, f0), (f0, fb), 100, Some(1e-15), |fx, _| (0.0..=1e-14).contains(&fx));
    run(a, &mut zones);
    zones
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_of_a_seamless_stack_touch() {
        let m = ZoneModel::new(&Camera::table1());
        let mut t = m.pitch_for_band_start(-0.9);
        assert!((m.band(t).0 + 0.9).abs() < 1e-13);
        while t < 1.0 {
            let next = m.next(t);
            assert!(next > t);
            assert!((m.band(t).1 - m.band(next).0).abs() < 1e-13, "gap between zones at {t}");
            t = next;
        }
        assert!(t > 0.5, "stack should pass the equator, reached {t}");
        let e = m.pitch_for_band_end(0.7);
        assert!((m.band(e).1 - 0.7).abs() < 1e-13);
        let e = m.pitch_for_band_end(-0.3);
        assert!((m.band(e).1 + 0.3).abs() < 1e-13);
    }

    /// Whether the direction `(lat, lon)` on the VSS falls on the sensor of a
    /// camera at `o` (with a relative tolerance for points on its edge).
    fn sees(cam: &Camera, o: crate::geometry::Orientation, lat: f64, lon: f64) -> bool {
        let q = nalgebra::Vector3::new(lat.sin(), lat.cos() * lon.sin(), lat.cos() * lon.cos());
        let v = o.rotation().transpose() * q;
        let f = cam.focal_length;
        v.z > 0.0
            && (v.x / v.z * f).abs() <= cam.height() / 2.0 * (1.0 + 1e-12)
            && (v.y / v.z * f).abs() <= cam.width() / 2.0 * (1.0 + 1e-12)
    }

    #[test]
    fn a_zone_covers_its_whole_band() {
        let cam = Camera::table1();
        let m = ZoneModel::new(&cam);
        for i in -30..=30 {
            let theta = f64::from(i) * 0.03;
            let (lo, hi) = m.band(theta);
            let step = cam.zonal_step(m.base_low(theta));
            let rolls: Vec<f64> = (-3..=3).map(|j| f64::from(j) * step).collect();
            let cams: Vec<_> = rolls.iter().map(|&roll| crate::geometry::Orientation { pitch: theta, roll }).collect();
            for a in 0..=40 {
                let lat = lo + (hi - lo) * f64::from(a) / 40.0;
                // Out to the outer sidelines as the Step 3 formula models them.
                let (w, e) = (rolls[0] - cam.zonal_step(lat) / 2.0, rolls[6] + cam.zonal_step(lat) / 2.0);
                for b in 0..=200 {
                    let lon = w + (e - w) * f64::from(b) / 200.0;
                    assert!(cams.iter().any(|&o| sees(&cam, o, lat, lon)), "zone {theta}: gap at lat {lat}, lon {lon}");
                }
            }
        }
    }

    #[test]
    fn refinement_lands_on_the_last_zone_and_keeps_bands_overlapping() {
        let m = ZoneModel::new(&Camera::table1());
        for &(lo, hi) in &[(-0.3, 0.4), (0.1, 0.25), (-0.6, -0.1), (0.05, 0.2)] {
            let first = m.pitch_for_band_start(lo);
            let stack = seamless_stack(&m, first, hi, 1000).unwrap();
            let last = m.pitch_for_band_end(hi);
            let zones = refine_stack(&m, first, last, stack.len());
            assert_eq!(zones.len(), stack.len());
            if zones.len() > 1 {
                assert!(*zones.last().unwrap() >= last - 1e-15);
                assert!((zones.last().unwrap() - last).abs() < 1e-12, "{zones:?} vs {last}");
            }
            assert!(m.band(*zones.last().unwrap()).1 >= hi - 1e-15);
            for w in zones.windows(2) {
                assert!(m.band(w[1]).0 <= m.band(w[0]).1, "bands must overlap or touch");
            }
        }
    }
}
