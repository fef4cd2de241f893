//! The plan request: platform, ROI, method, path and answer format.

use super::Profile;
use crate::coverage::Method;
use crate::geometry::{FieldError, LocalPlane, Platform, PolygonShape, RoiShape};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa::openapi::RefOr;
use utoipa::openapi::schema::{ObjectBuilder, Schema, SchemaType, Type};

/// Platform pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PlatformDto {
    /// Height above the ground, metres.
    #[schema(exclusive_minimum = 0.0, example = 5000.0)]
    pub altitude_m: f64,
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

impl PlatformDto {
    /// Convert to SI units (a geodetic platform sits at the origin of its
    /// own tangent plane).
    pub fn to_domain(&self) -> Platform {
        Platform { position: self.position_m.unwrap_or_default(), altitude: self.altitude_m, heading: self.heading_deg.to_radians() }
    }

    /// The tangent plane of a geodetic platform, `None` for a metric one.
    pub fn plane(&self) -> Result<Option<LocalPlane>, Vec<FieldError>> {
        match (self.position_m, self.position_wgs84) {
            (Some(_), Some(_)) => {
                Err(vec![FieldError::new("platform.position_wgs84", "give either position_m or position_wgs84, not both")])
            }
            (_, None) => Ok(None),
            (None, Some(p)) => LocalPlane::new(p).map(Some).map_err(|m| vec![FieldError::new("platform.position_wgs84", m)]),
        }
    }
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

/// A GeoJSON geometry object, of which `Polygon` and `MultiPolygon` are accepted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct GeoJsonPolygon {
    /// `Polygon` or `MultiPolygon`.
    #[serde(rename = "type")]
    #[schema(example = "Polygon")]
    pub kind: String,
    /// For a `Polygon`, linear rings of `[lon, lat]` or `[lon, lat, alt]`
    /// positions, each closed (last = first), the first the outer ring and
    /// the others holes; for a `MultiPolygon`, an array of such polygons.
    #[schema(value_type = Vec<serde_json::Value>)]
    pub coordinates: serde_json::Value,
}

fn lon_lat(v: &serde_json::Value, field: &str) -> Result<[f64; 2], FieldError> {
    let nums: Option<Vec<f64>> = v.as_array().and_then(|a| a.iter().map(|x| x.as_f64()).collect());
    match nums.as_deref() {
        Some([lon, lat]) | Some([lon, lat, _]) => {
            let p = [*lon, *lat];
            crate::geometry::check_lon_lat(p).map(|_| p).map_err(|m| FieldError::new(field, m))
        }
        _ => Err(FieldError::new(field, "a position is [lon, lat] or [lon, lat, altitude] (numbers)")),
    }
}

impl GeoJsonPolygon {
    /// The polygons in WGS84 (closing repeats dropped), named as
    /// `roi.geometry.coordinates[…]` in errors.
    pub fn polygons(&self) -> Result<Vec<PolygonShape>, Vec<FieldError>> {
        let f = "roi.geometry";
        let array = |v: &serde_json::Value, field: String, what: &str| {
            v.as_array().cloned().ok_or_else(|| vec![FieldError::new(field, format!("must be an array of {what}"))])
        };
        let coords = format!("{f}.coordinates");
        match self.kind.as_str() {
            "Polygon" => Ok(vec![polygon(&array(&self.coordinates, coords.clone(), "linear rings")?, &coords)?]),
            "MultiPolygon" => {
                let polys = array(&self.coordinates, coords.clone(), "polygons")?;
                if polys.is_empty() {
                    return Err(vec![FieldError::new(coords, "a MultiPolygon needs at least one polygon")]);
                }
                let mut out = Vec::with_capacity(polys.len());
                for (p, poly) in polys.iter().enumerate() {
                    let field = format!("{coords}[{p}]");
                    out.push(polygon(&array(poly, field.clone(), "linear rings")?, &field)?);
                }
                Ok(out)
            }
            other => Err(vec![FieldError::new(
                format!("{f}.type"),
                format!("only \"Polygon\" and \"MultiPolygon\" geometries are accepted, got {other:?}"),
            )]),
        }
    }
}

/// A GeoJSON polygon's rings; `field` names its coordinates array.
fn polygon(rings: &[serde_json::Value], field: &str) -> Result<PolygonShape, Vec<FieldError>> {
    if rings.is_empty() {
        return Err(vec![FieldError::new(field, "must hold the outer ring, an array of positions")]);
    }
    let mut out = Vec::with_capacity(rings.len());
    let mut errs = Vec::new();
    for (k, ring) in rings.iter().enumerate() {
        let rf = format!("{field}[{k}]");
        let Some(ring) = ring.as_array() else {
            errs.push(FieldError::new(rf, "a linear ring is an array of positions"));
            continue;
        };
        let mut pts = Vec::with_capacity(ring.len());
        for (i, v) in ring.iter().enumerate() {
            match lon_lat(v, &format!("{rf}[{i}]")) {
                Ok(p) => pts.push(p),
                Err(e) => errs.push(e),
            }
        }
        if pts.len() == ring.len() && (pts.len() < 4 || pts.first() != pts.last()) {
            errs.push(FieldError::new(rf, "a linear ring has at least 4 positions and ends where it starts (RFC 7946, 3.1.6)"));
        }
        pts.pop();
        out.push(pts);
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    let mut rings = out.into_iter();
    Ok(PolygonShape { vertices: rings.next().unwrap_or_default(), holes: rings.collect() })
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

    /// The library's unvalidated shape in world metres; WGS84 coordinates
    /// go through `plane`, the platform's tangent plane.
    pub fn to_domain(&self, plane: Option<&LocalPlane>) -> Result<RoiShape, Vec<FieldError>> {
        let need_plane =
            |field: &str| FieldError::new(field, "WGS84 coordinates need the platform's position in WGS84 too (platform.position_wgs84)");
        match self {
            RoiDto::Circle { center_m, center_wgs84, radius_m } => {
                let center = match (center_m, center_wgs84, plane) {
                    (Some(_), Some(_), _) => {
                        return Err(vec![FieldError::new("roi.center_wgs84", "give either center_m or center_wgs84, not both")]);
                    }
                    (None, None, _) => return Err(vec![FieldError::new("roi.center_m", "a circle needs center_m or center_wgs84")]),
                    (Some(c), None, _) => *c,
                    (None, Some(_), None) => return Err(vec![need_plane("roi.center_wgs84")]),
                    (None, Some(c), Some(plane)) => {
                        crate::geometry::check_lon_lat(*c).map_err(|m| vec![FieldError::new("roi.center_wgs84", m)])?;
                        plane.to_local(*c)
                    }
                };
                Ok(RoiShape::Circle { center, radius: *radius_m })
            }
            RoiDto::Polygon { vertices_m, holes_m } => Ok(RoiShape::Polygon { vertices: vertices_m.clone(), holes: holes_m.clone() }),
            RoiDto::Multipolygon { polygons } => Ok(RoiShape::MultiPolygon {
                polygons: polygons.iter().map(|p| PolygonShape { vertices: p.vertices_m.clone(), holes: p.holes_m.clone() }).collect(),
            }),
            RoiDto::Geojson { geometry } => {
                let Some(plane) = plane else { return Err(vec![need_plane("roi.geometry")]) };
                let local = |ring: Vec<[f64; 2]>| ring.into_iter().map(|p| plane.to_local(p)).collect::<Vec<_>>();
                let mut polygons: Vec<PolygonShape> = geometry
                    .polygons()?
                    .into_iter()
                    .map(|p| PolygonShape { vertices: local(p.vertices), holes: p.holes.into_iter().map(local).collect() })
                    .collect();
                if geometry.kind == "Polygon" {
                    let p = polygons.remove(0);
                    Ok(RoiShape::Polygon { vertices: p.vertices, holes: p.holes })
                } else {
                    Ok(RoiShape::MultiPolygon { polygons })
                }
            }
        }
    }
}

pub use crate::path::PathKind;

fn enum_schema(names: &[&str], description: &str) -> RefOr<Schema> {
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
}

/// Options of a mission export.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MissionOptions {
    /// `roi_location` (default) or `mount_control`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pointing: Option<Pointing>,
}
