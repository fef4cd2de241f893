//! The platform: its pose, the body-aligned ground frame, the virtual
//! scanning sphere seen from it, footprints, and where it is during a scan.

use super::{Camera, Orientation, meets_ground};
use nalgebra::Matrix3;

/// The platform: nadir position in world metres, altitude above the ground
/// and heading clockwise from north (radians). It does not move during a scan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Platform {
    /// Nadir point `(x, y)` in `W`.
    pub position: [f64; 2],
    /// Height above the ground plane, metres, > 0.
    pub altitude: f64,
    /// Heading, radians clockwise from north.
    pub heading: f64,
}

impl Platform {
    /// The paper's Sec. 5.1 platform: at the origin, h = 5000 m, heading 20°.
    pub fn table1() -> Self {
        Platform { position: [0.0, 0.0], altitude: 5000.0, heading: 20f64.to_radians() }
    }

    /// World point → body-aligned ground offsets `(a, b)`: `a` forward along
    /// `X_b`, `b` to the right along `Y_b`, from the nadir point.
    pub fn to_local(&self, p: [f64; 2]) -> [f64; 2] {
        self.local_frame()(p)
    }

    /// [`Platform::to_local`] with the heading's sine and cosine taken
    /// once, for transforming many points.
    pub fn local_frame(&self) -> impl Fn([f64; 2]) -> [f64; 2] + Copy + use<> {
        let (s, c) = self.heading.sin_cos();
        let o = self.position;
        move |p: [f64; 2]| {
            let (dx, dy) = (p[0] - o[0], p[1] - o[1]);
            [dx * s + dy * c, dx * c - dy * s]
        }
    }

    /// Body-aligned ground offsets `(a, b)` → world point.
    pub fn to_world(&self, l: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.heading.sin_cos();
        [self.position[0] + l[0] * s + l[1] * c, self.position[1] + l[0] * c - l[1] * s]
    }

    /// Latitude and longitude on the VSS of a ground point given in local
    /// offsets (Eq. A4): `lat = atan2(a, sqrt(b² + h²))`, `lon = atan2(b, h)`.
    pub fn local_to_sphere(&self, l: [f64; 2]) -> (f64, f64) {
        let h = self.altitude;
        (l[0].atan2(l[1].hypot(h)), l[1].atan2(h))
    }

    /// Ground point (local offsets) seen along VSS direction `(lat, lon)`;
    /// `None` when the direction does not meet the ground.
    pub fn sphere_to_local(&self, lat: f64, lon: f64) -> Option<[f64; 2]> {
        let (sl, cl) = lat.sin_cos();
        let (so, co) = lon.sin_cos();
        let dz = cl * co;
        if dz <= 0.0 {
            return None;
        }
        let t = self.altitude / dz;
        Some([t * sl, t * cl * so])
    }

    /// The platform at `t` seconds into a scan, moving at the ground
    /// velocity `velocity` (m/s, east and north) with altitude and heading
    /// held (docs/geometry.md, "Time").
    pub fn moved(&self, velocity: [f64; 2], t: f64) -> Platform {
        Platform { position: [self.position[0] + velocity[0] * t, self.position[1] + velocity[1] * t], ..*self }
    }

    /// The world point where the boresight of a camera turned by `r`
    /// (columns as [`GimbalKind::rotation`](super::GimbalKind::rotation)
    /// gives them) meets the ground, or `None` when it does not.
    pub fn sight_point(&self, r: &Matrix3<f64>) -> Option<[f64; 2]> {
        let d = r.column(2).into_owned();
        meets_ground(&d).then(|| self.to_world([self.altitude * d.x / d.z, self.altitude * d.y / d.z]))
    }

    /// Ground footprint of `o` in world coordinates, counter-clockwise, or
    /// `None` when a corner ray does not [meet the ground](meets_ground).
    ///
    /// # Examples
    ///
    /// ```
    /// use stepstare::geometry::{Camera, Orientation, Platform};
    ///
    /// // The paper's camera at 5 km, looking straight down: 768 m across
    /// // track by 576 m along it (docs/geometry.md).
    /// let pf = Platform { position: [0.0, 0.0], altitude: 5000.0, heading: 0.0 };
    /// let fp = pf.footprint(&Camera::table1(), Orientation { pitch: 0.0, roll: 0.0 }).unwrap();
    /// assert!((fp[0][0] - fp[1][0] - 768.0).abs() < 1e-9); // east-west side
    /// assert!((fp[0][1] - fp[3][1] - 576.0).abs() < 1e-9); // north-south side
    /// // Rolled 89°, the view reaches past the horizon: no footprint.
    /// assert!(pf.footprint(&Camera::table1(), Orientation { pitch: 0.0, roll: 89f64.to_radians() }).is_none());
    /// ```
    pub fn footprint(&self, camera: &Camera, o: Orientation) -> Option<[[f64; 2]; 4]> {
        self.footprint_rotated(camera, &o.rotation())
    }

    /// [`Platform::footprint`] of a camera turned by `r` (columns: its
    /// height axis, width axis and boresight in the body frame, as
    /// [`GimbalKind::rotation`](super::GimbalKind::rotation) gives them).
    pub fn footprint_rotated(&self, camera: &Camera, r: &Matrix3<f64>) -> Option<[[f64; 2]; 4]> {
        let mut out = [[0.0; 2]; 4];
        for (slot, c) in out.iter_mut().zip(camera.sensor_corners()) {
            let d = r * c;
            if !meets_ground(&d) {
                return None;
            }
            let t = self.altitude / d.z;
            let p = self.to_world([t * d.x, t * d.y]);
            if !(p[0].is_finite() && p[1].is_finite()) {
                return None;
            }
            *slot = p;
        }
        Some(out)
    }
}

/// The centre of a footprint: the mean of its corners (where a map or a
/// picture marks the stare, and where its path passes).
pub fn footprint_centre(f: &[[f64; 2]; 4]) -> [f64; 2] {
    [f.iter().map(|p| p[0]).sum::<f64>() / 4.0, f.iter().map(|p| p[1]).sum::<f64>() / 4.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn nadir_footprint_is_768_by_576() {
        let cam = Camera::table1();
        let pf = Platform { heading: 0.0, ..Platform::table1() };
        let fp = pf.footprint(&cam, Orientation { pitch: 0.0, roll: 0.0 }).unwrap();
        let xs: Vec<f64> = fp.iter().map(|p| p[0]).collect();
        let ys: Vec<f64> = fp.iter().map(|p| p[1]).collect();
        let w = xs.iter().cloned().fold(f64::MIN, f64::max) - xs.iter().cloned().fold(f64::MAX, f64::min);
        let h = ys.iter().cloned().fold(f64::MIN, f64::max) - ys.iter().cloned().fold(f64::MAX, f64::min);
        assert!(close(w, 768.0, 1e-9), "across track {w}");
        assert!(close(h, 576.0, 1e-9), "along track {h}");
        // Counter-clockwise: positive shoelace area.
        let area: f64 = (0..4).map(|i| fp[i][0] * fp[(i + 1) % 4][1] - fp[(i + 1) % 4][0] * fp[i][1]).sum::<f64>() / 2.0;
        assert!(close(area, 768.0 * 576.0, 1e-6));
    }

    #[test]
    fn positive_roll_is_right_and_positive_pitch_is_forward() {
        let cam = Camera::table1();
        let pf = Platform::table1();
        let (s, c) = pf.heading.sin_cos();
        let fwd = [s, c];
        let right = [c, -s];
        let dot = |p: [f64; 2], d: [f64; 2]| p[0] * d[0] + p[1] * d[1];
        let rolled = footprint_centre(&pf.footprint(&cam, Orientation { pitch: 0.0, roll: 0.3 }).unwrap());
        assert!(dot(rolled, right) > 1000.0 && dot(rolled, fwd).abs() < 1e-6);
        let pitched = footprint_centre(&pf.footprint(&cam, Orientation { pitch: 0.3, roll: 0.0 }).unwrap());
        assert!(dot(pitched, fwd) > 1000.0 && dot(pitched, right).abs() < 1e-6);
    }

    #[test]
    fn sphere_round_trips() {
        let pf = Platform { position: [120.0, -40.0], altitude: 3000.0, heading: 1.1 };
        for &p in &[[0.0, 0.0], [5000.0, -2000.0], [-300.0, 7000.0], [1e-3, 2e-3]] {
            let l = pf.to_local(p);
            let back = pf.to_world(l);
            assert!(close(back[0], p[0], 1e-9) && close(back[1], p[1], 1e-9));
            let (lat, lon) = pf.local_to_sphere(l);
            let l2 = pf.sphere_to_local(lat, lon).unwrap();
            assert!(close(l2[0], l[0], 1e-8) && close(l2[1], l[1], 1e-8), "{l:?} {l2:?}");
        }
        assert!(pf.sphere_to_local(0.0, std::f64::consts::FRAC_PI_2 + 0.01).is_none());
    }

    #[test]
    fn latitude_is_pitch_and_longitude_is_roll() {
        let cam = Camera::table1();
        let pf = Platform::table1();
        let o = Orientation { pitch: 0.4, roll: -0.25 };
        let los = o.line_of_sight();
        let lat = los.x.asin();
        let lon = los.y.atan2(los.z);
        assert!(close(lat, 0.4, 1e-15) && close(lon, -0.25, 1e-15));
        // Footprint corners sit at the Eq. 11 corner latitudes and ±g/2 in roll.
        let fp = pf.footprint(&cam, o).unwrap();
        let mid_n = 0.4 + cam.fov_pitch() / 2.0;
        let (lat0, lon0) = pf.local_to_sphere(pf.to_local(fp[0]));
        let (lat1, lon1) = pf.local_to_sphere(pf.to_local(fp[1]));
        assert!(close(lat0, cam.corner_latitude(mid_n), 1e-12));
        assert!(close(lat1, cam.corner_latitude(mid_n), 1e-12));
        assert!(close(lon0 - lon1, cam.zonal_step(lat0), 1e-12));
        assert!(close(lon0 + 0.25, cam.side_half_width(0.4, lat0), 1e-12));
    }
}
