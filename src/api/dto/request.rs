//! The plan request: platform, ROI, method, path and answer format.

use super::Profile;
use crate::coverage::Method;
use crate::geometry::RoiShape;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa::openapi::RefOr;
use utoipa::openapi::schema::{ObjectBuilder, Schema, SchemaType, Type};

/// Platform pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PlatformDto {
    /// Height above the ground, metres (on a terrain: above the terrain
    /// under the platform at time 0). Give this or `altitude_amsl_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0, example = 5000.0)]
    pub altitude_m: Option<f64>,
    /// Height on the ground's datum, metres: for a DEM, its own (mean sea
    /// level for SRTM or Copernicus GLO-30); for a flat ground or a grid,
    /// the datum of their `elevation_m` or `heights_m`. Instead of
    /// `altitude_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 5400.0)]
    pub altitude_amsl_m: Option<f64>,
    /// Heading, degrees clockwise from north; default 0.
    #[serde(default)]
    pub heading_deg: f64,
    /// Nadir point `[x, y]` in world metres (east, north); default `[0, 0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 2, max_items = 2)]
    pub position_m: Option<[f64; 2]>,
    /// Nadir point `[lon, lat]` in WGS84 degrees (RFC 7946 order), instead
    /// of `position_m`. World metres are then east and north on the plane
    /// tangent to the ellipsoid at this point, and ROIs may be given in
    /// WGS84 too; GeoJSON answers need it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 2, max_items = 2, example = json!([7.75, 46.017]))]
    pub position_wgs84: Option<[f64; 2]>,
    /// Ground velocity `[v_east, v_north]`, metres per second; default
    /// `[0, 0]`. The position above is where the platform is at time 0;
    /// altitude and heading stay constant. A moving platform needs gimbal
    /// rates (the timing model) and the `ahg` method.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 2, max_items = 2, example = json!([60.0, 0.0]))]
    pub velocity_m_s: Option<[f64; 2]>,
}

/// The ground the ROI lies on (docs/geometry.md, "Terrain").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum TerrainDto {
    /// A horizontal plane at `elevation_m` (the default: today's ground at 0).
    Flat {
        /// Height of the plane, metres; default 0.
        #[serde(default)]
        elevation_m: f64,
    },
    /// A GeoTIFF DEM stored with `POST /v1/terrains`; needs
    /// `platform.position_wgs84`. ROI edges run straight in longitude and
    /// latitude.
    Dem {
        /// The stored terrain's id.
        terrain_id: String,
    },
    /// A height grid in world metres: samples `spacing_m` apart from the
    /// south-west one at `origin_m`, rows from south to north, each from
    /// west to east; `null` where there is no data. At most 10^6 samples.
    Grid {
        /// `[x, y]` of the south-west sample, world metres.
        #[schema(min_items = 2, max_items = 2)]
        origin_m: [f64; 2],
        /// `[dx, dy]` between samples, metres, both > 0.
        #[schema(min_items = 2, max_items = 2)]
        spacing_m: [f64; 2],
        /// Heights, metres, `heights_m[row][column]`.
        #[schema(value_type = Vec<Vec<Option<f64>>>)]
        heights_m: Vec<Vec<Option<f64>>>,
    },
}

/// Region of interest in world metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RoiDto {
    /// A disk, centred by `center_m` or `center_wgs84`.
    Circle {
        /// Centre `[x, y]`, world metres.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schema(min_items = 2, max_items = 2)]
        center_m: Option<[f64; 2]>,
        /// Centre `[lon, lat]`, WGS84 degrees (needs `platform.position_wgs84`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schema(min_items = 2, max_items = 2)]
        center_wgs84: Option<[f64; 2]>,
        /// Radius, > 0.
        #[schema(exclusive_minimum = 0.0, example = 900.0)]
        radius_m: f64,
    },
    /// A simple polygon, either winding, open or closed; concave allowed,
    /// holes optional.
    Polygon {
        /// Outer ring `[[x, y], …]`.
        #[schema(min_items = 3)]
        vertices_m: Vec<[f64; 2]>,
        /// Holes (areas not to image), each a ring `[[x, y], …]` strictly
        /// inside the outer ring.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        holes_m: Vec<Vec<[f64; 2]>>,
    },
    /// Several disjoint polygons covered in one scan.
    Multipolygon {
        /// The parts; they must not overlap.
        #[schema(min_items = 1)]
        polygons: Vec<PolygonDto>,
    },
    /// A GeoJSON `Polygon` (every ring: holes are honoured) or
    /// `MultiPolygon` geometry in WGS84 (RFC 7946; needs
    /// `platform.position_wgs84`).
    Geojson {
        /// `{"type": "Polygon", "coordinates": [[[lon, lat], …], …]}` or
        /// `{"type": "MultiPolygon", "coordinates": [[[[lon, lat], …], …], …]}`.
        geometry: GeoJsonPolygon,
    },
}

/// One part of a multipolygon.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PolygonDto {
    /// Outer ring `[[x, y], …]`.
    #[schema(min_items = 3)]
    pub vertices_m: Vec<[f64; 2]>,
    /// Holes, each a ring `[[x, y], …]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub holes_m: Vec<Vec<[f64; 2]>>,
}

/// A GeoJSON geometry object, of which `Polygon` and `MultiPolygon` are
/// accepted, or a `Feature` holding one (its other members are ignored).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct GeoJsonPolygon {
    /// `Polygon`, `MultiPolygon` or `Feature`.
    #[serde(rename = "type")]
    #[schema(example = "Polygon")]
    pub kind: String,
    /// For a `Polygon`, linear rings of `[lon, lat]` or `[lon, lat, alt]`
    /// positions, each closed (last = first), the first the outer ring and
    /// the others holes; for a `MultiPolygon`, an array of such polygons.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Vec<serde_json::Value>>)]
    pub coordinates: Option<serde_json::Value>,
    /// A `Feature`'s geometry: a `Polygon` or `MultiPolygon`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Object>, no_recursion)]
    pub geometry: Option<Box<GeoJsonPolygon>>,
}

impl GeoJsonPolygon {
    /// The geometry itself: a `Feature`'s, or this one.
    pub fn geometry(&self) -> &GeoJsonPolygon {
        match (&self.geometry, self.kind.as_str()) {
            (Some(g), "Feature") => g,
            _ => self,
        }
    }

    /// Whether it is a `Feature`.
    pub fn is_feature(&self) -> bool {
        self.kind == "Feature"
    }
}

impl RoiDto {
    /// The API form of a library shape.
    pub fn from_domain(shape: &RoiShape) -> Self {
        match shape {
            RoiShape::Circle { center, radius } => RoiDto::Circle { center_m: Some(*center), center_wgs84: None, radius_m: *radius },
            RoiShape::Polygon { vertices, holes } => RoiDto::Polygon { vertices_m: vertices.clone(), holes_m: holes.clone() },
            RoiShape::MultiPolygon { polygons } => RoiDto::Multipolygon {
                polygons: polygons.iter().map(|p| PolygonDto { vertices_m: p.vertices.clone(), holes_m: p.holes.clone() }).collect(),
            },
        }
    }
}

pub use crate::path::PathKind;

pub(crate) fn enum_schema(names: &[&str], description: &str) -> RefOr<Schema> {
    ObjectBuilder::new()
        .schema_type(SchemaType::Type(Type::String))
        .enum_values(Some(names.iter().copied()))
        .description(Some(description))
        .build()
        .into()
}

/// The `method` enum: every coverage method's request name.
pub fn method_schema() -> RefOr<Schema> {
    let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
    enum_schema(&names, "Coverage method; default ahg")
}

/// The `path` enum.
pub fn path_kind_schema() -> RefOr<Schema> {
    enum_schema(&["none", "boustrophedon", "tour"], "Rotation path; default none")
}

fn default_method() -> Method {
    Method::Ahg
}

/// `POST /v1/plans` body, and one line of `stepstare plan --jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "profile": {"camera": {"focal_length_mm": 50.0, "pixel_size_um": 12.0, "pixels_x": 640, "pixels_y": 480}, "resolution_threshold_m": 2.0},
    "platform": {"altitude_m": 5000.0, "heading_deg": 20.0, "position_m": [0.0, 0.0]},
    "roi": {"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0},
    "method": "ahg",
    "path": "tour",
    "include_footprints": true
}))]
pub struct PlanRequest {
    /// A stored profile's id (HTTP only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile_id: Option<String>,
    /// An inline profile, instead of `profile_id`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<Profile>,
    /// Platform pose.
    pub platform: PlatformDto,
    /// The region to cover.
    pub roi: RoiDto,
    /// The ground under the ROI; default a plane at 0. Plans on a `dem` or
    /// a `grid` use `ahg` or `fewest_cells` (`ahg` for a moving platform).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<TerrainDto>,
    /// Coverage method; default `ahg`.
    #[serde(default = "default_method")]
    #[schema(schema_with = method_schema)]
    pub method: Method,
    /// Rotation path; default `none`.
    #[serde(default)]
    #[schema(schema_with = path_kind_schema)]
    pub path: PathKind,
    /// Whether cells carry their ground footprints.
    #[serde(default)]
    pub include_footprints: bool,
    /// Seed of `pso`'s swarm and of `fewest_cells`' tie-breaking (ignored
    /// by the others); the same seed gives the same answer. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0, example = 7)]
    pub seed: Option<u64>,
    /// Answer format: `json` (the default, a `PlanResponse`) or `geojson`
    /// (an RFC 7946 FeatureCollection in WGS84; needs
    /// `platform.position_wgs84`). `Accept: application/geo+json` on
    /// `POST /v1/plans` asks for GeoJSON too.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<OutputFormat>,
    /// What the path minimises: `angle` (default; Chebyshev degrees, the
    /// paper's Eq. 38) or `time` (seconds of gimbal steps; needs
    /// `gimbal.max_rate_deg_s` in the profile).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path_cost: Option<PathCost>,
    /// Options of a mission export (`format: qgc_plan`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mission: Option<MissionOptions>,
}

/// What a path minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum PathCost {
    /// Chebyshev degrees (Eq. 38).
    #[default]
    Angle,
    /// Seconds of the gimbal's steps (rest-to-rest moves, both axes at once).
    Time,
}

impl From<PathCost> for crate::path::PathCost {
    fn from(c: PathCost) -> Self {
        match c {
            PathCost::Angle => crate::path::PathCost::Angle,
            PathCost::Time => crate::path::PathCost::Time,
        }
    }
}

impl From<crate::path::PathCost> for PathCost {
    fn from(c: crate::path::PathCost) -> Self {
        match c {
            crate::path::PathCost::Angle => PathCost::Angle,
            crate::path::PathCost::Time => PathCost::Time,
        }
    }
}

/// Answer formats of a plan request.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum OutputFormat {
    /// A `PlanResponse`.
    Json,
    /// An RFC 7946 FeatureCollection.
    Geojson,
    /// A QGroundControl `.plan` mission that flies the scan (needs
    /// `platform.position_wgs84`).
    QgcPlan,
}

/// How a mission points the gimbal at each stare.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Pointing {
    /// `DO_SET_ROI_LOCATION` at the ground point on the cell's line of sight.
    #[default]
    RoiLocation,
    /// `DO_MOUNT_CONTROL` with the cell's orientation as MAVLink mount angles.
    MountControl,
    /// `DO_GIMBAL_MANAGER_PITCHYAW` (MAVLink Gimbal v2) with the cell's
    /// pitch and yaw in the vehicle's frame: `yaw_pitch` gimbals only.
    GimbalManager,
}

/// Options of a mission export.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MissionOptions {
    /// `roi_location` (default), `mount_control` or `gimbal_manager`
    /// (a `yaw_pitch` gimbal's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pointing: Option<Pointing>,
}
