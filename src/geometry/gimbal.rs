//! Gimbal orientations and limits, and the horizon test every footprint
//! passes.

use nalgebra::{Matrix3, Vector3};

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
    /// `[min, max]` yaw (`yaw_pitch` only); a range of a full turn or
    /// more is continuous.
    pub yaw: [f64; 2],
}

impl Default for GimbalLimits {
    fn default() -> Self {
        let q = std::f64::consts::FRAC_PI_2;
        GimbalLimits { pitch: [-q, q], roll: [-q, q], yaw: [-2.0 * q, 2.0 * q] }
    }
}

impl GimbalLimits {
    /// Whether `o` lies within both ranges (pitch and roll).
    pub fn contains(&self, o: Orientation) -> bool {
        o.pitch >= self.pitch[0] && o.pitch <= self.pitch[1] && o.roll >= self.roll[0] && o.roll <= self.roll[1]
    }

    /// Whether the yaw range is a full turn or more: yaw then wraps.
    pub fn yaw_continuous(&self) -> bool {
        self.yaw[1] - self.yaw[0] >= std::f64::consts::TAU - 1e-9
    }

    /// Whether the yaw `y` lies within the yaw range (anywhere, when the
    /// range is continuous).
    pub fn contains_yaw(&self, y: f64) -> bool {
        self.yaw_continuous() || (y >= self.yaw[0] && y <= self.yaw[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
