//! `/v1/plans`: one plan, or its picture.

use super::extract::{AcceptGeoJson, JsonBody};
use super::profiles::load;
use super::state::{AppState, Lane, Queue};
use crate::api::Names;
use crate::api::convert::{Converted, ProfileSource, convert_on, profile_source};
use crate::api::dto::{OutputFormat, PlanFeatureCollection, PlanJsonAnswer, PlanRequest, TerrainDto};
use crate::api::error::{ApiError, Problem};
use crate::api::render::{Rendered, render, svg};
use crate::budget::Budget;
use crate::planner::{Cost, PlanError, Planned, Prepared, Quick, Request, prepare, prepare_quick};
use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

/// The plan routes.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(create_plan)).routes(routes!(create_plan_svg))
}

/// `req` with its profile, inline or stored, and its stored terrain, in
/// the planner's terms.
pub(super) async fn converted(state: &AppState, req: &PlanRequest, accepted: Option<OutputFormat>) -> Result<Converted, ApiError> {
    let source = profile_source(req)?;
    let dem = match &req.terrain {
        Some(TerrainDto::Dem { terrain_id }) if req.platform.position_wgs84.is_some() => Some(super::grids::grid(state, terrain_id).await?),
        _ => None,
    };
    match source {
        ProfileSource::Inline(p) => convert_on(req, p, accepted, dem),
        ProfileSource::Stored(id) => convert_on(req, &load(state, id, "profile_id").await?.profile(), accepted, dem),
    }
}

impl AppState {
    fn record(&self, p: &Planned) {
        self.metrics.plan(p.method.name(), p.coverage.cells.len(), p.times.total.as_secs_f64());
    }

    /// Plan one request where its cost calls for: a quick plan on this
    /// worker thread; otherwise validation and the estimate run in the
    /// interactive lane, a cheap plan finishes there, an expensive one moves
    /// to the expensive lane. `queue` says whether waiting for a lane counts
    /// against the deadline.
    pub(super) async fn planned(&self, req: Request, names: Names, queue: Queue) -> Result<Planned, ApiError> {
        let limits = self.cfg.limits;
        // A planner stopped by its deadline says which setting that is.
        let failed = |e: PlanError| if matches!(e, PlanError::Cancelled(_)) { self.timed_out() } else { names.plan_error(e) };
        let quick = prepare_quick(&req, &limits).map_err(failed)?;
        if let Quick::Ready(prepared) = quick {
            // It cannot be abandoned halfway (no await inside), but it ends
            // within about a millisecond at worst (the exact tour of 16
            // cells), and it still stops at the deadline.
            let budget = Budget::until(std::time::Instant::now() + self.cfg.plan_deadline);
            let planned = prepared.run(&budget).map_err(failed)?;
            self.record(&planned);
            return Ok(planned);
        }
        let step = self
            .plan(Lane::Interactive, queue, move |budget| {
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
            .map_err(failed)?;
        let planned = match step {
            Step::Done(p) => *p,
            Step::Expensive(prepared) => self.plan(Lane::Expensive, queue, move |budget| prepared.run(budget)).await?.map_err(failed)?,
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
        (status = 200, description = "The plan; with `format: qgc_plan` a QGroundControl mission; with `format: geojson`, or `Accept` preferring `application/geo+json` (q-values honoured), an RFC 7946 FeatureCollection", content(
            (PlanJsonAnswer = "application/json"),
            (PlanFeatureCollection = "application/geo+json"),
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
    let planned = state.planned(request, names, Queue::Counted).await?;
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
    let planned = state.planned(request, names, Queue::Counted).await?;
    Ok(([(header::CONTENT_TYPE, "image/svg+xml")], svg::render(&planned)?).into_response())
}
