//! Operations: liveness, readiness and metrics. These routes sit outside
//! the in-flight limit, so that a container's health check does not flap
//! while the service sheds plan requests under overload.

use super::state::AppState;
use super::telemetry;
use crate::api::error::{ApiError, Problem};
use axum::extract::State;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

/// The operations routes (`/metrics` is added beside them, outside the spec).
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(healthz)).routes(routes!(readyz))
}

/// The `/metrics` route (Prometheus text, not part of the JSON API).
pub fn metrics(state: &AppState) -> axum::Router<AppState> {
    axum::Router::new().route("/metrics", axum::routing::get(telemetry::metrics_handler).with_state(state.metrics.clone()))
}

/// Service status.
#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct Status {
    /// `ok` or `ready`.
    pub status: String,
}

/// Liveness: the process answers.
#[utoipa::path(get, path = "/healthz", tag = "operations", responses((status = 200, description = "Alive", body = Status)))]
async fn healthz() -> axum::Json<Status> {
    axum::Json(Status { status: "ok".into() })
}

/// Readiness: the profile store answers, and the server is not shutting
/// down.
#[utoipa::path(
    get, path = "/readyz", tag = "operations",
    responses(
        (status = 200, description = "Ready", body = Status),
        (status = 503, description = "Store unreachable, or shutting down", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn readyz(State(state): State<AppState>) -> Result<axum::Json<Status>, ApiError> {
    if state.shutting_down() {
        return Err(ApiError::ShuttingDown);
    }
    state.store(|s| s.ping()).await?;
    Ok(axum::Json(Status { status: "ready".into() }))
}
