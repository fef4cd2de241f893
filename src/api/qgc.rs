//! A plan as a QGroundControl `.plan` mission (the file PX4 and ArduPilot
//! ground stations and MAVSDK's importer read), so the scan can be flown.
//!
//! Items, all `SimpleItem`s: a `NAV_WAYPOINT` (16) where the scan starts at
//! the platform's altitude (frame 3, altitude relative to home, the ground
//! taken to be at home altitude); then per stare in visiting order the
//! pointing command, a `CONDITION_DELAY` (112) for the schedule's step +
//! settle before the capture, and `IMAGE_START_CAPTURE` (2000, one image),
//! with a delay of one exposure after each capture (with a timing model);
//! for a moving platform a `NAV_WAYPOINT` where the scan ends; then
//! `DO_SET_ROI_NONE` (197). The delays add up to the scan time.
//!
//! Pointing `roi_location` (default) is `DO_SET_ROI_LOCATION` (195) at the
//! ground point on the cell's line of sight, seen from where the platform
//! is at that stare: any gimbal the autopilot drives can follow it, and
//! tracking a ground point also compensates the motion during the stare.
//! `mount_control` is `DO_MOUNT_CONTROL` (205) with the cell's orientation as
//! MAVLink mount Euler angles (see [`mount_angles`]). Only a roll/pitch
//! gimbal reproduces our footprints exactly: a pan/tilt gimbal pointed at
//! the same ground point sees the image turned about the line of sight.

use super::dto::Pointing;
use super::{ApiError, Planned};
use crate::geometry::{Orientation, Platform};
use nalgebra::{Matrix3, Vector3};
use serde_json::{Value, json};

/// `MAV_CMD` numbers used.
mod cmd {
    pub const NAV_WAYPOINT: u32 = 16;
    pub const CONDITION_DELAY: u32 = 112;
    pub const DO_SET_ROI_LOCATION: u32 = 195;
    pub const DO_SET_ROI_NONE: u32 = 197;
    pub const DO_MOUNT_CONTROL: u32 = 205;
    pub const IMAGE_START_CAPTURE: u32 = 2000;
}

/// `MAV_FRAME_MISSION`: the item has no position.
const FRAME_MISSION: u32 = 2;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT`: latitude, longitude, altitude above home.
const FRAME_RELATIVE_ALT: u32 = 3;
/// `MAV_MOUNT_MODE_MAVLINK_TARGETING`.
const MOUNT_MODE_TARGETING: f64 = 2.0;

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
/// use stepstare::api::qgc::mount_angles;
/// use stepstare::geometry::Orientation;
///
/// let [pitch, roll, yaw] = mount_angles(Orientation { pitch: 0.0, roll: 0.0 });
/// assert!((pitch + 90.0).abs() < 1e-9); // nadir
/// let [pitch, _, yaw] = mount_angles(Orientation { pitch: 0.0, roll: 30f64.to_radians() });
/// assert!((pitch + 60.0).abs() < 1e-9 && (yaw - 90.0).abs() < 1e-9); // 30° to the right
/// ```
pub fn mount_angles(o: Orientation) -> [f64; 3] {
    let r = o.rotation();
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

fn item(id: usize, command: u32, frame: u32, params: [Option<f64>; 7]) -> Value {
    json!({"type": "SimpleItem", "autoContinue": true, "command": command, "doJumpId": id, "frame": frame, "params": params})
}

/// The `.plan` file of `planned` (a geodetic platform is needed).
pub fn plan_file(planned: &Planned, pointing: Pointing) -> Result<Value, ApiError> {
    let Some(plane) = planned.plane.as_ref() else { return Err(super::plan::needs_wgs84(super::dto::OutputFormat::QgcPlan)) };
    let platform = *planned.scene.platform();
    let h = platform.altitude;
    let latlon = |p: [f64; 2]| {
        let g = plane.to_wgs84(p);
        (g[1], g[0])
    };
    let finite = |v: f64| if v.is_finite() { Ok(v) } else { Err(ApiError::Internal("a non-finite number in the mission".into())) };
    let n = planned.coverage.cells.len();
    let order: Vec<usize> = planned.path.as_ref().map_or_else(|| (0..n).collect(), |p| p.order.clone());
    let mut items = Vec::new();
    let mut push = |command: u32, frame: u32, params: [Option<f64>; 7]| {
        items.push(item(items.len() + 1, command, frame, params));
    };
    let (lat0, lon0) = latlon(platform.position);
    push(cmd::NAV_WAYPOINT, FRAME_RELATIVE_ALT, [Some(0.0), Some(0.0), Some(0.0), None, Some(lat0), Some(lon0), Some(h)]);
    let schedule = planned.schedule.as_ref();
    let exposure = planned.timing.map_or(0.0, |t| t.exposure);
    let start_of = |i: usize| schedule.map(|s| s.time[i] - exposure / 2.0);
    for (k, &i) in order.iter().enumerate() {
        // Wait out the previous stare's exposure before turning the gimbal.
        if k > 0 && schedule.is_some() && exposure > 0.0 {
            push(cmd::CONDITION_DELAY, FRAME_MISSION, [Some(exposure), None, None, None, None, None, None]);
        }
        let o = planned.coverage.cells[i].orientation;
        match pointing {
            Pointing::RoiLocation => {
                let pf = Platform { position: planned.platform_at(i), ..platform };
                let ground = pf
                    .sphere_to_local(o.pitch, o.roll)
                    .map(|l| pf.to_world(l))
                    .ok_or_else(|| ApiError::Internal("a cell's line of sight misses the ground".into()))?;
                let (lat, lon) = latlon(ground);
                push(
                    cmd::DO_SET_ROI_LOCATION,
                    FRAME_RELATIVE_ALT,
                    [Some(0.0), None, None, None, Some(finite(lat)?), Some(finite(lon)?), Some(0.0)],
                );
            }
            Pointing::MountControl => {
                let [p, r, y] = mount_angles(o);
                push(cmd::DO_MOUNT_CONTROL, FRAME_MISSION, [Some(p), Some(r), Some(y), None, None, None, Some(MOUNT_MODE_TARGETING)]);
            }
        }
        // The step and the settling before the capture (the schedule's; at
        // time 0 the gimbal rests on the first cell, settled).
        if k > 0
            && let (Some(now), Some(before)) = (start_of(i), start_of(order[k - 1]))
        {
            push(cmd::CONDITION_DELAY, FRAME_MISSION, [Some(finite(now - before - exposure)?), None, None, None, None, None, None]);
        }
        push(cmd::IMAGE_START_CAPTURE, FRAME_MISSION, [Some(0.0), Some(0.0), Some(1.0), None, None, None, None]);
    }
    if schedule.is_some() && exposure > 0.0 && !order.is_empty() {
        push(cmd::CONDITION_DELAY, FRAME_MISSION, [Some(exposure), None, None, None, None, None, None]);
    }
    let mut cruise = 15.0;
    if let (Some(v), Some(s)) = (planned.velocity, schedule) {
        // Fly the track the plan assumed: on to where the scan ends.
        cruise = v[0].hypot(v[1]);
        let end = [platform.position[0] + v[0] * s.scan_time, platform.position[1] + v[1] * s.scan_time];
        let (lat, lon) = latlon(end);
        push(
            cmd::NAV_WAYPOINT,
            FRAME_RELATIVE_ALT,
            [Some(0.0), Some(0.0), Some(0.0), None, Some(finite(lat)?), Some(finite(lon)?), Some(h)],
        );
    }
    push(cmd::DO_SET_ROI_NONE, FRAME_MISSION, [Some(0.0), None, None, None, None, None, None]);
    Ok(json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "stepstare",
        "mission": {
            "version": 2,
            "firmwareType": 12,
            "vehicleType": 1,
            "cruiseSpeed": cruise,
            "hoverSpeed": 5.0,
            "plannedHomePosition": [lat0, lon0, 0.0],
            "items": items,
        },
        "geoFence": {"version": 2, "circles": [], "polygons": []},
        "rallyPoints": {"version": 2, "points": []},
    }))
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
