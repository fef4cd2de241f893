//! Gimbal orientations as MAVLink mount angles (`DO_MOUNT_CONTROL`): the
//! camera's attitude in the body frame as yaw–pitch–roll Euler angles.

use super::Orientation;
use nalgebra::{Matrix3, Vector3};

/// The orientation `o` as MAVLink mount angles `[pitch, roll, yaw]` in
/// degrees: the camera's attitude in the body frame (x forward, y right,
/// z down) as yaw–pitch–roll Euler angles `R = R_z(yaw) R_y(pitch) R_x(roll)`
/// of a camera whose optical axis is its x axis and whose image right is its
/// y axis. Pitch is −90° straight down, yaw positive to the right, roll
/// turns the image about the optical axis. The optical axis is our line of
/// sight `(sin θ, cos θ sin φ, cos θ cos φ)` and the image's right is our
/// sensor's width axis, so the same footprint results.
///
/// # Examples
///
/// ```
/// use stepstare::geometry::{Orientation, mount_angles};
///
/// let [pitch, roll, yaw] = mount_angles(Orientation { pitch: 0.0, roll: 0.0 });
/// assert!((pitch + 90.0).abs() < 1e-9); // nadir
/// let [pitch, _, yaw] = mount_angles(Orientation { pitch: 0.0, roll: 30f64.to_radians() });
/// assert!((pitch + 60.0).abs() < 1e-9 && (yaw - 90.0).abs() < 1e-9); // 30° to the right
/// ```
pub fn mount_angles(o: Orientation) -> [f64; 3] {
    mount_angles_of(&o.rotation())
}

/// [`mount_angles`] of any camera: `r`'s columns are its height axis,
/// width axis and boresight in the body frame (as
/// [`GimbalKind::rotation`](super::GimbalKind::rotation) gives them).
pub fn mount_angles_of(r: &Matrix3<f64>) -> [f64; 3] {
    let los = r * Vector3::new(0.0, 0.0, 1.0);
    let right = r * Vector3::new(0.0, 1.0, 0.0);
    let pitch = (-los.z).clamp(-1.0, 1.0).asin();
    // At nadir the yaw is free: take the one that needs no roll for our
    // sensor's width axis.
    let yaw = if los.x.hypot(los.y) < 1e-12 { right.y.atan2(right.x) - std::f64::consts::FRAC_PI_2 } else { los.y.atan2(los.x) };
    let a = rz(yaw) * ry(pitch);
    let local = a.transpose() * right;
    let roll = local.z.atan2(local.y);
    [pitch.to_degrees(), roll.to_degrees(), yaw.to_degrees()]
}

/// `R_z(a)`: yaw to the right (body z points down).
fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// `R_y(a)`: pitch, positive raising the x axis (towards −z).
fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// `R_x(a)`: roll about the optical axis.
fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// The camera attitude that [`mount_angles`] describes, `R_z R_y R_x`
/// (degrees in): for checking the conversion.
pub fn mount_rotation([pitch, roll, yaw]: [f64; 3]) -> Matrix3<f64> {
    rz(yaw.to_radians()) * ry(pitch.to_radians()) * rx(roll.to_radians())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mount_angles_rebuild_our_line_of_sight_and_image_axes() {
        for &(p, r) in &[(0.0, 0.0), (0.3, -0.2), (-0.7, 0.5), (0.9, 1.1), (-1.2, -0.9), (0.0, 0.4), (0.5, 0.0)] {
            let o = Orientation { pitch: p, roll: r };
            let ours = o.rotation();
            let theirs = mount_rotation(mount_angles(o));
            // Their x (optical axis) is our z; their y (image right) is our y.
            let (los, right) = (ours * Vector3::z(), ours * Vector3::y());
            assert!((theirs * Vector3::x() - los).norm() < 1e-9, "{p} {r}: axis");
            assert!((theirs * Vector3::y() - right).norm() < 1e-9, "{p} {r}: image right");
        }
    }
}
