//! `/v1/plans`: one plan, a batch, a picture.

use super::extract::{AcceptGeoJson, JsonBody};
use super::profiles::load;
use super::state::{AppState, Lane};
use crate::api::Names;
use crate::api::convert::{Converted, ProfileSource, convert, profile_source};
use crate::api::dto::{OutputFormat, PlanRequest, PlanResponse};
use crate::api::error::{ApiError, Problem};
use crate::api::render::{Rendered, render, svg};
use crate::api::{Shape, parse_value};
use crate::budget::Budget;
use crate::planner::{Cost, Planned, Prepared, Quick, Request, prepare, prepare_quick};
use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

/// The plan routes.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(create_plan)).routes(routes!(create_batch)).routes(routes!(create_plan_svg))
}

/// `req` with its profile, inline or stored, in the planner's terms.
async fn converted(state: &AppState, req: &PlanRequest, accepted: Option<OutputFormat>) -> Result<Converted, ApiError> {
    match profile_source(req)? {
        ProfileSource::Inline(p) => convert(req, p, accepted),
        ProfileSource::Stored(id) => convert(req, &load(state, id, "profile_id").await?.profile(), accepted),
    }
}

impl AppState {
    fn record(&self, p: &Planned) {
        self.metrics.plan(p.method.name(), p.coverage.cells.len(), p.times.total.as_secs_f64());
    }

    /// Plan one request where its cost calls for: a quick plan on this
    /// worker thread; otherwise validation and the estimate run in the
    /// interactive lane, a cheap plan finishes there, an expensive one moves
    /// to the expensive lane.
    async fn planned(&self, req: Request, names: Names) -> Result<Planned, ApiError> {
        let limits = self.cfg.limits;
        let quick = prepare_quick(&req, &limits).map_err(|e| names.plan_error(e))?;
        if let Quick::Ready(prepared) = quick {
            // It cannot be abandoned halfway (no await inside), but it ends
            // within about a millisecond at worst (the exact tour of 16
            // cells), and it still stops at the deadline.
            let budget = Budget::until(std::time::Instant::now() + self.cfg.plan_deadline);
            let planned = prepared.run(&budget).map_err(|e| names.plan_error(e))?;
            self.record(&planned);
            return Ok(planned);
        }
        let step = self
            .plan(Lane::Interactive, move |budget| {
                let prepared = match quick {
                    Quick::Estimated(p) => *p,
                    Quick::Validated(p) => p.estimated()?,
                    _ => prepare(&req, &limits)?,
                };
                match prepared.cost() {
                    Cost::Cheap => prepared.run(budget).map(|p| Step::Done(Box::new(p))),
                    Cost::Expensive => Ok(Step::Expensive(Box::new(prepared))),
                }
            })
            .await?
            .map_err(|e| names.plan_error(e))?;
        let planned = match step {
            Step::Done(p) => *p,
            Step::Expensive(prepared) => {
                self.plan(Lane::Expensive, move |budget| prepared.run(budget)).await?.map_err(|e| names.plan_error(e))?
            }
        };
        self.record(&planned);
        Ok(planned)
    }
}

enum Step {
    Done(Box<Planned>),
    Expensive(Box<Prepared>),
}

fn answer(r: Rendered) -> Response {
    ([(header::CONTENT_TYPE, r.content_type)], r.body).into_response()
}

/// Plan the coverage (and path) of one ROI.
#[utoipa::path(
    post, path = "/v1/plans", tag = "plans",
    request_body = PlanRequest,
    responses(
        (status = 200, description = "The plan; with `format: geojson`, or `Accept` preferring `application/geo+json` (q-values honoured), an RFC 7946 FeatureCollection", content(
            (PlanResponse = "application/json"),
            (Object = "application/geo+json"),
        )),
        (status = 404, description = "Unknown profile_id", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid values, an ROI that cannot be planned, or too many cells", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn create_plan(
    State(state): State<AppState>,
    accept: AcceptGeoJson,
    JsonBody(req): JsonBody<PlanRequest>,
) -> Result<Response, ApiError> {
    let Converted { request, output, names } = converted(&state, &req, accept.0.then_some(OutputFormat::Geojson)).await?;
    let planned = state.planned(request, names).await?;
    Ok(answer(render(&planned, &output)?))
}

/// The plan of one ROI as an SVG picture: ROI, footprints, centres in
/// visiting order, path, nadir and heading, scale bar, metrics.
#[utoipa::path(
    post, path = "/v1/plans/svg", tag = "plans",
    request_body = PlanRequest,
    responses(
        (status = 200, description = "The plan as a picture", body = String, content_type = "image/svg+xml"),
        (status = 404, description = "Unknown profile_id", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid values, an ROI that cannot be planned, or too many cells", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn create_plan_svg(State(state): State<AppState>, JsonBody(req): JsonBody<PlanRequest>) -> Result<Response, ApiError> {
    let Converted { request, names, .. } = converted(&state, &req, None).await?;
    let planned = state.planned(request, names).await?;
    Ok(([(header::CONTENT_TYPE, "image/svg+xml")], svg::render(&planned)?).into_response())
}

/// A batch of plan requests.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct BatchRequest {
    /// The plan requests (each a `PlanRequest`), answered in order. Items are
    /// checked one by one: an invalid item gets its own problem in `results`
    /// and fails only itself.
    #[schema(value_type = Vec<Object>, min_items = 1, max_items = 100)]
    pub requests: Vec<serde_json::Value>,
}

impl Shape for BatchRequest {
    const OBJECTS: &'static [&'static str] = &[""];
}

/// Answers of a batch, in request order: each a plan or a problem.
#[derive(Debug, Serialize, ToSchema)]
pub struct BatchResponse {
    /// One entry per request.
    #[schema(value_type = Vec<BatchItem>)]
    pub results: Vec<Box<serde_json::value::RawValue>>,
}

/// One batch answer: a plan, or the problem of that request alone.
#[derive(Serialize, ToSchema)]
#[serde(untagged)]
#[allow(dead_code)]
pub enum BatchItem {
    /// A plan.
    Plan(PlanResponse),
    /// The problem with this request.
    Problem(Problem),
}

/// Plan several ROIs; one bad item fails only itself. The whole batch is
/// one job of the expensive lane.
#[utoipa::path(
    post, path = "/v1/plans/batch", tag = "plans",
    request_body = BatchRequest,
    responses(
        (status = 200, description = "One result per request, in order", body = BatchResponse),
        (status = 422, description = "Not a batch, empty, or over the batch cap", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn create_batch(State(state): State<AppState>, JsonBody(batch): JsonBody<BatchRequest>) -> Result<Response, ApiError> {
    let max = state.cfg.max_batch;
    if batch.requests.is_empty() || batch.requests.len() > max {
        return Err(ApiError::invalid("requests", format!("a batch holds 1 to {max} requests, got {}", batch.requests.len())));
    }
    if let Some(i) = batch.requests.iter().position(|v| !v.is_object()) {
        return Err(ApiError::invalid(format!("requests[{i}]"), "each request must be a JSON object"));
    }
    // Resolve every item's profile first (store access is async), then plan
    // all of them in one blocking job.
    let mut items: Vec<Result<Converted, ApiError>> = Vec::with_capacity(batch.requests.len());
    for v in batch.requests {
        let item = match parse_value::<PlanRequest>(v) {
            Ok(req) => converted(&state, &req, None).await,
            Err(e) => Err(e),
        };
        items.push(item);
    }
    let limits = state.cfg.limits;
    // The items share the planner's budget: once it has run out, the
    // remaining items are answered as timed out instead of being planned for
    // an answer nobody reads. 90 % of it, so that the batch still answers
    // item by item before the whole job's deadline turns it into one 504.
    let share = state.cfg.plan_deadline.mul_f64(0.9);
    let results = state
        .plan(Lane::Expensive, move |budget| {
            let budget = budget.at_most(std::time::Instant::now() + share);
            items
                .into_iter()
                .enumerate()
                .map(|(i, item)| {
                    let result = if budget.is_spent() {
                        Err(ApiError::Timeout("the batch's planning deadline passed before this item".into()))
                    } else {
                        item.and_then(|c| {
                            let planned = prepare(&c.request, &limits).and_then(|p| p.run(&budget)).map_err(|e| c.names.plan_error(e))?;
                            Ok((render(&planned, &c.output)?, planned))
                        })
                    };
                    result.map_err(|e| e.problem().in_batch(i))
                })
                .collect::<Vec<_>>()
        })
        .await?;
    let mut out = Vec::with_capacity(results.len());
    for r in results {
        let text = match r {
            Ok((rendered, planned)) => {
                state.record(&planned);
                let mut body = rendered.body;
                // An item of the array, not a document: no newline of its own.
                body.truncate(body.trim_end().len());
                body
            }
            Err(p) => p.to_json(),
        };
        out.push(serde_json::value::RawValue::from_string(text).map_err(|e| ApiError::Internal(e.to_string()))?);
    }
    let mut body = serde_json::to_string(&BatchResponse { results: out }).map_err(|e| ApiError::Internal(e.to_string()))?;
    body.push('\n');
    Ok(answer(Rendered { content_type: "application/json", body }))
}
