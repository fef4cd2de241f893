//! Frames, camera model, footprints and the virtual scanning sphere (VSS).
//!
//! Everything here follows `shared/docs/geometry.md`: world `W` is local ENU
//! (x east, y north, z up), the body frame `B` has `X_b` forward along the
//! heading, `Y_b` to the right and `Z_b` down. The roll gimbal (outer axis)
//! turns about `X_b`, the pitch gimbal (inner axis) about the rolled `Y` axis,
//! and `R = R_x(roll) * R_y(pitch)` maps camera-frame vectors to `B`.
//!
//! On the VSS a direction `q` in `B` has latitude `asin(q_x)` (= pitch) and
//! longitude `atan2(q_y, q_z)` (= roll), paper Eq. A4. All angles are radians
//! and all lengths metres inside the library; the API converts at its edge.

mod clip;
mod cover;
mod geodetic;
mod input;
mod region;
mod region_checks;
mod roi;

pub use clip::{CIRCLE_SEGMENTS, RATE_CHUNK, RoiClipper, circumscribed, ring, roi_polygon};
pub use cover::ConvexCover;
pub(crate) use cover::split as split_by_line;
pub use geodetic::{LocalPlane, check_lon_lat};
pub use input::{FieldError, MAX_COORDINATE_M};
pub(crate) use input::{bbox, boxes_meet, signed_area};
pub use region::{Part, PolygonShape, Region};
pub use region_checks::MAX_REGION_VERTICES;
pub use roi::{Roi, RoiShape, validate_roi};

use nalgebra::{Matrix3, Vector3};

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

/// Two-axis gimbal orientation: pitch (inner axis, latitude on the VSS) and
/// roll (outer axis, longitude on the VSS), in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orientation {
    /// Pitch: positive turns the line of sight forward.
    pub pitch: f64,
    /// Roll: positive turns the line of sight to the right of the heading.
    pub roll: f64,
}

impl Orientation {
    /// Rotation `R = R_x(roll) R_y(pitch)` from the camera (pitch) frame to `B`.
    pub fn rotation(&self) -> Matrix3<f64> {
        let (st, ct) = self.pitch.sin_cos();
        let (sp, cp) = self.roll.sin_cos();
        let ry = Matrix3::new(ct, 0.0, st, 0.0, 1.0, 0.0, -st, 0.0, ct);
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cp, sp, 0.0, -sp, cp);
        rx * ry
    }

    /// Unit line of sight in `B`: `(sin θ, cos θ sin φ, cos θ cos φ)`.
    pub fn line_of_sight(&self) -> Vector3<f64> {
        self.rotation() * Vector3::new(0.0, 0.0, 1.0)
    }
}

/// How far below the horizon a sensor corner's ray must point, as the
/// fraction `d_z / |d|` of the ray (about the sine of its depression), for
/// the footprint to count as bounded: the one horizon test of the planners,
/// the footprints and the checks of every plan. Closer to the horizon a
/// footprint would reach out a billion altitudes.
pub const HORIZON_TOLERANCE: f64 = 1e-9;

/// Whether the ray `d` (body frame, `z` down) meets the ground by
/// [`HORIZON_TOLERANCE`].
#[inline]
pub fn meets_ground(d: &Vector3<f64>) -> bool {
    d.z > HORIZON_TOLERANCE * d.norm()
}

/// Allowed gimbal ranges in radians, inclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GimbalLimits {
    /// `[min, max]` pitch.
    pub pitch: [f64; 2],
    /// `[min, max]` roll.
    pub roll: [f64; 2],
}

impl Default for GimbalLimits {
    fn default() -> Self {
        let q = std::f64::consts::FRAC_PI_2;
        GimbalLimits { pitch: [-q, q], roll: [-q, q] }
    }
}

impl GimbalLimits {
    /// Whether `o` lies within both ranges.
    pub fn contains(&self, o: Orientation) -> bool {
        o.pitch >= self.pitch[0] && o.pitch <= self.pitch[1] && o.roll >= self.roll[0] && o.roll <= self.roll[1]
    }
}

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
        let (s, c) = self.heading.sin_cos();
        let (dx, dy) = (p[0] - self.position[0], p[1] - self.position[1]);
        [dx * s + dy * c, dx * c - dy * s]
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

    /// Ground footprint of `o` in world coordinates, counter-clockwise, or
    /// `None` when a corner ray does not [meet the ground](meets_ground).
    ///
    /// # Examples
    ///
    /// ```
    /// use stepstare::geometry::{Camera, Orientation, Platform};
    ///
    /// // The paper's camera at 5 km, looking straight down: 768 m across
    /// // track by 576 m along it (geometry.md).
    /// let pf = Platform { position: [0.0, 0.0], altitude: 5000.0, heading: 0.0 };
    /// let fp = pf.footprint(&Camera::table1(), Orientation { pitch: 0.0, roll: 0.0 }).unwrap();
    /// assert!((fp[0][0] - fp[1][0] - 768.0).abs() < 1e-9); // east-west side
    /// assert!((fp[0][1] - fp[3][1] - 576.0).abs() < 1e-9); // north-south side
    /// // Rolled 89°, the view reaches past the horizon: no footprint.
    /// assert!(pf.footprint(&Camera::table1(), Orientation { pitch: 0.0, roll: 89f64.to_radians() }).is_none());
    /// ```
    pub fn footprint(&self, camera: &Camera, o: Orientation) -> Option<[[f64; 2]; 4]> {
        let r = o.rotation();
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

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn line_of_sight_matches_contract_formula() {
        for &(t, p) in &[(0.3, -0.2), (-1.0, 0.7), (0.0, 0.0), (0.9, 1.2)] {
            let o = Orientation { pitch: t, roll: p };
            let los = o.line_of_sight();
            let want = Vector3::new(t.sin(), t.cos() * p.sin(), t.cos() * p.cos());
            assert!((los - want).norm() < 1e-15, "{los:?} vs {want:?}");
            // The contract's note: R_x(φ) is nalgebra's rotation by −φ about x.
            let na =
                nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), -p) * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), t);
            assert!((na.matrix() - o.rotation()).norm() < 1e-14);
        }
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

    fn centroid(fp: &[[f64; 2]; 4]) -> [f64; 2] {
        [fp.iter().map(|p| p[0]).sum::<f64>() / 4.0, fp.iter().map(|p| p[1]).sum::<f64>() / 4.0]
    }

    #[test]
    fn positive_roll_is_right_and_positive_pitch_is_forward() {
        let cam = Camera::table1();
        let pf = Platform::table1();
        let (s, c) = pf.heading.sin_cos();
        let fwd = [s, c];
        let right = [c, -s];
        let dot = |p: [f64; 2], d: [f64; 2]| p[0] * d[0] + p[1] * d[1];
        let rolled = centroid(&pf.footprint(&cam, Orientation { pitch: 0.0, roll: 0.3 }).unwrap());
        assert!(dot(rolled, right) > 1000.0 && dot(rolled, fwd).abs() < 1e-6);
        let pitched = centroid(&pf.footprint(&cam, Orientation { pitch: 0.3, roll: 0.0 }).unwrap());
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

    #[test]
    fn side_edge_is_never_inside_the_half_step() {
        // geometry.md, reading 2: between its corners a side edge lies at or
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
        assert!(close(r, 6666.666666, 1e-3), "{r}");
        assert!(resolution_radius(&Camera::table1(), 5000.0, 1.0).is_none());
    }
}
