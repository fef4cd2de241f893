//! The HTTP service: routes, handlers and middleware over the planning
//! library and the profile store. Handlers stay thin: parse, call the
//! library off the reactor, answer.

use super::dto::{PlanRequest, PlanResponse, Profile};
use super::problem::Problem;
use super::telemetry::{self, Metrics};
use super::{PlanConfig, parse_json};
use crate::geometry::FieldError;
use crate::store::{ProfileRecord, ProfileStore, StoreError};
use axum::body::{Body, Bytes};
use axum::extract::{DefaultBodyLimit, FromRequest, Path, Request, State};
use axum::http::{HeaderMap, HeaderValue, Method, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::Semaphore;
use utoipa::ToSchema;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

/// Service configuration (everything `stepstare serve` takes as flags).
#[derive(Debug, Clone)]
pub struct ServiceConfig {
    /// Planner limits.
    pub plan: PlanConfig,
    /// Largest request body in bytes.
    pub body_limit: usize,
    /// Largest number of requests in one batch.
    pub max_batch: usize,
    /// Every request is answered within this (504 otherwise).
    pub request_timeout: Duration,
    /// Planning work gives up after this (504); below `request_timeout`.
    pub plan_deadline: Duration,
    /// Requests in flight before new ones are shed with 503.
    pub max_in_flight: usize,
    /// Planner threads working at once; more requests queue.
    pub planner_threads: usize,
    /// Origins allowed by CORS (none by default).
    pub cors_origins: Vec<String>,
    /// When set, profile writes need `Authorization: Bearer <token>`.
    pub api_token: Option<String>,
}

impl Default for ServiceConfig {
    fn default() -> Self {
        ServiceConfig {
            plan: PlanConfig::default(),
            body_limit: 2 * 1024 * 1024,
            max_batch: 100,
            request_timeout: Duration::from_secs(5),
            plan_deadline: Duration::from_millis(4500),
            max_in_flight: 256,
            planner_threads: std::thread::available_parallelism().map_or(2, |n| n.get()),
            cors_origins: Vec::new(),
            api_token: None,
        }
    }
}

/// Shared state of the handlers.
#[derive(Clone)]
pub struct AppState {
    store: Arc<dyn ProfileStore>,
    cfg: Arc<ServiceConfig>,
    planners: Arc<Semaphore>,
    metrics: Arc<Metrics>,
}

impl AppState {
    /// State over `store` with `cfg`.
    pub fn new(store: Arc<dyn ProfileStore>, cfg: ServiceConfig) -> Self {
        let planners = Arc::new(Semaphore::new(cfg.planner_threads.max(1)));
        AppState { store, cfg: Arc::new(cfg), planners, metrics: Arc::new(Metrics::default()) }
    }

    /// Map a store error to its problem, counting unreachable-store errors.
    fn store_err(&self, e: StoreError, id: Option<&str>) -> Problem {
        if matches!(e, StoreError::Unavailable(_)) {
            self.metrics.store_error();
        }
        store_problem(e, id)
    }

    fn record(&self, plan: &PlanResponse) {
        self.metrics.plan(plan.method.name(), plan.cells.len(), plan.metrics.total_time_us * 1e-6);
    }
}

// ------------------------------------------------------------------ errors

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        let status = StatusCode::from_u16(self.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let body = serde_json::to_vec(&self).unwrap_or_else(|_| b"{}".to_vec());
        let mut r = (status, body).into_response();
        r.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static("application/problem+json"));
        if status == StatusCode::UNAUTHORIZED {
            r.headers_mut().insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        r
    }
}

fn store_problem(e: StoreError, id: Option<&str>) -> Problem {
    match e {
        StoreError::DuplicateName(n) => Problem {
            errors: vec![FieldError::new("name", format!("a profile named {n:?} already exists"))],
            ..Problem::new("duplicate-name", "Duplicate name", 409, format!("a profile named {n:?} already exists"))
        },
        StoreError::NotFound => Problem::not_found(format!("no profile with id {:?}", id.unwrap_or(""))),
        StoreError::VersionMismatch { current } => Problem::new(
            "stale-version",
            "Precondition failed",
            412,
            format!("If-Match names another version; the profile is at ETag \"{current}\""),
        ),
        StoreError::Unavailable(m) => Problem::new("store-unavailable", "Store unavailable", 503, m),
    }
}

fn internal(detail: impl Into<String>) -> Problem {
    Problem::new("internal", "Internal error", 500, detail)
}

/// Run blocking store work off the reactor.
async fn blocking<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> Result<T, Problem> {
    tokio::task::spawn_blocking(f).await.map_err(|e| internal(format!("a worker failed: {e}")))
}

// ---------------------------------------------------------------- extractor

/// A JSON body whose every failure is a problem: 415 for another media
/// type, 413 over the size limit, 400 for broken JSON, 422 naming the field
/// for JSON of the wrong shape.
pub struct JsonBody<T>(pub T);

impl<S: Send + Sync, T: serde::de::DeserializeOwned + super::Shape> FromRequest<S> for JsonBody<T> {
    type Rejection = Problem;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let ct = req.headers().get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or("");
        let essence = ct.split(';').next().unwrap_or("").trim().to_ascii_lowercase();
        if !(essence == "application/json" || (essence.starts_with("application/") && essence.ends_with("+json"))) {
            return Err(Problem::new(
                "unsupported-media-type",
                "Unsupported media type",
                415,
                format!("send the body as application/json (got {:?})", if ct.is_empty() { "no Content-Type" } else { ct }),
            ));
        }
        let bytes = Bytes::from_request(req, state).await.map_err(|rej| {
            if rej.status() == StatusCode::PAYLOAD_TOO_LARGE {
                Problem::new("body-too-large", "Body too large", 413, "the request body is larger than the configured limit")
            } else {
                Problem::malformed(format!("the body could not be read: {rej}"))
            }
        })?;
        let text = std::str::from_utf8(&bytes).map_err(|_| Problem::malformed("the body is not UTF-8"))?;
        parse_json(text).map(JsonBody)
    }
}

// ------------------------------------------------------------------ models

/// A stored profile as answered: the profile plus `id`, `created_at` and
/// `updated_at`.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct StoredProfile {
    /// Opaque id.
    pub id: String,
    /// Unique name.
    pub name: String,
    /// Camera intrinsics.
    pub camera: super::dto::CameraDto,
    /// Gimbal limits and dynamics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gimbal: Option<super::dto::GimbalDto>,
    /// Largest acceptable ground sample distance of the line of sight, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution_threshold_m: Option<f64>,
    /// Creation time, RFC 3339 UTC.
    pub created_at: String,
    /// Last write, RFC 3339 UTC.
    pub updated_at: String,
}

impl StoredProfile {
    fn profile(&self) -> Profile {
        Profile {
            name: Some(self.name.clone()),
            camera: self.camera.clone(),
            gimbal: self.gimbal.clone(),
            resolution_threshold_m: self.resolution_threshold_m,
        }
    }
}

fn stored(r: &ProfileRecord) -> Result<StoredProfile, Problem> {
    let p: Profile = serde_json::from_str(&r.body).map_err(|e| internal(format!("stored profile {} is unreadable: {e}", r.id)))?;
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

fn etag(version: u64) -> HeaderValue {
    HeaderValue::from_str(&format!("\"{version}\"")).expect("digits are a valid header")
}

fn with_etag(status: StatusCode, r: &ProfileRecord) -> Result<Response, Problem> {
    let mut resp = (status, axum::Json(stored(r)?)).into_response();
    resp.headers_mut().insert(header::ETAG, etag(r.version));
    Ok(resp)
}

/// `If-Match: "3"` → `Some(3)`; absent or `*` → `None`.
fn if_match(headers: &HeaderMap) -> Result<Option<u64>, Problem> {
    let Some(v) = headers.get(header::IF_MATCH) else { return Ok(None) };
    let s = v.to_str().unwrap_or("").trim();
    if s == "*" {
        return Ok(None);
    }
    let tag = s.strip_prefix("W/").unwrap_or(s).trim_matches('"');
    tag.parse::<u64>().map(Some).map_err(|_| Problem {
        errors: vec![FieldError::new("If-Match", "expected an ETag of this API, such as \"3\"")],
        ..Problem::new("bad-precondition", "Bad If-Match", 400, format!("If-Match {s:?} is not an ETag of this API"))
    })
}

/// Check the bearer token for profile writes when one is configured.
fn authorize(state: &AppState, headers: &HeaderMap) -> Result<(), Problem> {
    let Some(token) = state.cfg.api_token.as_deref() else { return Ok(()) };
    let given = headers.get(header::AUTHORIZATION).and_then(|v| v.to_str().ok()).and_then(|v| v.strip_prefix("Bearer ")).unwrap_or("");
    // Constant-time over the token's bytes: the comparison leaks no prefix.
    use subtle::ConstantTimeEq;
    if given.len() == token.len() && bool::from(given.as_bytes().ct_eq(token.as_bytes())) {
        Ok(())
    } else {
        Err(Problem::new("unauthorized", "Unauthorized", 401, "profile writes need Authorization: Bearer <token>"))
    }
}

fn validate_profile(p: &Profile) -> Result<String, Problem> {
    let mut errs = crate::coverage::validate_equipment(&p.camera.to_domain(), &p.gimbal_limits(), p.resolution_threshold_m);
    let name = p.name.clone().unwrap_or_default();
    if name.trim().is_empty() {
        errs.insert(0, FieldError::new("name", "a stored profile needs a non-empty name"));
    } else if name.chars().count() > 200 {
        errs.insert(0, FieldError::new("name", "at most 200 characters"));
    }
    if errs.is_empty() { Ok(name) } else { Err(Problem::invalid(errs)) }
}

fn profile_body(p: &Profile) -> String {
    let mut p = p.clone();
    p.name = None;
    serde_json::to_string(&p).expect("profiles serialise")
}

// ---------------------------------------------------------------- handlers

/// Register a camera and gimbal profile.
#[utoipa::path(
    post, path = "/v1/profiles", tag = "profiles",
    request_body = Profile,
    security((), ("bearer" = [])),
    responses(
        (status = 201, description = "Stored; `Location` names it, `ETag` is its version", body = StoredProfile,
         headers(("Location" = String, description = "/v1/profiles/{id}"), ("ETag" = String, description = "version"))),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 401, description = "Token required", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "Duplicate name", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid values", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Overloaded or store unreachable", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn create_profile(State(state): State<AppState>, headers: HeaderMap, JsonBody(p): JsonBody<Profile>) -> Result<Response, Problem> {
    authorize(&state, &headers)?;
    let name = validate_profile(&p)?;
    let body = profile_body(&p);
    let store = state.store.clone();
    let rec = blocking(move || store.create(&name, &body)).await?.map_err(|e| state.store_err(e, None))?;
    let mut resp = with_etag(StatusCode::CREATED, &rec)?;
    let loc = HeaderValue::from_str(&format!("/v1/profiles/{}", rec.id)).map_err(|e| internal(e.to_string()))?;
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
async fn list_profiles(State(state): State<AppState>) -> Result<Response, Problem> {
    let store = state.store.clone();
    let recs = blocking(move || store.list()).await?.map_err(|e| state.store_err(e, None))?;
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
async fn get_profile(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, Problem> {
    let store = state.store.clone();
    let key = id.clone();
    let rec = blocking(move || store.get(&key)).await?.map_err(|e| state.store_err(e, Some(&id)))?;
    let rec = rec.ok_or_else(|| store_problem(StoreError::NotFound, Some(&id)))?;
    with_etag(StatusCode::OK, &rec)
}

/// Replace a stored profile (optionally only at the version `If-Match` names).
#[utoipa::path(
    put, path = "/v1/profiles/{id}", tag = "profiles",
    params(("id" = String, Path, description = "Profile id"),
           ("If-Match" = Option<String>, Header, description = "Replace only at this ETag")),
    request_body = Profile,
    security((), ("bearer" = [])),
    responses(
        (status = 200, description = "Replaced; `ETag` is the new version", body = StoredProfile, headers(("ETag" = String))),
        (status = 400, description = "Malformed JSON or If-Match", body = Problem, content_type = "application/problem+json"),
        (status = 401, description = "Token required", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown id", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "Duplicate name", body = Problem, content_type = "application/problem+json"),
        (status = 412, description = "Stale If-Match", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid values", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Store unreachable", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn replace_profile(
    State(state): State<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
    JsonBody(p): JsonBody<Profile>,
) -> Result<Response, Problem> {
    authorize(&state, &headers)?;
    let version = if_match(&headers)?;
    let name = validate_profile(&p)?;
    let body = profile_body(&p);
    let store = state.store.clone();
    let key = id.clone();
    let rec = blocking(move || store.replace(&key, &name, &body, version)).await?.map_err(|e| state.store_err(e, Some(&id)))?;
    with_etag(StatusCode::OK, &rec)
}

/// Delete a stored profile (optionally only at the version `If-Match` names).
#[utoipa::path(
    delete, path = "/v1/profiles/{id}", tag = "profiles",
    params(("id" = String, Path, description = "Profile id"),
           ("If-Match" = Option<String>, Header, description = "Delete only at this ETag")),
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
async fn delete_profile(State(state): State<AppState>, Path(id): Path<String>, headers: HeaderMap) -> Result<StatusCode, Problem> {
    authorize(&state, &headers)?;
    let version = if_match(&headers)?;
    let store = state.store.clone();
    let key = id.clone();
    blocking(move || store.delete(&key, version)).await?.map_err(|e| state.store_err(e, Some(&id)))?;
    Ok(StatusCode::NO_CONTENT)
}

/// Resolve the profile a plan request names (inline or stored).
async fn resolve_profile(state: &AppState, req: &PlanRequest, prefix: &str) -> Result<(Profile, String), Problem> {
    match (&req.profile, &req.profile_id) {
        (Some(p), None) => {
            if p.name.as_ref().is_some_and(|n| n.trim().is_empty() || n.chars().count() > 200) {
                return Err(Problem::invalid(vec![FieldError::new(format!("{prefix}profile.name"), "when given, 1 to 200 characters")]));
            }
            Ok((p.clone(), format!("{prefix}profile.")))
        }
        (Some(_), Some(_)) => Err(Problem::invalid(vec![FieldError::new(
            format!("{prefix}profile_id"),
            "give either \"profile_id\" or an inline \"profile\", not both",
        )])),
        (None, Some(id)) => {
            let store = state.store.clone();
            let key = id.clone();
            let rec = blocking(move || store.get(&key)).await?.map_err(|e| state.store_err(e, Some(id)))?;
            let rec = rec.ok_or_else(|| Problem::not_found(format!("no stored profile with id {id:?} ({prefix}profile_id)")))?;
            Ok((stored(&rec)?.profile(), "profile.".to_string()))
        }
        (None, None) => {
            Err(Problem::invalid(vec![FieldError::new(format!("{prefix}profile"), "give either \"profile_id\" or an inline \"profile\"")]))
        }
    }
}

/// The 504 of planning that ran out of time.
fn planning_timeout(detail: String) -> Problem {
    Problem::new("timeout", "Planning timed out", 504, detail)
}

/// Run planner work on a blocking thread, at most `planner_threads` at once
/// (the rest queue), and give up on it after the plan deadline.
async fn run_planner<T: Send + 'static>(state: &AppState, f: impl FnOnce() -> T + Send + 'static) -> Result<T, Problem> {
    let deadline = state.cfg.plan_deadline;
    let work = async {
        let _permit = state.planners.acquire().await.map_err(|_| internal("the planner pool is closed"))?;
        blocking(f).await
    };
    match tokio::time::timeout(deadline, work).await {
        Ok(r) => r,
        Err(_) => Err(planning_timeout(format!("planning did not finish within {} ms", deadline.as_millis()))),
    }
}

/// Plan the coverage (and path) of one ROI.
#[utoipa::path(
    post, path = "/v1/plans", tag = "plans",
    request_body = PlanRequest,
    responses(
        (status = 200, description = "The plan; with `format: geojson` or `Accept: application/geo+json` an RFC 7946 FeatureCollection", content(
            (PlanResponse = "application/json"),
            (Object = "application/geo+json"),
        )),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown profile_id", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid values or too many cells", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Overloaded", body = Problem, content_type = "application/problem+json"),
        (status = 504, description = "Timed out", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn create_plan(State(state): State<AppState>, headers: HeaderMap, JsonBody(req): JsonBody<PlanRequest>) -> Result<Response, Problem> {
    let (profile, prefix) = resolve_profile(&state, &req, "").await?;
    let cfg = state.cfg.plan;
    let accept_geojson = headers.get_all(header::ACCEPT).iter().filter_map(|v| v.to_str().ok()).any(|v| v.contains("application/geo+json"));
    let geojson = super::wants_geojson(&req) || accept_geojson;
    let (answer, collection) = run_planner(&state, move || super::plan_body(&req, &profile, &prefix, &cfg, geojson)).await??;
    state.record(&answer);
    match collection {
        Some(fc) => Ok(([(header::CONTENT_TYPE, "application/geo+json")], fc.to_string()).into_response()),
        None => Ok(axum::Json(answer).into_response()),
    }
}

impl super::Shape for BatchRequest {
    const OBJECTS: &'static [&'static str] = &[""];
}

/// The plan of one ROI as an SVG picture: ROI, footprints, centres in
/// visiting order, path, nadir and heading, scale bar, metrics.
#[utoipa::path(
    post, path = "/v1/plans/svg", tag = "plans",
    request_body = PlanRequest,
    responses(
        (status = 200, description = "The plan as a picture", body = String, content_type = "image/svg+xml"),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown profile_id", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid values or too many cells", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Overloaded", body = Problem, content_type = "application/problem+json"),
        (status = 504, description = "Timed out", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn create_plan_svg(State(state): State<AppState>, JsonBody(req): JsonBody<PlanRequest>) -> Result<Response, Problem> {
    let (profile, prefix) = resolve_profile(&state, &req, "").await?;
    let cfg = state.cfg.plan;
    let (answer, picture) = run_planner(&state, move || super::plan_svg(&req, &profile, &prefix, &cfg)).await??;
    state.record(&answer);
    Ok(([(header::CONTENT_TYPE, "image/svg+xml")], picture).into_response())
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

/// Answers of a batch, in request order: each a plan or a problem.
#[derive(Debug, Serialize, ToSchema)]
pub struct BatchResponse {
    /// One entry per request.
    #[schema(value_type = Vec<BatchItem>)]
    pub results: Vec<serde_json::Value>,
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

/// Name a batch item's fields from the batch: `roi.radius_m` of item 3 is
/// `requests[3].roi.radius_m`.
fn in_batch(mut p: Problem, i: usize) -> Problem {
    for e in &mut p.errors {
        e.field = if e.field == "body" { format!("requests[{i}]") } else { format!("requests[{i}].{}", e.field) };
    }
    p.detail = format!("requests[{i}]: {}", p.detail);
    p
}

/// Plan several ROIs; one bad item fails only itself.
#[utoipa::path(
    post, path = "/v1/plans/batch", tag = "plans",
    request_body = BatchRequest,
    responses(
        (status = 200, description = "One result per request, in order", body = BatchResponse),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Not a batch, empty, or over the batch cap", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Overloaded", body = Problem, content_type = "application/problem+json"),
        (status = 504, description = "Timed out", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn create_batch(State(state): State<AppState>, JsonBody(batch): JsonBody<BatchRequest>) -> Result<Response, Problem> {
    let max = state.cfg.max_batch;
    if batch.requests.is_empty() || batch.requests.len() > max {
        return Err(Problem::invalid(vec![FieldError::new(
            "requests",
            format!("a batch holds 1 to {max} requests, got {}", batch.requests.len()),
        )]));
    }
    // Resolve every item's profile first (store access is async), then plan
    // all of them in one blocking task.
    if let Some(i) = batch.requests.iter().position(|v| !v.is_object()) {
        return Err(Problem::invalid(vec![FieldError::new(format!("requests[{i}]"), "each request must be a JSON object")]));
    }
    let mut items: Vec<Result<(PlanRequest, Profile, String), Problem>> = Vec::with_capacity(batch.requests.len());
    for v in batch.requests {
        let item = match super::parse_value::<PlanRequest>(v) {
            Ok(req) => resolve_profile(&state, &req, "").await.map(|(p, pre)| (req, p, pre)),
            Err(p) => Err(p),
        };
        items.push(item);
    }
    let cfg = state.cfg.plan;
    // The items share the planner's deadline: once it has passed, the
    // remaining items are answered as timed out instead of being planned
    // for an answer nobody will read; PSO items get only the time left.
    // (90 % of it, so that the batch still answers item by item before the
    // whole request's planner deadline turns it into one 504.)
    let deadline = std::time::Instant::now() + state.cfg.plan_deadline.mul_f64(0.9);
    let results = run_planner(&state, move || {
        items
            .into_iter()
            .enumerate()
            .map(|(i, item)| {
                let left = deadline.saturating_duration_since(std::time::Instant::now());
                if left.is_zero() {
                    return Err(in_batch(planning_timeout("the batch's planning deadline passed before this item".into()), i));
                }
                let mut cfg = cfg;
                cfg.plan.pso.time_budget = cfg.plan.pso.time_budget.min(left);
                item.and_then(|(req, profile, prefix)| super::plan_body(&req, &profile, &prefix, &cfg, super::wants_geojson(&req)))
                    .map_err(|p| in_batch(p, i))
            })
            .collect::<Vec<_>>()
    })
    .await?;
    let results = results
        .into_iter()
        .map(|r| {
            match r {
                Ok((plan, collection)) => {
                    state.record(&plan);
                    match collection {
                        Some(fc) => Ok(fc),
                        None => serde_json::to_value(plan),
                    }
                }
                Err(p) => serde_json::to_value(p),
            }
            .unwrap_or(serde_json::Value::Null)
        })
        .collect();
    Ok(axum::Json(BatchResponse { results }).into_response())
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

/// Readiness: the profile store answers.
#[utoipa::path(
    get, path = "/readyz", tag = "operations",
    responses(
        (status = 200, description = "Ready", body = Status),
        (status = 503, description = "Store unreachable", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn readyz(State(state): State<AppState>) -> Result<axum::Json<Status>, Problem> {
    let store = state.store.clone();
    blocking(move || store.ping()).await?.map_err(|e| state.store_err(e, None))?;
    Ok(axum::Json(Status { status: "ready".into() }))
}

// ------------------------------------------------------------------- router

/// The OpenAPI document and the API routes, from one source.
pub fn api_router() -> (axum::Router<AppState>, utoipa::openapi::OpenApi) {
    OpenApiRouter::with_openapi(super::openapi::base())
        .routes(routes!(create_profile))
        .routes(routes!(list_profiles))
        .routes(routes!(get_profile))
        .routes(routes!(replace_profile))
        .routes(routes!(delete_profile))
        .routes(routes!(create_plan))
        .routes(routes!(create_batch))
        .routes(routes!(create_plan_svg))
        .routes(routes!(healthz))
        .routes(routes!(readyz))
        .split_for_parts()
}

/// The OpenAPI document as served at `/openapi.json` and checked in as
/// `openapi/openapi.json`.
pub fn openapi_json() -> String {
    spec_text(&api_router().1)
}

fn spec_text(doc: &utoipa::openapi::OpenApi) -> String {
    let mut s = doc.to_pretty_json().expect("the OpenAPI document serialises");
    s.push('\n');
    s
}

async fn not_found(method: Method, uri: axum::http::Uri) -> Problem {
    Problem { instance: Some(uri.path().to_string()), ..Problem::not_found(format!("no route for {method} {}", uri.path())) }
}

/// Give bodiless error answers from the framework and middleware (405 with
/// its `Allow`, timeouts, panics) a problem body, keeping their headers.
async fn problem_bodies(req: Request, next: axum::middleware::Next) -> Response {
    let path = req.uri().path().to_string();
    let resp = next.run(req).await;
    let status = resp.status();
    if status.as_u16() < 400 || resp.headers().contains_key(header::CONTENT_TYPE) {
        return resp;
    }
    let (mut parts, _) = resp.into_parts();
    let detail = match status {
        StatusCode::METHOD_NOT_ALLOWED => match parts.headers.get(header::ALLOW).and_then(|v| v.to_str().ok()).filter(|a| !a.is_empty()) {
            Some(allow) => format!("{path} does not support this method; allowed: {allow}"),
            None => format!("{path} does not support this method; the Allow header lists the ones it does"),
        },
        StatusCode::GATEWAY_TIMEOUT | StatusCode::REQUEST_TIMEOUT => "the request was not answered in time".to_string(),
        _ => status.canonical_reason().unwrap_or("error").to_string(),
    };
    let kind = status.canonical_reason().unwrap_or("error").to_ascii_lowercase().replace(' ', "-");
    let p = Problem { instance: Some(path), ..Problem::new(&kind, status.canonical_reason().unwrap_or("Error"), status.as_u16(), detail) };
    let body = serde_json::to_vec(&p).unwrap_or_default();
    parts.headers.insert(header::CONTENT_TYPE, HeaderValue::from_static("application/problem+json"));
    parts.headers.remove(header::CONTENT_LENGTH);
    Response::from_parts(parts, Body::from(body))
}

fn panic_problem(_: Box<dyn std::any::Any + Send + 'static>) -> Response {
    tracing::error!("a handler panicked");
    internal("the server hit an internal error while answering; it keeps serving").into_response()
}

async fn overloaded(err: tower::BoxError) -> Problem {
    if err.is::<tower::load_shed::error::Overloaded>() {
        Problem::new("overloaded", "Service overloaded", 503, "too many requests in flight; retry shortly")
    } else if err.is::<tower::timeout::error::Elapsed>() {
        Problem::new("timeout", "Timed out", 504, "the request was not answered in time")
    } else {
        internal(format!("middleware failed: {err}"))
    }
}

/// The whole application: API routes, the spec, the docs and middleware.
pub fn app(state: AppState) -> axum::Router {
    app_with(state, axum::Router::new())
}

/// [`app`] with `extra` routes behind the same middleware (tests use it to
/// check what the middleware does with a panicking or slow handler).
pub fn app_with(state: AppState, extra: axum::Router<AppState>) -> axum::Router {
    use tower::ServiceBuilder;
    use tower_http::cors::{AllowOrigin, CorsLayer};
    let cfg = state.cfg.clone();
    let metrics = state.metrics.clone();
    let (api, doc) = api_router();
    let spec = spec_text(&doc);
    let origins: Vec<HeaderValue> = cfg.cors_origins.iter().filter_map(|o| HeaderValue::from_str(o).ok()).collect();
    let cors = CorsLayer::new()
        .allow_origin(AllowOrigin::list(origins))
        .allow_methods([Method::GET, Method::POST, Method::PUT, Method::DELETE])
        .allow_headers([header::CONTENT_TYPE, header::AUTHORIZATION, header::IF_MATCH, header::ACCEPT])
        .expose_headers([header::ETAG, header::LOCATION]);
    let request_id = axum::http::HeaderName::from_static("x-request-id");
    api.route(
        "/openapi.json",
        axum::routing::get(move || {
            let spec = spec.clone();
            async move { ([(header::CONTENT_TYPE, "application/json")], spec) }
        }),
    )
    .route("/metrics", axum::routing::get(telemetry::metrics_handler).with_state(metrics.clone()))
    .merge(super::docs::router())
    .merge(super::preview::router())
    .merge(extra)
    .fallback(not_found)
    .layer(axum::middleware::from_fn_with_state(metrics, telemetry::observe))
    .layer(DefaultBodyLimit::max(cfg.body_limit))
    .with_state(state)
    .layer(
        ServiceBuilder::new()
            .layer(axum::middleware::from_fn(problem_bodies))
            .layer(tower_http::catch_panic::CatchPanicLayer::custom(panic_problem))
            .layer(tower_http::request_id::SetRequestIdLayer::new(request_id.clone(), tower_http::request_id::MakeRequestUuid))
            .layer(tower_http::trace::TraceLayer::new_for_http())
            .layer(tower_http::request_id::PropagateRequestIdLayer::new(request_id))
            .layer(cors)
            .layer(tower_http::compression::CompressionLayer::new())
            .layer(axum::error_handling::HandleErrorLayer::new(overloaded))
            .layer(tower::timeout::TimeoutLayer::new(cfg.request_timeout))
            .load_shed()
            .layer(tower::limit::GlobalConcurrencyLimitLayer::new(cfg.max_in_flight)),
    )
}

/// Serve `app` on `listener` until `shutdown` resolves, then drain open
/// requests for at most `drain`.
pub async fn run(
    listener: tokio::net::TcpListener,
    state: AppState,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
    drain: Duration,
) -> std::io::Result<()> {
    run_app(listener, app(state), shutdown, drain).await
}

/// [`run`] for an already built application.
pub async fn run_app(
    listener: tokio::net::TcpListener,
    app: axum::Router,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
    drain: Duration,
) -> std::io::Result<()> {
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let server = axum::serve(listener, app).with_graceful_shutdown(async move {
        shutdown.await;
        let _ = tx.send(());
    });
    tokio::select! {
        r = server => r,
        _ = async move {
            if rx.await.is_ok() {
                tokio::time::sleep(drain).await;
            } else {
                std::future::pending::<()>().await;
            }
        } => {
            tracing::warn!(drain_ms = drain.as_millis() as u64, "requests still open after the drain deadline; stopping");
            Ok(())
        }
    }
}
