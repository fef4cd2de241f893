//! The local ENU frame at a WGS84 point, its origin and rotation computed
//! once. `map_3d`'s `geodetic2enu` and `enu2geodetic` recompute both on
//! every call (three sine–cosine pairs of the origin besides the point's);
//! a plan on a DEM converts tens of thousands of points, all in one frame.

use map_3d::{Ellipsoid, ecef2geodetic, geodetic2ecef};

/// The ENU frame at `[lon, lat]` degrees, height 0 on WGS84.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnuFrame {
    /// The origin in ECEF, metres.
    origin: [f64; 3],
    /// Sine and cosine of the origin's latitude and longitude.
    lat: (f64, f64),
    lon: (f64, f64),
}

impl EnuFrame {
    /// The frame at `[lon, lat]` degrees.
    pub fn new([lon0, lat0]: [f64; 2]) -> Self {
        let (lat, lon) = (lat0.to_radians(), lon0.to_radians());
        let (x, y, z) = geodetic2ecef(lat, lon, 0.0, Ellipsoid::WGS84);
        EnuFrame { origin: [x, y, z], lat: lat.sin_cos(), lon: lon.sin_cos() }
    }

    /// ENU metres of `[lon, lat]` degrees at height `h`.
    pub fn enu_of(&self, [lon, lat]: [f64; 2], h: f64) -> [f64; 3] {
        let (x, y, z) = geodetic2ecef(lat.to_radians(), lon.to_radians(), h, Ellipsoid::WGS84);
        let (u, v, w) = (x - self.origin[0], y - self.origin[1], z - self.origin[2]);
        let ((sl, cl), (so, co)) = (self.lat, self.lon);
        let t = co * u + so * v;
        [-so * u + co * v, -sl * t + cl * w, cl * t + sl * w]
    }

    /// `[lon, lat]` degrees and height of ENU metres `q`.
    pub fn geodetic_of(&self, [e, n, up]: [f64; 3]) -> ([f64; 2], f64) {
        let ((sl, cl), (so, co)) = (self.lat, self.lon);
        let t = cl * up - sl * n;
        let (u, v, w) = (co * t - so * e, so * t + co * e, sl * up + cl * n);
        let (lat, lon, h) = ecef2geodetic(self.origin[0] + u, self.origin[1] + v, self.origin[2] + w, Ellipsoid::WGS84);
        ([lon.to_degrees(), lat.to_degrees()], h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use map_3d::{enu2geodetic, geodetic2enu};

    #[test]
    fn agrees_with_map_3d() {
        let f = EnuFrame::new([-84.3, 36.52]);
        for (lon, lat, h) in [(-84.26f64, 36.55f64, 650.0), (-84.31, 36.50, 236.0), (-84.3, 36.52, 0.0), (-83.9, 36.9, 3000.0)] {
            let (e, n, u) =
                geodetic2enu(lat.to_radians(), lon.to_radians(), h, 36.52f64.to_radians(), -84.3f64.to_radians(), 0.0, Ellipsoid::WGS84);
            let ours = f.enu_of([lon, lat], h);
            assert!((ours[0] - e).abs() < 1e-6 && (ours[1] - n).abs() < 1e-6 && (ours[2] - u).abs() < 1e-6, "{ours:?} vs {e} {n} {u}");
            let (la, lo, hh) = enu2geodetic(e, n, u, 36.52f64.to_radians(), -84.3f64.to_radians(), 0.0, Ellipsoid::WGS84);
            let (m, back) = f.geodetic_of([e, n, u]);
            assert!((m[0] - lo.to_degrees()).abs() < 1e-11 && (m[1] - la.to_degrees()).abs() < 1e-11 && (back - hh).abs() < 1e-6);
            assert!((m[0] - lon).abs() < 1e-11 && (m[1] - lat).abs() < 1e-11 && (back - h).abs() < 1e-6);
        }
    }
}
