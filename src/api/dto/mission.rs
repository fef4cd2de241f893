//! The mission answer's shape (`format: qgc_plan`; `api/render/qgc.rs`
//! fills it in): the parts of QGroundControl's `.plan` file that the
//! export writes, typed for the OpenAPI document.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// `POST /v1/plans` answer with `format: qgc_plan`: a QGroundControl
/// `.plan` file (`fileType` `Plan`, version 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "camelCase")]
pub struct QgcPlanFile {
    /// Always `Plan`.
    pub file_type: String,
    /// The file format's version, 1.
    pub version: u32,
    /// `stepstare`.
    pub ground_station: String,
    /// The mission that flies the scan.
    pub mission: QgcMission,
    /// Empty: the export sets no fence.
    pub geo_fence: QgcGeoFence,
    /// Empty: the export sets no rally points.
    pub rally_points: QgcRallyPoints,
}

/// A `.plan` file's mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "camelCase")]
pub struct QgcMission {
    /// The mission format's version, 2.
    pub version: u32,
    /// `MAV_AUTOPILOT`: 12 (PX4).
    pub firmware_type: u32,
    /// `MAV_TYPE`: 1 (fixed wing).
    pub vehicle_type: u32,
    /// m/s: the platform's speed for a moving platform, else 15.
    pub cruise_speed: f64,
    /// m/s.
    pub hover_speed: f64,
    /// `[lat, lon, alt]` of where the scan starts, the ground at altitude 0.
    pub planned_home_position: [f64; 3],
    /// The mission items in order.
    pub items: Vec<QgcItem>,
}

/// One `SimpleItem`: a MAVLink mission command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "camelCase")]
pub struct QgcItem {
    /// Always `SimpleItem`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Whether the vehicle goes on to the next item by itself (always).
    pub auto_continue: bool,
    /// `MAV_CMD` number: 16 waypoint, 112 delay, 195 ROI location, 197 ROI
    /// none, 205 mount control, 2000 image capture.
    pub command: u32,
    /// The item's number, from 1.
    pub do_jump_id: usize,
    /// `MAV_FRAME`: 2 (no position) or 3 (global, altitude relative to home).
    pub frame: u32,
    /// The command's seven parameters (`null` where unused); with a
    /// position, 5 and 6 are latitude and longitude and 7 the altitude.
    pub params: [Option<f64>; 7],
}

/// A `.plan` file's fence (empty).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct QgcGeoFence {
    /// 2.
    pub version: u32,
    /// None.
    pub circles: Vec<serde_json::Value>,
    /// None.
    pub polygons: Vec<serde_json::Value>,
}

/// A `.plan` file's rally points (none).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct QgcRallyPoints {
    /// 2.
    pub version: u32,
    /// None.
    pub points: Vec<serde_json::Value>,
}

/// What `POST /v1/plans` answers as `application/json`: a plan, or with
/// `format: qgc_plan` a mission file (told apart by `cells` or `fileType`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum PlanJsonAnswer {
    /// The plan (`format: json`, the default).
    Plan(super::PlanResponse),
    /// The mission (`format: qgc_plan`).
    Mission(QgcPlanFile),
}

/// A batch item's answer, in whichever `format` its request asked for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum PlanAnswer {
    /// The plan (`format: json`, the default).
    Plan(super::PlanResponse),
    /// The mission (`format: qgc_plan`).
    Mission(QgcPlanFile),
    /// The FeatureCollection (`format: geojson`).
    Map(super::PlanFeatureCollection),
}
