//! Wire types to the planner's: degrees to radians, millimetres and
//! micrometres to metres, WGS84 to the platform's tangent plane; and what
//! the answer should look like ([`Output`]), decided once. The values are
//! checked by the planner; only what the wire alone can get wrong (both
//! of two alternatives, WGS84 without a geodetic platform, a GeoJSON
//! geometry's shape) is refused here.

mod geojson;

use super::dto::{CameraDto, OutputFormat, PlanRequest, PlatformDto, Pointing, Profile, RoiDto, TerrainDto};
use super::error::ApiError;
use super::fields::{Names, RoiForm};
use crate::geometry::{Camera, GimbalKind, GimbalLimits, LocalPlane, Platform, PolygonShape, RoiShape};
use crate::planner::{self, Equipment, Ground};
use crate::terrain::{HeightGrid, MapFrame, Surface};
use std::sync::Arc;

/// Most samples of an inline terrain grid.
pub const MAX_GRID_SAMPLES: usize = 1_000_000;

/// What an answer looks like: its format and what it carries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output {
    /// The answer format.
    pub format: OutputFormat,
    /// Whether JSON cells carry their footprints.
    pub include_footprints: bool,
    /// How a mission export points the gimbal.
    pub pointing: Pointing,
    /// The platform's tangent plane, for a geodetic platform.
    pub plane: Option<LocalPlane>,
}

/// A plan request in the planner's terms, with how to answer it and how
/// to name its fields.
#[derive(Debug, Clone)]
pub struct Converted {
    /// The planner's request.
    pub request: planner::Request,
    /// What the answer looks like.
    pub output: Output,
    /// How the request names its fields.
    pub names: Names,
}

/// Where a request's profile comes from.
#[derive(Debug, Clone, Copy)]
pub enum ProfileSource<'a> {
    /// Carried inline as `profile`.
    Inline(&'a Profile),
    /// A stored profile's id (`profile_id`).
    Stored(&'a str),
}

/// Which profile `req` names; refuses both or neither, and an inline
/// profile's bad name (HTTP and CLI alike).
pub fn profile_source(req: &PlanRequest) -> Result<ProfileSource<'_>, ApiError> {
    match (&req.profile, &req.profile_id) {
        (Some(p), None) => match planner::validate::name(p.name.as_deref(), false) {
            Some(e) => Err(Names::default().invalid(&[e])),
            None => Ok(ProfileSource::Inline(p)),
        },
        (Some(_), Some(_)) => Err(ApiError::invalid("profile_id", "give either \"profile_id\" or an inline \"profile\", not both")),
        (None, Some(id)) => Ok(ProfileSource::Stored(id)),
        (None, None) => Err(ApiError::invalid("profile", "give either \"profile_id\" or an inline \"profile\"")),
    }
}

/// The 422 of a geodetic answer format without a geodetic platform.
pub fn needs_wgs84(format: OutputFormat) -> ApiError {
    let why = match format {
        OutputFormat::QgcPlan => "a QGroundControl mission is in latitude and longitude",
        _ => "a GeoJSON answer is in WGS84 longitude/latitude (RFC 7946 allows no other coordinates)",
    };
    ApiError::invalid("platform.position_wgs84", format!("{why}: give the platform's position as position_wgs84"))
}

/// `req` with `profile` in the planner's terms; `accepted` is the format
/// the client's `Accept` header asks for, when the body does not say.
/// A request on a stored DEM needs [`convert_on`].
pub fn convert(req: &PlanRequest, profile: &Profile, accepted: Option<OutputFormat>) -> Result<Converted, ApiError> {
    convert_on(req, profile, accepted, None)
}

/// [`convert`] with the decoded grid of the request's `terrain_id`, which
/// the caller looked up.
pub fn convert_on(
    req: &PlanRequest,
    profile: &Profile,
    accepted: Option<OutputFormat>,
    dem: Option<Arc<HeightGrid>>,
) -> Result<Converted, ApiError> {
    let format = req.format.or(accepted).unwrap_or(OutputFormat::Json);
    if format != OutputFormat::Json && req.platform.position_wgs84.is_none() {
        return Err(needs_wgs84(format));
    }
    let plane = plane(&req.platform)?;
    let roi = roi(&req.roi, plane.as_ref())?;
    let ground = ground(req, dem)?;
    let altitude_amsl = altitude(&req.platform)?;
    let request = planner::Request {
        equipment: equipment(profile),
        platform: platform(&req.platform),
        velocity: req.platform.velocity_m_s.unwrap_or_default(),
        roi,
        method: req.method,
        path: req.path,
        path_cost: req.path_cost.unwrap_or_default().into(),
        seed: req.seed,
        ground,
        altitude_amsl,
    };
    let pointing = req.mission.as_ref().and_then(|m| m.pointing).unwrap_or_default();
    if pointing == Pointing::GimbalManager && request.equipment.kind != GimbalKind::YawPitch {
        return Err(ApiError::invalid(
            "mission.pointing",
            format!(
                "gimbal_manager sets a pan-tilt gimbal's pitch and yaw; this profile's gimbal is {}, whose image turns about the line of sight: use mount_control or roi_location",
                request.equipment.kind.name()
            ),
        ));
    }
    let output = Output { format, include_footprints: req.include_footprints, pointing, plane };
    let form = match &req.roi {
        RoiDto::Circle { center_wgs84: Some(_), .. } => RoiForm::CenterWgs84,
        RoiDto::Geojson { geometry } => {
            RoiForm::GeoJson { multi: geometry.geometry().kind == "MultiPolygon", feature: geometry.is_feature() }
        }
        _ => RoiForm::Metric,
    };
    Ok(Converted { request, output, names: Names::request(form) })
}

fn camera(c: &CameraDto) -> Camera {
    Camera { focal_length: c.focal_length_mm * 1e-3, pixel_size: c.pixel_size_um * 1e-6, pixels_x: c.pixels_x, pixels_y: c.pixels_y }
}

/// A profile's camera and gimbal in SI units, gimbal defaults filled in.
pub fn equipment(p: &Profile) -> Equipment {
    let d = GimbalLimits::default();
    let g = p.gimbal.clone().unwrap_or_default();
    let rad = |l: [f64; 2]| [l[0].to_radians(), l[1].to_radians()];
    Equipment {
        camera: camera(&p.camera),
        exposure: p.camera.exposure_s,
        kind: g.kind.unwrap_or_default(),
        gimbal: GimbalLimits {
            pitch: g.pitch_limits_deg.map(rad).unwrap_or(d.pitch),
            roll: g.roll_limits_deg.map(rad).unwrap_or(d.roll),
            yaw: g.yaw_limits_deg.map(rad).unwrap_or(d.yaw),
        },
        max_rate: g.max_rate_deg_s.map(rad),
        max_accel: g.max_accel_deg_s2.map(rad),
        settle: g.settle_s,
        resolution_threshold: p.resolution_threshold_m,
    }
}

/// The platform in SI units (a geodetic platform sits at the origin of its
/// own tangent plane). Without `altitude_m` (the height is then on the
/// datum) the altitude is a placeholder the planner does not read.
fn platform(p: &PlatformDto) -> Platform {
    Platform { position: p.position_m.unwrap_or_default(), altitude: p.altitude_m.unwrap_or(1.0), heading: p.heading_deg.to_radians() }
}

/// The platform's height on the datum, when it gives that instead of
/// `altitude_m`; exactly one of the two.
fn altitude(p: &PlatformDto) -> Result<Option<f64>, ApiError> {
    match (p.altitude_m, p.altitude_amsl_m) {
        (Some(_), Some(_)) => Err(ApiError::invalid(
            "platform.altitude_amsl_m",
            "give either altitude_m (above the ground) or altitude_amsl_m (on the datum), not both",
        )),
        (None, None) => Err(ApiError::invalid(
            "platform.altitude_m",
            "give the platform's altitude_m (above the ground) or altitude_amsl_m (on the ground's datum)",
        )),
        (_, amsl) => Ok(amsl),
    }
}

/// The ground of `req`: a plane, the stored DEM `dem` placed at the
/// platform's nadir, or an inline grid in world metres.
fn ground(req: &PlanRequest, dem: Option<Arc<HeightGrid>>) -> Result<Ground, ApiError> {
    match &req.terrain {
        None => Ok(Ground::default()),
        Some(TerrainDto::Flat { elevation_m }) => Ok(Ground::Flat { elevation: *elevation_m }),
        Some(TerrainDto::Dem { .. }) => {
            let Some(origin_deg) = req.platform.position_wgs84 else {
                return Err(ApiError::invalid(
                    "platform.position_wgs84",
                    "a DEM is in longitude and latitude: give the platform's position as position_wgs84",
                ));
            };
            let Some(grid) = dem else {
                return Err(ApiError::invalid(
                    "terrain.terrain_id",
                    "a stored terrain is planned on by the service: POST the request to /v1/plans",
                ));
            };
            Ok(Ground::Terrain(Arc::new(Surface::new(grid, MapFrame::Geodetic { origin_deg }))))
        }
        Some(TerrainDto::Grid { origin_m, spacing_m, heights_m }) => {
            let samples: usize = heights_m.iter().map(Vec::len).sum();
            if samples > MAX_GRID_SAMPLES {
                return Err(ApiError::invalid(
                    "terrain.heights_m",
                    format!("{samples} samples; at most {MAX_GRID_SAMPLES} (register a larger model as a DEM with POST /v1/terrains)"),
                ));
            }
            if !(spacing_m.iter().all(|s| s.is_finite() && *s > 0.0)) {
                return Err(ApiError::invalid("terrain.spacing_m", "both spacings must be finite and > 0"));
            }
            if !origin_m.iter().all(|v| v.is_finite()) {
                return Err(ApiError::invalid("terrain.origin_m", "coordinates must be finite numbers"));
            }
            let rows: Vec<Vec<f64>> = heights_m.iter().map(|r| r.iter().map(|h| h.unwrap_or(f64::NAN)).collect()).collect();
            if let Some((j, i)) =
                rows.iter().enumerate().find_map(|(j, r)| r.iter().position(|h| h.is_finite() && h.abs() > 1e5).map(|i| (j, i)))
            {
                return Err(ApiError::invalid(format!("terrain.heights_m[{j}][{i}]"), "heights must lie within ±100 km"));
            }
            let grid = HeightGrid::new(*origin_m, *spacing_m, &rows).map_err(|e| ApiError::invalid("terrain.heights_m", e.to_string()))?;
            Ok(Ground::Terrain(Arc::new(Surface::new(Arc::new(grid), MapFrame::Local))))
        }
    }
}

/// The tangent plane of a geodetic platform, `None` for a metric one.
fn plane(p: &PlatformDto) -> Result<Option<LocalPlane>, ApiError> {
    let field = "platform.position_wgs84";
    match (p.position_m, p.position_wgs84) {
        (Some(_), Some(_)) => Err(ApiError::invalid(field, "give either position_m or position_wgs84, not both")),
        (_, None) => Ok(None),
        (None, Some(p)) => LocalPlane::new(p).map(Some).map_err(|m| ApiError::invalid(field, m)),
    }
}

/// The ROI's unvalidated shape in world metres; WGS84 coordinates go
/// through `plane`, the platform's tangent plane.
pub fn roi(r: &RoiDto, plane: Option<&LocalPlane>) -> Result<RoiShape, ApiError> {
    let need_plane =
        |field: &str| ApiError::invalid(field, "WGS84 coordinates need the platform's position in WGS84 too (platform.position_wgs84)");
    match r {
        RoiDto::Circle { center_m, center_wgs84, radius_m } => {
            let center = match (center_m, center_wgs84, plane) {
                (Some(_), Some(_), _) => {
                    return Err(ApiError::invalid("roi.center_wgs84", "give either center_m or center_wgs84, not both"));
                }
                (None, None, _) => return Err(ApiError::invalid("roi.center_m", "a circle needs center_m or center_wgs84")),
                (Some(c), None, _) => *c,
                (None, Some(_), None) => return Err(need_plane("roi.center_wgs84")),
                (None, Some(c), Some(plane)) => {
                    crate::geometry::check_lon_lat(*c).map_err(|m| ApiError::invalid("roi.center_wgs84", m))?;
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
            let Some(plane) = plane else { return Err(need_plane("roi.geometry")) };
            let local = |ring: Vec<[f64; 2]>| ring.into_iter().map(|p| plane.to_local(p)).collect::<Vec<_>>();
            let mut polygons: Vec<PolygonShape> = geojson::polygons(geometry)
                .map_err(ApiError::Invalid)?
                .into_iter()
                .map(|p| PolygonShape { vertices: local(p.vertices), holes: p.holes.into_iter().map(local).collect() })
                .collect();
            if geometry.geometry().kind == "Polygon" {
                let p = polygons.remove(0);
                Ok(RoiShape::Polygon { vertices: p.vertices, holes: p.holes })
            } else {
                Ok(RoiShape::MultiPolygon { polygons })
            }
        }
    }
}

/// The stored form of a profile body: its name and its JSON, after the
/// planner's checks (named as in the body).
pub fn stored_profile(p: &Profile) -> Result<(String, String), ApiError> {
    let errs = planner::validate::profile(p.name.as_deref(), &equipment(p));
    if !errs.is_empty() {
        return Err(Names::profile().invalid(&errs));
    }
    let body = serde_json::to_string(&Profile { name: None, ..p.clone() }).map_err(|e| ApiError::Internal(e.to_string()))?;
    Ok((p.name.clone().unwrap_or_default(), body))
}

/// Plan `req` with `profile` on this thread: convert, plan under `limits`
/// and `budget`, name the refusals. The command line's way (and the
/// tests'); the service runs the same stages in its lanes.
pub fn plan(
    req: &PlanRequest,
    profile: &Profile,
    accepted: Option<OutputFormat>,
    limits: &planner::Limits,
    budget: &crate::budget::Budget,
) -> Result<(planner::Planned, Output), ApiError> {
    let c = convert(req, profile, accepted)?;
    let planned = planner::plan(&c.request, limits, budget).map_err(|e| c.names.plan_error(e))?;
    Ok((planned, c.output))
}
