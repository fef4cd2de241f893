//! `/v1/profiles`: registered cameras and gimbals.

use super::extract::{IfMatch, JsonBody, WriteToken};
use super::state::AppState;
use crate::api::convert::stored_profile;
use crate::api::dto::{CameraDto, GimbalDto, Profile};
use crate::api::error::{ApiError, Problem};
use crate::store::{ProfileRecord, StoreError};
use axum::extract::{Path, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

/// The profile routes.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(create_profile, list_profiles)).routes(routes!(get_profile, replace_profile, delete_profile))
}

/// A stored profile as answered: the profile plus `id`, `created_at` and
/// `updated_at`.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct StoredProfile {
    /// Opaque id.
    pub id: String,
    /// Unique name.
    pub name: String,
    /// Camera intrinsics.
    pub camera: CameraDto,
    /// Gimbal limits and dynamics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gimbal: Option<GimbalDto>,
    /// Largest acceptable ground sample distance of the line of sight, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution_threshold_m: Option<f64>,
    /// Creation time, RFC 3339 UTC.
    pub created_at: String,
    /// Last write, RFC 3339 UTC.
    pub updated_at: String,
}

impl StoredProfile {
    /// The profile a plan uses.
    pub fn profile(&self) -> Profile {
        Profile {
            name: Some(self.name.clone()),
            camera: self.camera.clone(),
            gimbal: self.gimbal.clone(),
            resolution_threshold_m: self.resolution_threshold_m,
        }
    }
}

/// The answer form of a stored record.
pub fn stored(r: &ProfileRecord) -> Result<StoredProfile, ApiError> {
    let p: Profile =
        serde_json::from_str(&r.body).map_err(|e| ApiError::Internal(format!("stored profile {} is unreadable: {e}", r.id)))?;
    Ok(StoredProfile {
        id: r.id.clone(),
        name: r.name.clone(),
        camera: p.camera,
        gimbal: p.gimbal,
        resolution_threshold_m: p.resolution_threshold_m,
        created_at: r.created_at.clone(),
        updated_at: r.updated_at.clone(),
    })
}

/// The stored profile `id`, or a 404 naming `field`.
pub async fn load(state: &AppState, id: &str, field: &str) -> Result<StoredProfile, ApiError> {
    let rec = state.profile_record(id).await?;
    let rec = rec.ok_or_else(|| ApiError::NotFound(format!("no stored profile with id {id:?} ({field})")))?;
    stored(&rec)
}

fn with_etag(status: StatusCode, r: &ProfileRecord) -> Result<Response, ApiError> {
    let mut resp = (status, axum::Json(stored(r)?)).into_response();
    let tag = HeaderValue::from_str(&format!("\"{}\"", r.version)).map_err(|e| ApiError::Internal(e.to_string()))?;
    resp.headers_mut().insert(header::ETAG, tag);
    Ok(resp)
}

fn not_found(id: &str) -> ApiError {
    ApiError::NotFound(format!("no profile with id {id:?}"))
}

/// The version a conditional write may replace: the current one when
/// `If-Match` names it (strongly), else a 412 (404 for an unknown id).
async fn precondition(state: &AppState, id: &str, cond: &IfMatch) -> Result<Option<u64>, ApiError> {
    if *cond == IfMatch::Any {
        return Ok(None);
    }
    let rec = state.profile_record(id).await?.ok_or_else(|| not_found(id))?;
    if cond.matches(rec.version) {
        // The store re-checks the version atomically with the write.
        Ok(Some(rec.version))
    } else {
        Err(StoreError::VersionMismatch { current: rec.version }.into())
    }
}

fn store_err(id: &str) -> impl Fn(ApiError) -> ApiError + '_ {
    move |e| if matches!(e, ApiError::NotFound(_)) { not_found(id) } else { e }
}

/// Register a camera and gimbal profile.
#[utoipa::path(
    post, path = "/v1/profiles", tag = "profiles",
    request_body = Profile,
    security((), ("bearer" = [])),
    responses(
        (status = 201, description = "Stored; `Location` names it, `ETag` is its version", body = StoredProfile,
         headers(("Location" = String, description = "/v1/profiles/{id}"), ("ETag" = String, description = "version"))),
        (status = 401, description = "Token required", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "Duplicate name", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid values", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn create_profile(State(state): State<AppState>, _: WriteToken, JsonBody(p): JsonBody<Profile>) -> Result<Response, ApiError> {
    let (name, body) = stored_profile(&p)?;
    let rec = state.store(move |s| s.create(&name, &body)).await?;
    let mut resp = with_etag(StatusCode::CREATED, &rec)?;
    let loc = HeaderValue::from_str(&format!("/v1/profiles/{}", rec.id)).map_err(|e| ApiError::Internal(e.to_string()))?;
    resp.headers_mut().insert(header::LOCATION, loc);
    Ok(resp)
}

/// List every stored profile, oldest first.
#[utoipa::path(
    get, path = "/v1/profiles", tag = "profiles",
    responses(
        (status = 200, description = "All profiles", body = Vec<StoredProfile>),
        (status = 503, description = "Store unreachable", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn list_profiles(State(state): State<AppState>) -> Result<Response, ApiError> {
    let recs = state.store(|s| s.list()).await?;
    let out: Vec<StoredProfile> = recs.iter().map(stored).collect::<Result<_, _>>()?;
    Ok(axum::Json(out).into_response())
}

/// One stored profile.
#[utoipa::path(
    get, path = "/v1/profiles/{id}", tag = "profiles",
    params(("id" = String, Path, description = "Profile id")),
    responses(
        (status = 200, description = "The profile; `ETag` is its version", body = StoredProfile, headers(("ETag" = String))),
        (status = 404, description = "Unknown id", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Store unreachable", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn get_profile(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, ApiError> {
    let rec = state.profile_record(&id).await?.ok_or_else(|| not_found(&id))?;
    with_etag(StatusCode::OK, &rec)
}

/// Replace a stored profile (optionally only at a version `If-Match` names).
#[utoipa::path(
    put, path = "/v1/profiles/{id}", tag = "profiles",
    params(("id" = String, Path, description = "Profile id"),
           ("If-Match" = Option<String>, Header, description = "Replace only at one of these ETags (strong comparison)")),
    request_body = Profile,
    security((), ("bearer" = [])),
    responses(
        (status = 200, description = "Replaced; `ETag` is the new version", body = StoredProfile, headers(("ETag" = String))),
        (status = 401, description = "Token required", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown id", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "Duplicate name", body = Problem, content_type = "application/problem+json"),
        (status = 412, description = "Stale If-Match", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid values", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn replace_profile(
    State(state): State<AppState>,
    Path(id): Path<String>,
    _: WriteToken,
    cond: IfMatch,
    JsonBody(p): JsonBody<Profile>,
) -> Result<Response, ApiError> {
    let (name, body) = stored_profile(&p)?;
    let version = precondition(&state, &id, &cond).await?;
    let key = id.clone();
    let rec = state.store(move |s| s.replace(&key, &name, &body, version)).await.map_err(store_err(&id))?;
    with_etag(StatusCode::OK, &rec)
}

/// Delete a stored profile (optionally only at a version `If-Match` names).
#[utoipa::path(
    delete, path = "/v1/profiles/{id}", tag = "profiles",
    params(("id" = String, Path, description = "Profile id"),
           ("If-Match" = Option<String>, Header, description = "Delete only at one of these ETags (strong comparison)")),
    security((), ("bearer" = [])),
    responses(
        (status = 204, description = "Deleted"),
        (status = 400, description = "Malformed If-Match", body = Problem, content_type = "application/problem+json"),
        (status = 401, description = "Token required", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown id", body = Problem, content_type = "application/problem+json"),
        (status = 412, description = "Stale If-Match", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Store unreachable", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn delete_profile(
    State(state): State<AppState>,
    Path(id): Path<String>,
    _: WriteToken,
    cond: IfMatch,
) -> Result<StatusCode, ApiError> {
    let version = precondition(&state, &id, &cond).await?;
    let key = id.clone();
    state.store(move |s| s.delete(&key, version)).await.map_err(store_err(&id))?;
    Ok(StatusCode::NO_CONTENT)
}
