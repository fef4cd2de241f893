//! Camera, gimbal and profile bodies.

use crate::geometry::GimbalKind;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa::openapi::{RefOr, schema::Schema};

/// The `gimbal.kind` enum.
pub fn gimbal_kind_schema() -> RefOr<Schema> {
    super::request::enum_schema(&["roll_pitch", "pitch_roll", "yaw_pitch"], "Gimbal kinematics; default roll_pitch")
}

/// Camera intrinsics as the API spells them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CameraDto {
    /// Focal length, millimetres.
    #[schema(exclusive_minimum = 0.0, example = 50.0)]
    pub focal_length_mm: f64,
    /// Pixel pitch, micrometres.
    #[schema(exclusive_minimum = 0.0, example = 12.0)]
    pub pixel_size_um: f64,
    /// Sensor width in pixels (the roll direction).
    #[schema(minimum = 1, example = 640)]
    pub pixels_x: u32,
    /// Sensor height in pixels (the pitch direction).
    #[schema(minimum = 1, example = 480)]
    pub pixels_y: u32,
    /// Duration of one stare, seconds; default 0 (used by the timing model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0, example = 0.01)]
    pub exposure_s: Option<f64>,
}

/// Gimbal limits and dynamics; every field optional.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct GimbalDto {
    /// The kinematics: `roll_pitch` (the default: outer roll, inner
    /// pitch), `pitch_roll` (outer pitch, inner roll) or `yaw_pitch`
    /// (outer yaw, inner pitch).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = gimbal_kind_schema)]
    pub kind: Option<GimbalKind>,
    /// `[min, max]` pitch in degrees; default `[-90, 90]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 2, max_items = 2)]
    pub pitch_limits_deg: Option<[f64; 2]>,
    /// `[min, max]` roll in degrees; default `[-90, 90]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 2, max_items = 2)]
    pub roll_limits_deg: Option<[f64; 2]>,
    /// `[min, max]` yaw in degrees to the right of the heading
    /// (`yaw_pitch` only); default `[-180, 180]`. A range of 360 or more
    /// is continuous.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 2, max_items = 2)]
    pub yaw_limits_deg: Option<[f64; 2]>,
    /// Maximum rates `[pitch, roll]` (`[pitch, yaw]` for `yaw_pitch`), degrees per second.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 2, max_items = 2)]
    pub max_rate_deg_s: Option<[f64; 2]>,
    /// Maximum accelerations `[pitch, roll]` (`[pitch, yaw]` for `yaw_pitch`), degrees per second squared;
    /// none means the rate is reached at once.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 2, max_items = 2)]
    pub max_accel_deg_s2: Option<[f64; 2]>,
    /// Settling time after every step, seconds; default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0, example = 0.02)]
    pub settle_s: Option<f64>,
}

/// A camera and gimbal: what a stored profile holds (less its name) and
/// what a plan request may carry inline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "name": "lwir-50mm",
    "camera": {"focal_length_mm": 50.0, "pixel_size_um": 12.0, "pixels_x": 640, "pixels_y": 480},
    "gimbal": {"pitch_limits_deg": [-80.0, 80.0], "roll_limits_deg": [-80.0, 80.0], "max_rate_deg_s": [60.0, 60.0], "max_accel_deg_s2": [200.0, 200.0]},
    "resolution_threshold_m": 2.0
}))]
pub struct Profile {
    /// Profile name; stored profiles need one (unique, 1–200 characters), inline ones may omit it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_length = 1, max_length = 200, example = "lwir-50mm")]
    pub name: Option<String>,
    /// Camera intrinsics.
    pub camera: CameraDto,
    /// Gimbal limits and dynamics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gimbal: Option<GimbalDto>,
    /// Largest acceptable ground sample distance of the line of sight, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0, example = 2.0)]
    pub resolution_threshold_m: Option<f64>,
}
