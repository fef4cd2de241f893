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
//! MAVLink mount Euler angles of the camera the plan assumes (see
//! [`mount_angles_of`]); `gimbal_manager` (a `yaw_pitch` gimbal's) is
//! `DO_GIMBAL_MANAGER_PITCHYAW` (1000, MAVLink Gimbal v2) with the cell's
//! pitch and yaw, the yaw in the vehicle's frame (flag 32), rates unset.
//! Every pointing reproduces the plan's footprints only on a gimbal of the
//! plan's kinematics: another kind pointed along the same line of sight
//! sees the image turned about it, and gaps open between the images.
//!
//! On a terrain the positions are absolute: frame 0 (`MAV_FRAME_GLOBAL`),
//! the waypoint at the camera's height and each `DO_SET_ROI_LOCATION` at
//! its aim point's height on the terrain's datum (for a stare whose line of
//! sight leaves the grid, a point on that line), and the planned home on
//! the surface under the platform. A DEM's heights are taken as above mean
//! sea level, as the autopilot reads frame 0; an inline grid's are on
//! whatever datum the caller gave.

use super::{ApiError, Planned, terrain_wgs84};
use crate::api::convert::{Output, needs_wgs84};
use crate::api::dto::{OutputFormat, Pointing, QgcGeoFence, QgcItem, QgcMission, QgcPlanFile, QgcRallyPoints};
use crate::geometry::mount_angles_of;

/// `MAV_CMD` numbers used.
mod cmd {
    pub const NAV_WAYPOINT: u32 = 16;
    pub const CONDITION_DELAY: u32 = 112;
    pub const DO_SET_ROI_LOCATION: u32 = 195;
    pub const DO_SET_ROI_NONE: u32 = 197;
    pub const DO_MOUNT_CONTROL: u32 = 205;
    pub const DO_GIMBAL_MANAGER_PITCHYAW: u32 = 1000;
    pub const IMAGE_START_CAPTURE: u32 = 2000;
}

/// `GIMBAL_MANAGER_FLAGS_YAW_IN_VEHICLE_FRAME`: the yaw is relative to the
/// vehicle's heading, as the plan's is.
const YAW_IN_VEHICLE_FRAME: f64 = 32.0;

/// `MAV_FRAME_GLOBAL`: latitude, longitude, altitude above mean sea level.
const FRAME_GLOBAL: u32 = 0;
/// `MAV_FRAME_MISSION`: the item has no position.
const FRAME_MISSION: u32 = 2;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT`: latitude, longitude, altitude above home.
const FRAME_RELATIVE_ALT: u32 = 3;
/// `MAV_MOUNT_MODE_MAVLINK_TARGETING`.
const MOUNT_MODE_TARGETING: f64 = 2.0;

fn item(id: usize, command: u32, frame: u32, params: [Option<f64>; 7]) -> QgcItem {
    QgcItem { kind: "SimpleItem".into(), auto_continue: true, command, do_jump_id: id, frame, params }
}

/// The `.plan` file of `planned`, pointing the gimbal as `out` says (a
/// geodetic platform is needed).
pub fn plan_file(planned: &Planned, out: &Output) -> Result<QgcPlanFile, ApiError> {
    let Some(plane) = out.plane.as_ref() else { return Err(needs_wgs84(OutputFormat::QgcPlan)) };
    let platform = *planned.scene.platform();
    let terrain = planned.terrain.as_ref();
    // Heights relative to home on flat ground, absolute on a terrain.
    let (frame, h, home_h) = match terrain {
        Some(t) => (FRAME_GLOBAL, t.camera[2], t.nadir_ground.unwrap_or(t.camera[2] - platform.altitude)),
        None => (FRAME_RELATIVE_ALT, platform.altitude, 0.0),
    };
    let latlon = |p: [f64; 2]| {
        let g = plane.to_wgs84(p);
        (g[1], g[0])
    };
    let finite = |v: f64| if v.is_finite() { Ok(v) } else { Err(ApiError::Internal("a non-finite number in the mission".into())) };
    let order = planned.order();
    let mut items = Vec::new();
    let mut push = |command: u32, frame: u32, params: [Option<f64>; 7]| {
        items.push(item(items.len() + 1, command, frame, params));
    };
    let (lat0, lon0) = latlon(platform.position);
    push(cmd::NAV_WAYPOINT, frame, [Some(0.0), Some(0.0), Some(0.0), None, Some(lat0), Some(lon0), Some(h)]);
    let schedule = planned.schedule.as_ref();
    let exposure = planned.timing.map_or(0.0, |t| t.exposure);
    let start_of = |i: usize| schedule.map(|s| s.time[i] - exposure / 2.0);
    for (k, &i) in order.iter().enumerate() {
        // Wait out the previous stare's exposure before turning the gimbal.
        if k > 0 && schedule.is_some() && exposure > 0.0 {
            push(cmd::CONDITION_DELAY, FRAME_MISSION, [Some(exposure), None, None, None, None, None, None]);
        }
        match out.pointing {
            Pointing::RoiLocation => {
                let missed = || ApiError::Internal("a cell's line of sight misses the ground".into());
                let (lat, lon, alt) = match terrain {
                    Some(t) => {
                        let [lon, lat, h] = t.sights.get(i).and_then(|&q| terrain_wgs84(t, out, q)).ok_or_else(missed)?;
                        (lat, lon, h)
                    }
                    None => {
                        let (lat, lon) = latlon(planned.sight(i).ok_or_else(missed)?);
                        (lat, lon, 0.0)
                    }
                };
                push(
                    cmd::DO_SET_ROI_LOCATION,
                    frame,
                    [Some(0.0), None, None, None, Some(finite(lat)?), Some(finite(lon)?), Some(finite(alt)?)],
                );
            }
            Pointing::MountControl => {
                let [p, r, y] = mount_angles_of(&planned.camera_axes(i));
                push(cmd::DO_MOUNT_CONTROL, FRAME_MISSION, [Some(p), Some(r), Some(y), None, None, None, Some(MOUNT_MODE_TARGETING)]);
            }
            Pointing::GimbalManager => {
                // Conversion checked the kind: the angles are MAVLink's pitch and yaw.
                let a = planned.angles(i);
                let (pitch, yaw) = (finite(a.pitch.to_degrees())?, finite(a.roll.to_degrees())?);
                // Rates unset (null, MAVLink's NaN): the gimbal's own; device 0: all.
                push(
                    cmd::DO_GIMBAL_MANAGER_PITCHYAW,
                    FRAME_MISSION,
                    [Some(pitch), Some(yaw), None, None, Some(YAW_IN_VEHICLE_FRAME), None, Some(0.0)],
                );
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
    if let (Some(v), Some(end)) = (planned.velocity, planned.track_end()) {
        // Fly the track the plan assumed: on to where the scan ends.
        cruise = v[0].hypot(v[1]);
        let (lat, lon) = latlon(end);
        push(cmd::NAV_WAYPOINT, frame, [Some(0.0), Some(0.0), Some(0.0), None, Some(finite(lat)?), Some(finite(lon)?), Some(h)]);
    }
    push(cmd::DO_SET_ROI_NONE, FRAME_MISSION, [Some(0.0), None, None, None, None, None, None]);
    Ok(QgcPlanFile {
        file_type: "Plan".into(),
        version: 1,
        ground_station: "stepstare".into(),
        mission: QgcMission {
            version: 2,
            firmware_type: 12,
            vehicle_type: 1,
            cruise_speed: cruise,
            hover_speed: 5.0,
            planned_home_position: [lat0, lon0, finite(home_h)?],
            items,
        },
        geo_fence: QgcGeoFence { version: 2, circles: Vec::new(), polygons: Vec::new() },
        rally_points: QgcRallyPoints { version: 2, points: Vec::new() },
    })
}
