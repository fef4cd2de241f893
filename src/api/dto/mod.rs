//! Request and answer bodies, field for field as `docs/api.md` fixes them.
//! Degrees and millimetres live here only: the library sees radians and
//! metres (`api/convert.rs`).

mod geojson;
mod mission;
mod profile;
mod request;
mod response;

pub use geojson::{
    FeatureCollectionType, FeatureProperties, FeatureType, Geometry, OccludedRole, PlanFeature, PlanFeatureCollection, Position,
};
pub use mission::{PlanAnswer, PlanJsonAnswer, QgcGeoFence, QgcItem, QgcMission, QgcPlanFile, QgcRallyPoints};
pub use profile::{CameraDto, GimbalDto, Profile};
pub use request::{
    GeoJsonPolygon, MissionOptions, OutputFormat, PathCost, PathKind, PlanRequest, PlatformDto, Pointing, PolygonDto, RoiDto, TerrainDto,
    method_schema, path_kind_schema,
};
pub use response::{CellDto, MetricsDto, PathDto, PlanResponse};
