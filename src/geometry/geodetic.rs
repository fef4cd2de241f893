//! WGS84 longitude/latitude ↔ the local ground plane of the planner.
//!
//! The planner works on a flat ground (the paper's assumption f). For
//! geodetic input that plane is the east-north-up tangent plane of the WGS84
//! ellipsoid at the platform's nadir (ellipsoidal height 0), and a ground
//! point is placed at its orthogonal projection onto that plane: `(east,
//! north)` of [`map_3d::geodetic2enu`], the `up` component dropped.
//!
//! The error of the flat model is that dropped `up`: the ellipsoid falls
//! below the plane by about `d² / 2R`, 7.8 m at `d` = 10 km. Seen from a
//! platform at height `h`, a ground point that much lower is seen along a
//! line of sight that meets the plane `|up| · d / h` further out: 15.7 m
//! (0.036° of line of sight) at 10 km from a platform at 5000 m; 3.5 m and
//! 4.7 m at the 6.7 km edge of the paper's resolution disk. [`LocalPlane::drop_m`] gives the exact figure for a point.

use map_3d::{Ellipsoid, enu2geodetic, geodetic2enu};

/// The east-north-up tangent plane at a WGS84 origin.
///
/// # Examples
///
/// ```
/// use stepstare::geometry::LocalPlane;
///
/// let plane = LocalPlane::new([7.75, 46.0]).unwrap();
/// // 0.01° of latitude north of the origin is about 1.11 km north.
/// let p = plane.to_local([7.75, 46.01]);
/// assert!(p[0].abs() < 1e-6 && (p[1] - 1111.5).abs() < 1.0, "{p:?}");
/// let back = plane.to_wgs84(p);
/// assert!((back[0] - 7.75).abs() < 1e-12 && (back[1] - 46.01).abs() < 1e-12);
/// assert!(LocalPlane::new([200.0, 0.0]).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalPlane {
    lon0: f64,
    lat0: f64,
}

/// Why a longitude/latitude pair was refused.
pub fn check_lon_lat(p: [f64; 2]) -> Result<(), String> {
    let [lon, lat] = p;
    if !(lon.is_finite() && lat.is_finite()) {
        return Err("longitude and latitude must be finite numbers".into());
    }
    if !(-180.0..=180.0).contains(&lon) {
        return Err(format!("longitude {lon} is outside [-180, 180] (positions are [lon, lat], RFC 7946 order)"));
    }
    if !(-90.0..=90.0).contains(&lat) {
        return Err(format!("latitude {lat} is outside [-90, 90] (positions are [lon, lat], RFC 7946 order)"));
    }
    Ok(())
}

impl LocalPlane {
    /// The plane at `[lon_deg, lat_deg]` (RFC 7946 order); `Err` says why
    /// the position is not a longitude/latitude.
    pub fn new(origin_deg: [f64; 2]) -> Result<Self, String> {
        check_lon_lat(origin_deg)?;
        if origin_deg[1].abs() > 89.9 {
            return Err("the platform is within 0.1° of a pole, where east and north are undefined".into());
        }
        Ok(LocalPlane { lon0: origin_deg[0].to_radians(), lat0: origin_deg[1].to_radians() })
    }

    fn enu(&self, p_deg: [f64; 2]) -> (f64, f64, f64) {
        geodetic2enu(p_deg[1].to_radians(), p_deg[0].to_radians(), 0.0, self.lat0, self.lon0, 0.0, Ellipsoid::WGS84)
    }

    /// Ground point `[lon_deg, lat_deg]` → plane `[east_m, north_m]`.
    pub fn to_local(&self, p_deg: [f64; 2]) -> [f64; 2] {
        let (e, n, _) = self.enu(p_deg);
        [e, n]
    }

    /// How far the ellipsoid at `p_deg` lies below the plane, metres (≥ 0).
    pub fn drop_m(&self, p_deg: [f64; 2]) -> f64 {
        -self.enu(p_deg).2
    }

    /// Plane `[east_m, north_m]` → the ground point `[lon_deg, lat_deg]`
    /// whose projection it is: the inverse of [`LocalPlane::to_local`],
    /// solved by a few fixed-point corrections from the point above it.
    pub fn to_wgs84(&self, l: [f64; 2]) -> [f64; 2] {
        let geo = |e: f64, n: f64, u: f64| {
            let (lat, lon, _) = enu2geodetic(e, n, u, self.lat0, self.lon0, 0.0, Ellipsoid::WGS84);
            [lon.to_degrees(), lat.to_degrees()]
        };
        // Start on the ellipsoid below the plane point (up ≈ −d²/2R), then
        // correct the horizontal residual; each step gains ~d/R in accuracy.
        let d2 = l[0] * l[0] + l[1] * l[1];
        let mut target = [l[0], l[1]];
        let mut p = geo(target[0], target[1], -d2 / (2.0 * 6_371_000.0));
        for _ in 0..4 {
            let (e, n, u) = self.enu(p);
            let r = [l[0] - e, l[1] - n];
            if r[0].abs() < 1e-9 && r[1].abs() < 1e-9 {
                break;
            }
            target = [target[0] + r[0], target[1] + r[1]];
            p = geo(target[0], target[1], u);
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: f64 = 6_378_137.0;
    const F: f64 = 1.0 / 298.257_223_563;

    #[test]
    fn known_values_on_the_equator_and_the_meridian() {
        let plane = LocalPlane::new([0.0, 0.0]).unwrap();
        // The equator is a circle of radius a: east = a sin δ, drop = a (1 − cos δ).
        let d = 0.1f64;
        let [e, n] = plane.to_local([d, 0.0]);
        assert!((e - A * d.to_radians().sin()).abs() < 1e-6, "{e}");
        assert!(n.abs() < 1e-6);
        assert!((plane.drop_m([d, 0.0]) - A * (1.0 - d.to_radians().cos())).abs() < 1e-6);
        // Along the meridian at the equator the radius of curvature is
        // M = a (1 − e²): a small step north of δ is M δ long.
        let e2 = F * (2.0 - F);
        let m = A * (1.0 - e2);
        let small = 0.001f64;
        let [e, n] = plane.to_local([0.0, small]);
        assert!(e.abs() < 1e-6);
        assert!((n - m * small.to_radians()).abs() < 1e-3, "{n} vs {}", m * small.to_radians());
        // 1 km east of a platform at 45° N: the plane point, then its drop
        // of d²/2N with N the prime-vertical radius.
        let plane = LocalPlane::new([10.0, 45.0]).unwrap();
        let p = plane.to_wgs84([1000.0, 0.0]);
        let nr = A / (1.0 - e2 * 45f64.to_radians().sin().powi(2)).sqrt();
        assert!((plane.drop_m(p) - 1e6 / (2.0 * nr)).abs() < 1e-3, "{}", plane.drop_m(p));
    }

    #[test]
    fn round_trips_and_the_flat_ground_error_at_10_km() {
        for origin in [[7.75, 46.017], [-122.4, 37.8], [151.2, -33.9], [0.0, 0.0], [179.9, 60.0]] {
            let plane = LocalPlane::new(origin).unwrap();
            for l in [[0.0, 0.0], [1200.0, -300.0], [-6000.0, 4000.0], [10_000.0, 0.0], [0.0, -10_000.0]] {
                let g = plane.to_wgs84(l);
                let back = plane.to_local(g);
                assert!((back[0] - l[0]).abs() < 1e-6 && (back[1] - l[1]).abs() < 1e-6, "{origin:?} {l:?} → {g:?} → {back:?}");
                let again = plane.to_wgs84(back);
                assert!((again[0] - g[0]).abs() < 1e-11 && (again[1] - g[1]).abs() < 1e-11);
            }
            // The flat model's error at 10 km: the ground is ~7.8 m below
            // the plane, which moves the aim point 15.7 m from 5000 m up.
            let drop = plane.drop_m(plane.to_wgs84([10_000.0, 0.0]));
            assert!((7.8..7.9).contains(&drop), "{origin:?}: {drop}");
            let shift = drop * 10_000.0 / 5000.0;
            assert!((15.6..15.8).contains(&shift), "{shift}");
            // …which is 0.036° of line of sight from 5000 m.
            let los = ((10_000.0 + shift) / 5000.0f64).atan() - (10_000.0 / 5000.0f64).atan();
            assert!((0.0355..0.0365).contains(&los.to_degrees()), "{}", los.to_degrees());
            // At the 6.7 km edge of the paper's resolution disk: 3.5 m and 4.7 m.
            let edge = plane.drop_m(plane.to_wgs84([6_667.0, 0.0]));
            assert!((3.4..3.6).contains(&edge), "{edge}");
            assert!((4.6..4.8).contains(&(edge * 6_667.0 / 5000.0)), "{edge}");
        }
    }

    #[test]
    fn refuses_swapped_or_broken_positions() {
        assert!(LocalPlane::new([10.0, 95.0]).unwrap_err().contains("latitude"));
        assert!(LocalPlane::new([200.0, 45.0]).unwrap_err().contains("longitude"));
        assert!(LocalPlane::new([f64::NAN, 45.0]).is_err());
        assert!(LocalPlane::new([0.0, 89.95]).unwrap_err().contains("pole"));
    }
}
