//! The camera: a pinhole with a rectangular sensor, its virtual scanning
//! sphere and the relations of the paper's Sec. 4 that depend on it alone.

use nalgebra::Vector3;

/// A pinhole camera with a rectangular sensor (paper Table 1 and Eq. 6).
///
/// The sensor's width (`pixels_x` pixels, `l_x`) spans the roll direction and
/// its height (`pixels_y`, `l_y`) the pitch direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Focal length in metres.
    pub focal_length: f64,
    /// Pixel pitch in metres.
    pub pixel_size: f64,
    /// Pixels along the sensor width (roll direction).
    pub pixels_x: u32,
    /// Pixels along the sensor height (pitch direction).
    pub pixels_y: u32,
}

impl Camera {
    /// The paper's Table 1 camera: f = 50 mm, 12 µm pixels, 640 × 480.
    pub fn table1() -> Self {
        Camera { focal_length: 0.050, pixel_size: 12e-6, pixels_x: 640, pixels_y: 480 }
    }

    /// Sensor width `l_x` in metres.
    pub fn width(&self) -> f64 {
        f64::from(self.pixels_x) * self.pixel_size
    }

    /// Sensor height `l_y` in metres.
    pub fn height(&self) -> f64 {
        f64::from(self.pixels_y) * self.pixel_size
    }

    /// Radius of the virtual scanning sphere, `sqrt(f² + (l_x/2)² + (l_y/2)²)` (Eq. 6).
    pub fn vss_radius(&self) -> f64 {
        let (hx, hy) = (self.width() / 2.0, self.height() / 2.0);
        (self.focal_length * self.focal_length + hx * hx + hy * hy).sqrt()
    }

    /// Field of view along pitch, `θ_y = 2 atan(l_y / 2f)` (Eq. 15d).
    pub fn fov_pitch(&self) -> f64 {
        2.0 * (self.height() / (2.0 * self.focal_length)).atan()
    }

    /// Field of view along roll, `θ_x = 2 atan(l_x / 2f)`.
    pub fn fov_roll(&self) -> f64 {
        2.0 * (self.width() / (2.0 * self.focal_length)).atan()
    }

    /// The ratio `sqrt(r² − (l_x/2)²) / r` of Eq. 11 that maps the latitude of
    /// a base edge's midpoint to the latitude of its corners.
    pub fn corner_ratio(&self) -> f64 {
        let r = self.vss_radius();
        let hx = self.width() / 2.0;
        (r * r - hx * hx).sqrt() / r
    }

    /// Latitude of a sensor corner whose base-edge midpoint is at latitude
    /// `mid_lat`: `sin θ_c = sin θ_mx · sqrt(r² − (l_x/2)²) / r` (Eq. 11).
    pub fn corner_latitude(&self, mid_lat: f64) -> f64 {
        (mid_lat.sin() * self.corner_ratio()).asin()
    }

    /// Longitude span of a chord of length `l_x` on the parallel at
    /// `lat`: `g(θ) = arccos(1 − l_x² / (2 (r cos θ)²))` (Eq. 9c).
    ///
    /// It is the roll step between adjacent cameras of a zone whose corners
    /// meet on that parallel.
    ///
    /// # Examples
    ///
    /// ```
    /// use stepstare::geometry::Camera;
    ///
    /// let cam = Camera::table1();
    /// // On the equator the step is the chord angle of the sensor's width.
    /// let g0 = cam.zonal_step(0.0);
    /// assert!((g0 - 2.0 * (cam.width() / (2.0 * cam.vss_radius())).asin()).abs() < 1e-15);
    /// // Towards the poles the parallels shrink and the step grows (Eq. 9c).
    /// assert!(cam.zonal_step(0.8) > g0);
    /// ```
    ///
    /// Computed as `2 asin(l_x / (2 r cos θ))`, which is the same angle
    /// without the cancellation of `1 − small` near the equator.
    pub fn zonal_step(&self, lat: f64) -> f64 {
        let s = self.width() / (2.0 * self.vss_radius() * lat.cos());
        2.0 * s.min(1.0).asin()
    }

    /// The four sensor corners in the pitch-gimbal frame, `(±l_y/2, ±l_x/2, f)`,
    /// ordered so that their ground images run counter-clockwise seen from above.
    pub fn sensor_corners(&self) -> [Vector3<f64>; 4] {
        let (hx, hy, f) = (self.width() / 2.0, self.height() / 2.0, self.focal_length);
        [Vector3::new(hy, hx, f), Vector3::new(hy, -hx, f), Vector3::new(-hy, -hx, f), Vector3::new(-hy, hx, f)]
    }

    /// Exact angular half-width of a sensor at pitch `pitch` on the parallel
    /// `lat`: the longitude offset, from the camera's roll, of its outer side
    /// edge (a great-circle arc) at that latitude.
    ///
    /// The side edge lies in the plane with normal `R_y(pitch) (0, f, −l_x/2)`;
    /// solving `n · q = 0` for the longitude of `q` at latitude `lat` gives
    /// `β + asin(w sin(pitch) tan(lat) / ρ)` with `w = l_x/2`,
    /// `ρ = sqrt(f² + w² cos² pitch)`, `β = atan2(w cos pitch, f)`. At the
    /// corner latitudes it equals `g(θ_c)/2`; between them it is never below
    /// `g(lat)/2`, which is why the paper's Step 3 formula is conservative.
    pub fn side_half_width(&self, pitch: f64, lat: f64) -> f64 {
        let w = self.width() / 2.0;
        let f = self.focal_length;
        let (sp, cp) = pitch.sin_cos();
        let rho = (f * f + w * w * cp * cp).sqrt();
        let beta = (w * cp).atan2(f);
        beta + (w * sp * lat.tan() / rho).clamp(-1.0, 1.0).asin()
    }
}

/// Radius of the resolution disk `S_M` around the nadir point (paper Eq. 39):
/// `h sqrt((f · SR / (b · h))² − 1)`, the ground distance within which the
/// line of sight's ground sample distance stays below `threshold` metres.
/// `None` when even the nadir GSD exceeds the threshold.
pub fn resolution_radius(camera: &Camera, altitude: f64, threshold: f64) -> Option<f64> {
    let ratio = camera.focal_length * threshold / (camera.pixel_size * altitude);
    (ratio >= 1.0).then(|| altitude * (ratio * ratio - 1.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn side_edge_is_never_inside_the_half_step() {
        // docs/geometry.md, reading 2: between its corners a side edge lies at or
        // beyond g(θ)/2 from the camera's roll.
        let cam = Camera::table1();
        for i in -40..=40 {
            let pitch = f64::from(i) * 0.035;
            let lo = cam.corner_latitude(pitch - cam.fov_pitch() / 2.0);
            let hi = cam.corner_latitude(pitch + cam.fov_pitch() / 2.0);
            for j in 0..=50 {
                let lat = lo + (hi - lo) * f64::from(j) / 50.0;
                assert!(cam.side_half_width(pitch, lat) >= cam.zonal_step(lat) / 2.0 - 1e-15, "pitch {pitch} lat {lat}");
            }
        }
    }

    #[test]
    fn resolution_disk_of_table1() {
        let r = resolution_radius(&Camera::table1(), 5000.0, 2.0).unwrap();
        assert!((r - 6666.666666).abs() <= 1e-3, "{r}");
        assert!(resolution_radius(&Camera::table1(), 5000.0, 1.0).is_none());
    }
}
