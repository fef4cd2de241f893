//! The GeoJSON answer's shape (`format: geojson`; `api/render/geojson.rs`
//! fills it in). Typed, so that the OpenAPI document describes it and
//! clients generated from it need no hand-written types for maps.

use super::MetricsDto;
use super::{PathKind, path_kind_schema};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// `[lon, lat]`, WGS84 degrees, or `[lon, lat, h]` with the height in
/// metres on a terrain's datum (spelt out in the fields below: the schema
/// derive reads vectors, not aliases).
pub type Position = Vec<f64>;

/// The one value of a FeatureCollection's `type`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
pub enum FeatureCollectionType {
    /// RFC 7946's name.
    #[default]
    FeatureCollection,
}

/// The one value of a Feature's `type`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
pub enum FeatureType {
    /// RFC 7946's name.
    #[default]
    Feature,
}

/// `POST /v1/plans` answer with `format: geojson` (or `Accept:
/// application/geo+json`): an RFC 7946 FeatureCollection in WGS84.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct PlanFeatureCollection {
    /// Always `FeatureCollection`.
    #[serde(rename = "type")]
    pub kind: FeatureCollectionType,
    /// The ROI first, then one footprint per cell in cell order, then the
    /// path, the platform's track (a moving platform), the nadir point and,
    /// on a terrain, the hidden parts of the ROI.
    pub features: Vec<PlanFeature>,
    /// The plan's metrics (a foreign member, RFC 7946 6.1).
    pub metrics: MetricsDto,
}

/// One feature of a plan's FeatureCollection; `properties.kind` says which.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct PlanFeature {
    /// Always `Feature`.
    #[serde(rename = "type")]
    pub kind: FeatureType,
    /// What the feature is, and its values.
    pub properties: FeatureProperties,
    /// Where it is.
    pub geometry: Geometry,
}

/// A feature's properties, told apart by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FeatureProperties {
    /// The region of interest: a `Polygon` (a circle as its circumscribed
    /// 128-gon) or a `MultiPolygon` of its parts.
    Roi {
        /// `circle`, `polygon` or `multipolygon`: the shape asked for.
        shape: String,
        /// A circle's radius, metres.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        radius_m: Option<f64>,
        /// A circle's centre.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        center: Option<[f64; 2]>,
    },
    /// One stare's ground footprint (a `Polygon`; on a terrain its sides
    /// are sampled where they meet the surface, with heights).
    Footprint {
        /// The cell's index in the plan.
        index: usize,
        /// Its place in the visiting order (absent without a path).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        visit: Option<usize>,
        /// Pitch, degrees (for `yaw_pitch`, MAVLink's).
        pitch_deg: f64,
        /// Roll, degrees (the roll/pitch kinds).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        roll_deg: Option<f64>,
        /// Yaw, degrees to the right of the heading (`yaw_pitch`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        yaw_deg: Option<f64>,
        /// Zone (row) index.
        zone: usize,
        /// Mid-exposure time, seconds from the scan's start (with a timing model).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        time_s: Option<f64>,
    },
    /// The path through the footprint centres in visiting order (a
    /// `LineString`; a closed tour ends where it starts). On a terrain it
    /// runs through the aim points, with heights.
    Path {
        /// `boustrophedon` or `tour`.
        #[schema(schema_with = path_kind_schema)]
        path_kind: PathKind,
        /// Whether the path returns to its start.
        closed: bool,
        /// Its length, degrees (Eq. 38).
        length_deg: f64,
        /// Whether that length is proven minimal.
        optimal: bool,
    },
    /// Where a moving platform's nadir goes during the scan, from its
    /// start to the scan's end (a `LineString`; with a timing model).
    Track {
        /// The platform's velocity `[east, north]`, m/s.
        velocity_m_s: [f64; 2],
        /// The scan's duration, seconds.
        scan_time_s: f64,
    },
    /// The platform's nadir at the scan's start (a `Point`).
    Nadir {
        /// Heading, degrees clockwise from north.
        heading_deg: f64,
        /// Altitude above the ground, metres (on a terrain, above the
        /// surface under the platform).
        altitude_m: f64,
        /// On a terrain, the camera's height on the terrain's datum, metres.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        altitude_amsl_m: Option<f64>,
    },
    /// On a terrain, the parts of the ROI hidden from the camera behind the
    /// surface (a `MultiPolygon`, empty when none is): the squares of the
    /// occlusion estimate's lattice whose points are hidden, clipped to
    /// the ROI.
    Occluded {
        /// Always `occluded`.
        #[schema(schema_with = occluded_role_schema)]
        role: OccludedRole,
        /// The hidden share of the ROI's map area (`metrics.occluded_fraction`).
        fraction: f64,
        /// Lattice points of the estimate inside the ROI.
        samples: usize,
    },
}

/// The one value of an occluded feature's `role`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OccludedRole {
    /// Hidden behind the terrain.
    #[default]
    Occluded,
}

fn occluded_role_schema() -> utoipa::openapi::RefOr<utoipa::openapi::Schema> {
    super::request::enum_schema(&["occluded"], "Always `occluded`")
}

/// An RFC 7946 geometry, the kinds a plan uses. Rings are closed, outer
/// rings counter-clockwise and holes clockwise; positions have a third
/// number, the height, on a terrain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(tag = "type")]
pub enum Geometry {
    /// One position.
    Point {
        /// `[lon, lat]` (or `[lon, lat, h]`).
        coordinates: Vec<f64>,
    },
    /// A line through two or more positions.
    LineString {
        /// The positions in order.
        coordinates: Vec<Vec<f64>>,
    },
    /// An outer ring and its holes.
    Polygon {
        /// The outer ring, then the holes.
        coordinates: Vec<Vec<Vec<f64>>>,
    },
    /// Several polygons.
    MultiPolygon {
        /// Each polygon's rings.
        coordinates: Vec<Vec<Vec<Vec<f64>>>>,
    },
}
