//! The JSON shapes of `shared/docs/api.md` and the one function that turns a
//! plan request into a plan answer. Degrees and millimetres live here only:
//! everything is converted to radians and metres before the library sees it.

// A `Problem` is the answer body itself and only travels on the error path,
// once per request: boxing it would buy nothing measurable.
#![allow(clippy::result_large_err)]

mod docs;
pub mod dto;
pub mod geojson;
pub mod http;
mod openapi;
mod preview;
pub mod problem;
pub mod svg;
mod telemetry;

pub use dto::{PlanRequest, PlanResponse, Profile};
pub use problem::Problem;

use crate::coverage::{self, PlanOptions, Scene};
use crate::geometry::{FieldError, LocalPlane};
use crate::path::{self, Chebyshev, TourOptions};
use std::time::Instant;

/// Options of the planning entry point that are configuration, not request.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlanConfig {
    /// Limits handed to the planners.
    pub plan: PlanOptions,
    /// Limits of the tour solver.
    pub tour: TourOptions,
}

fn prefixed(prefix: &str, errs: Vec<FieldError>) -> Vec<FieldError> {
    errs.into_iter()
        .map(|e| {
            if e.field.starts_with("camera") || e.field.starts_with("gimbal") || e.field.starts_with("resolution") {
                FieldError { field: format!("{prefix}{}", e.field), message: e.message }
            } else {
                e
            }
        })
        .collect()
}

/// Plan `req` with the camera and gimbal of `profile`. `profile_prefix` is
/// how errors in the profile are named (`"profile."` for an inline profile).
pub fn plan_with_profile(req: &PlanRequest, profile: &Profile, profile_prefix: &str, cfg: &PlanConfig) -> Result<PlanResponse, Problem> {
    plan_scene(req, profile, profile_prefix, cfg).map(|p| p.answer)
}

/// [`plan_with_profile`] rendered as an SVG picture ([`svg::render`]).
pub fn plan_svg(req: &PlanRequest, profile: &Profile, profile_prefix: &str, cfg: &PlanConfig) -> Result<(PlanResponse, String), Problem> {
    let p = plan_scene(req, profile, profile_prefix, cfg)?;
    let picture = svg::render(&p.scene, &p.answer);
    Ok((p.answer, picture))
}

/// Whether `req` asks for a GeoJSON answer (`"format": "geojson"`).
pub fn wants_geojson(req: &PlanRequest) -> bool {
    req.format == Some(dto::OutputFormat::Geojson)
}

/// Plan `req`, and with `geojson` also render its RFC 7946
/// FeatureCollection ([`geojson::feature_collection`]), which needs the
/// platform's WGS84 position. The plan comes back either way (the service
/// counts it in its metrics); the collection is `Some` exactly when asked for.
pub fn plan_body(
    req: &PlanRequest,
    profile: &Profile,
    profile_prefix: &str,
    cfg: &PlanConfig,
    geojson: bool,
) -> Result<(PlanResponse, Option<serde_json::Value>), Problem> {
    if geojson && req.platform.position_wgs84.is_none() {
        return Err(Problem::invalid(vec![FieldError::new(
            "platform.position_wgs84",
            "a GeoJSON answer is in WGS84 longitude/latitude (RFC 7946 allows no other coordinates): give the platform's position as position_wgs84",
        )]));
    }
    let p = plan_scene(req, profile, profile_prefix, cfg)?;
    let collection = match (&p.plane, geojson) {
        (Some(plane), true) => Some(geojson::feature_collection(&p.scene, &p.answer, plane)),
        _ => None,
    };
    Ok((p.answer, collection))
}

/// A plan with what it was planned in.
struct Planned {
    scene: Scene,
    answer: PlanResponse,
    plane: Option<LocalPlane>,
}

/// Errors of a GeoJSON ROI are named by its coordinates, not by the
/// `vertices_m` they were converted to.
fn rename_roi_fields(errs: Vec<FieldError>, req: &PlanRequest) -> Vec<FieldError> {
    if !matches!(req.roi, dto::RoiDto::Geojson { .. }) {
        return errs;
    }
    errs.into_iter()
        .map(|e| match e.field.strip_prefix("roi.vertices_m") {
            Some(rest) => FieldError { field: format!("roi.geometry.coordinates[0]{rest}"), message: e.message },
            None => e,
        })
        .collect()
}

fn plan_scene(req: &PlanRequest, profile: &Profile, profile_prefix: &str, cfg: &PlanConfig) -> Result<Planned, Problem> {
    // Coverage time counts validation too: it includes the meridional caliper.
    let start = Instant::now();
    let plane = req.platform.plane().map_err(Problem::invalid)?;
    let roi = req.roi.to_domain(plane.as_ref()).map_err(Problem::invalid)?;
    let scene =
        Scene::new(profile.camera.to_domain(), req.platform.to_domain(), profile.gimbal_limits(), profile.resolution_threshold_m, &roi)
            .map_err(|e| Problem::from_plan_error(rename_roi_fields(prefixed(profile_prefix, e.field_errors()), req), &e))?;
    if req.method == coverage::Method::Pso && req.path == path::PathKind::Boustrophedon {
        return Err(Problem::invalid(vec![FieldError::new(
            "path",
            "pso places its cells freely, not in rows, so it has no boustrophedon path: use \"tour\" or \"none\"",
        )]));
    }
    let mut opts = cfg.plan;
    if let Some(seed) = req.seed {
        opts.pso.seed = seed;
    }
    let cov = coverage::plan(req.method, &scene, &opts).map_err(|e| Problem::from_plan_error(e.field_errors(), &e))?;
    let coverage_time_us = start.elapsed().as_secs_f64() * 1e6;
    let start = Instant::now();
    let path = path::solve(req.path, &cov.cells, &Chebyshev, &cfg.tour);
    let path_time_us = start.elapsed().as_secs_f64() * 1e6;
    let answer = PlanResponse::build(req, &scene, &cov, path.as_ref(), coverage_time_us, path_time_us)?;
    Ok(Planned { scene, answer, plane })
}

/// Plan a request that carries its profile inline (the CLI's only form).
pub fn plan_inline(req: &PlanRequest, cfg: &PlanConfig) -> Result<PlanResponse, Problem> {
    inline_profile(req).and_then(|p| plan_with_profile(req, p, "profile.", cfg))
}

/// The inline profile of a request, or the problem of its absence.
pub fn inline_profile(req: &PlanRequest) -> Result<&Profile, Problem> {
    match (&req.profile, &req.profile_id) {
        (Some(p), _) => Ok(p),
        (None, Some(id)) => Err(Problem::not_found(format!(
            "no stored profile {id:?} here: the command line has no profile store; give the profile inline as \"profile\""
        ))),
        (None, None) => Err(Problem::invalid(vec![FieldError::new("profile", "give either \"profile_id\" or an inline \"profile\"")])),
    }
}

/// Parse a plan request. Broken JSON is a 400 problem; well-formed JSON of
/// the wrong shape (missing field, wrong type, unknown field, an array
/// where an object belongs) a 422 naming the field.
pub fn parse_plan_request(text: &str) -> Result<PlanRequest, Problem> {
    parse_json(text)
}

/// Request bodies that know which of their fields must be JSON objects.
///
/// serde's derived structs also accept a JSON array, read positionally
/// (`"camera": [50, 12, 640, 480]`); a client that sends one has made a
/// mistake, so such bodies are refused before they are read.
pub trait Shape {
    /// Dotted paths that must hold objects when present (`""` is the body).
    const OBJECTS: &'static [&'static str];
}

impl Shape for PlanRequest {
    const OBJECTS: &'static [&'static str] = &["", "profile", "profile.camera", "profile.gimbal", "platform", "roi"];
}

impl Shape for Profile {
    const OBJECTS: &'static [&'static str] = &["", "camera", "gimbal"];
}

fn check_objects(v: &serde_json::Value, paths: &[&str]) -> Result<(), Problem> {
    for path in paths {
        let mut cur = Some(v);
        for key in path.split('.').filter(|k| !k.is_empty()) {
            cur = cur.and_then(|c| c.as_object()).and_then(|o| o.get(key));
        }
        match cur {
            None | Some(serde_json::Value::Object(_)) => {}
            Some(serde_json::Value::Null) if !path.is_empty() => {}
            Some(other) => {
                let kind = match other {
                    serde_json::Value::Array(_) => "an array",
                    serde_json::Value::String(_) => "a string",
                    serde_json::Value::Number(_) => "a number",
                    serde_json::Value::Bool(_) => "a boolean",
                    _ => "null",
                };
                let field = if path.is_empty() { "body" } else { path };
                return Err(Problem::invalid(vec![FieldError::new(field, format!("must be a JSON object, got {kind}"))]));
            }
        }
    }
    Ok(())
}

/// Parse any request body with the error mapping of [`parse_plan_request`].
pub fn parse_json<T: serde::de::DeserializeOwned + Shape>(text: &str) -> Result<T, Problem> {
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| Problem::malformed(format!("the body is not valid JSON: {e}")))?;
    parse_value(value)
}

/// [`parse_json`] for a body already parsed as JSON (a batch item).
pub fn parse_value<T: serde::de::DeserializeOwned + Shape>(value: serde_json::Value) -> Result<T, Problem> {
    check_objects(&value, T::OBJECTS)?;
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let field = if path == "." { "body".to_string() } else { path };
        Problem::invalid(vec![FieldError::new(field, inner.to_string())])
    })
}
