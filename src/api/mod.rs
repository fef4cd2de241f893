//! The service's and the CLI's side of planning: JSON bodies ([`dto`]),
//! their parsing ([`parse`]), the one planning entry point ([`plan`]), the
//! renderers of its result ([`dto::PlanResponse::from_planned`],
//! [`geojson`], [`svg`]), the error type ([`error`]) and the HTTP service
//! ([`http`]). Degrees and millimetres live here only: everything is
//! converted to radians and metres before the library sees it.

// An `ApiError` travels only on the error path, once per request: boxing it
// would buy nothing measurable.
#![allow(clippy::result_large_err)]

mod docs;
pub mod dto;
pub mod error;
pub mod geojson;
pub mod http;
mod openapi;
pub mod parse;
pub mod plan;
mod preview;
pub mod qgc;
pub mod svg;
mod telemetry;

pub use dto::{PlanRequest, PlanResponse, Profile};
pub use error::{ApiError, Problem};
pub use parse::{Shape, parse_json, parse_plan_request, parse_value};
pub use plan::{Limits, Planned};

/// A rendered answer: the body and its media type.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    /// `application/json` or `application/geo+json`.
    pub content_type: &'static str,
    /// The body.
    pub body: String,
}

/// Render `p` in `format`: a plan answer, an RFC 7946 FeatureCollection or
/// a QGroundControl mission.
pub fn render(p: &Planned, format: dto::OutputFormat) -> Result<Rendered, ApiError> {
    match format {
        dto::OutputFormat::Geojson => {
            let fc = self::geojson::feature_collection(p)?;
            Ok(Rendered { content_type: "application/geo+json", body: fc.to_string() })
        }
        dto::OutputFormat::QgcPlan => Ok(Rendered { content_type: "application/json", body: qgc::plan_file(p, p.pointing)?.to_string() }),
        dto::OutputFormat::Json => {
            let answer = PlanResponse::from_planned(p)?;
            let body = serde_json::to_string(&answer).map_err(|e| ApiError::Internal(format!("the answer did not serialise: {e}")))?;
            Ok(Rendered { content_type: "application/json", body })
        }
    }
}
