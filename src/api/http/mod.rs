//! The HTTP service: a router per resource (`profiles`, `plans`,
//! `ops`), merged here under one middleware stack, and the server loop.
//! Handlers stay thin: extractors, one call, `?`. What only HTTP needs
//! lives here too: the metrics, the OpenAPI document, the documentation
//! and the preview page.

mod batch;
mod docs;
mod extract;
mod grids;
mod middleware;
mod openapi;
mod ops;
mod plans;
mod preview;
mod profiles;
mod server;
mod state;
mod telemetry;
mod terrains;

pub use batch::{BatchItem, BatchLine, BatchRequest, BatchResponse, MAX_LINE_BYTES, Order};
pub use extract::{AcceptGeoJson, EntityTag, IfMatch, JsonBody, quality};
pub use ops::Status;
pub use profiles::StoredProfile;
pub use server::{Connections, serve};
pub use state::{AppState, Lane};

use crate::planner::Limits;
use axum::extract::DefaultBodyLimit;
use axum::http::{HeaderValue, Method, header};
use std::time::Duration;
use utoipa::Modify;
use utoipa_axum::router::OpenApiRouter;

/// Service configuration (everything `stepstare serve` takes as flags).
#[derive(Debug, Clone)]
pub struct ServiceConfig {
    /// Planner limits.
    pub limits: Limits,
    /// Largest request body in bytes.
    pub body_limit: usize,
    /// Largest number of requests in one JSON batch.
    pub max_batch: usize,
    /// Items of one batch planned or waiting to be written at once; a
    /// streamed batch's body is not read further while that many are.
    pub batch_in_flight: usize,
    /// Largest number of lines in one streamed (NDJSON) batch.
    pub max_batch_lines: usize,
    /// Largest terrain file accepted, bytes (413 above).
    pub max_terrain_bytes: usize,
    /// Largest decoded terrain grid, bytes: an upload whose grid would
    /// need more is refused (413), so that every stored terrain fits the
    /// terrain cache.
    pub terrain_cache_bytes: usize,
    /// Every request is answered within this (504 otherwise).
    pub request_timeout: Duration,
    /// Planning work gives up after this (504); below `request_timeout`.
    pub plan_deadline: Duration,
    /// Requests in flight before new ones are shed with 503 (operations
    /// endpoints are not counted).
    pub max_in_flight: usize,
    /// Planner threads for cheap plans at once; more requests queue.
    pub planner_threads: usize,
    /// Planner threads for expensive work (baselines, big plans, batches).
    pub expensive_threads: usize,
    /// Origins allowed by CORS (none by default).
    pub cors_origins: Vec<String>,
    /// When set, profile and terrain writes need `Authorization: Bearer <token>`.
    pub api_token: Option<String>,
    /// Open connections and their timeouts.
    pub connections: Connections,
}

/// A batch's items in flight per planner thread, by default: enough to
/// keep every lane busy while answers wait to be written.
pub const BATCH_IN_FLIGHT_PER_THREAD: usize = 4;

impl Default for ServiceConfig {
    /// The service's defaults, the ones `stepstare serve` documents.
    fn default() -> Self {
        let planner_threads = std::thread::available_parallelism().map_or(2, |n| n.get());
        ServiceConfig {
            limits: Limits::default(),
            body_limit: 2 * 1024 * 1024,
            max_batch: 100,
            batch_in_flight: BATCH_IN_FLIGHT_PER_THREAD * planner_threads,
            max_batch_lines: 1_000_000,
            max_terrain_bytes: 64 << 20,
            terrain_cache_bytes: 256 << 20,
            request_timeout: Duration::ZERO,
            plan_deadline: Duration::ZERO,
            max_in_flight: 256,
            planner_threads,
            expensive_threads: 1,
            cors_origins: Vec::new(),
            api_token: None,
            connections: Connections::default(),
        }
        .with_request_timeout(Duration::from_secs(5))
    }
}

impl ServiceConfig {
    /// This configuration answering every request within `timeout`: the
    /// planner gives up a little before (90 %), so the answer is its own
    /// 504 problem, and PSO stops searching at half of it to answer with
    /// its best plan so far rather than the deadline's 504.
    pub fn with_request_timeout(mut self, timeout: Duration) -> Self {
        self.request_timeout = timeout;
        self.plan_deadline = timeout.mul_f64(0.9);
        let pso = &mut self.limits.coverage.pso;
        pso.time_budget = crate::coverage::PsoOptions::default().time_budget.min(timeout.mul_f64(0.5));
        self
    }
}

/// The transport problems every body-taking operation can answer, added to
/// the spec once instead of per handler.
struct TransportProblems;

impl Modify for TransportProblems {
    fn modify(&self, api: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::{ContentBuilder, Ref, ResponseBuilder};
        let problem = |desc: &str| {
            ResponseBuilder::new()
                .description(desc)
                .content("application/problem+json", ContentBuilder::new().schema(Some(Ref::from_schema_name("Problem"))).build())
                .build()
        };
        let shared = [
            ("400", "Malformed JSON or header"),
            ("413", "Body too large"),
            ("415", "Not JSON"),
            ("503", "Overloaded or store unreachable"),
            ("504", "Timed out"),
        ];
        for item in api.paths.paths.values_mut() {
            for op in [&mut item.post, &mut item.put].into_iter().flatten() {
                if op.request_body.is_none() {
                    continue;
                }
                for (code, desc) in shared {
                    op.responses.responses.entry(code.to_string()).or_insert_with(|| problem(desc).into());
                }
            }
        }
    }
}

/// The routes, apart by the limits they sit behind, and the OpenAPI
/// document of them all.
struct Routes {
    /// Answered within the request timeout.
    api: axum::Router<AppState>,
    /// Batches: each item within the planning deadline, the whole as long
    /// as its items take (a streamed one as long as its body).
    batch: axum::Router<AppState>,
    /// Operations, outside the in-flight limit.
    ops: axum::Router<AppState>,
    doc: utoipa::openapi::OpenApi,
}

fn routers() -> Routes {
    let (api, mut doc) = OpenApiRouter::with_openapi(openapi::base())
        .merge(profiles::router())
        .merge(terrains::router())
        .merge(plans::router())
        .split_for_parts();
    let (batch, batch_doc) = batch::router().split_for_parts();
    let (ops, ops_doc) = ops::router().split_for_parts();
    doc.merge(batch_doc);
    doc.merge(ops_doc);
    TransportProblems.modify(&mut doc);
    Routes { api, batch, ops, doc }
}

/// The OpenAPI document as served at `/openapi.json` and checked in as
/// `openapi/openapi.json`.
pub fn openapi_json() -> String {
    spec_text(&routers().doc)
}

fn spec_text(doc: &utoipa::openapi::OpenApi) -> String {
    let mut s = doc.to_pretty_json().expect("the OpenAPI document serialises");
    s.push('\n');
    s
}

/// The whole application: API routes, the spec, the docs and middleware.
pub fn app(state: AppState) -> axum::Router {
    app_with(state, axum::Router::new())
}

/// [`app`] with `extra` routes behind the same middleware as the API (tests
/// use it to check what the middleware does with a panicking or slow handler).
pub fn app_with(state: AppState, extra: axum::Router<AppState>) -> axum::Router {
    use tower::ServiceBuilder;
    use tower_http::cors::{AllowOrigin, CorsLayer};
    let cfg = state.cfg.clone();
    let metrics = state.metrics.clone();
    let Routes { api, batch, ops, doc } = routers();
    let spec = spec_text(&doc);
    let origins: Vec<HeaderValue> = cfg.cors_origins.iter().filter_map(|o| HeaderValue::from_str(o).ok()).collect();
    let cors = CorsLayer::new()
        .allow_origin(AllowOrigin::list(origins))
        .allow_methods([Method::GET, Method::POST, Method::PUT, Method::DELETE])
        .allow_headers([header::CONTENT_TYPE, header::AUTHORIZATION, header::IF_MATCH, header::ACCEPT])
        .expose_headers([header::ETAG, header::LOCATION]);
    let request_id = axum::http::HeaderName::from_static("x-request-id");
    // One count of requests in flight over both stacks.
    let in_flight = std::sync::Arc::new(tokio::sync::Semaphore::new(cfg.max_in_flight));
    // Streamed lines go out as they are ready; a compressor would hold them.
    use tower_http::compression::Predicate;
    let compress = tower_http::compression::predicate::DefaultPredicate::new()
        .and(tower_http::compression::predicate::NotForContentType::new(batch::NDJSON));
    let limited = api
        .route(
            "/openapi.json",
            axum::routing::get(move || {
                let spec = spec.clone();
                async move { ([(header::CONTENT_TYPE, "application/json")], spec) }
            }),
        )
        .merge(docs::router())
        .merge(preview::router())
        .merge(extra)
        .layer(
            ServiceBuilder::new()
                .layer(axum::error_handling::HandleErrorLayer::new(middleware::overloaded))
                .layer(tower::timeout::TimeoutLayer::new(cfg.request_timeout))
                .load_shed()
                .layer(tower::limit::GlobalConcurrencyLimitLayer::with_semaphore(in_flight.clone())),
        );
    let batch = batch.layer(
        ServiceBuilder::new()
            .layer(axum::error_handling::HandleErrorLayer::new(middleware::overloaded))
            .load_shed()
            .layer(tower::limit::GlobalConcurrencyLimitLayer::with_semaphore(in_flight)),
    );
    axum::Router::new()
        .merge(ops)
        .merge(batch)
        .merge(ops::metrics(&state))
        .merge(limited)
        .fallback(middleware::not_found)
        .layer(axum::middleware::from_fn_with_state(metrics, telemetry::observe))
        .layer(DefaultBodyLimit::max(cfg.body_limit))
        .with_state(state)
        .layer(
            ServiceBuilder::new()
                .layer(axum::middleware::from_fn(middleware::problem_bodies))
                .layer(tower_http::catch_panic::CatchPanicLayer::custom(middleware::panic_problem))
                .layer(tower_http::request_id::SetRequestIdLayer::new(request_id.clone(), tower_http::request_id::MakeRequestUuid))
                .layer(tower_http::trace::TraceLayer::new_for_http())
                .layer(tower_http::request_id::PropagateRequestIdLayer::new(request_id))
                .layer(cors)
                .layer(tower_http::compression::CompressionLayer::new().compress_when(compress)),
        )
}

/// Serve `app` on `listener` until `shutdown` resolves, then drain open
/// requests for at most `drain`; the connections as `state` configures.
pub async fn run(
    listener: tokio::net::TcpListener,
    state: AppState,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
    drain: Duration,
) -> std::io::Result<()> {
    let connections = state.cfg.connections;
    serve(listener, app(state), connections, shutdown, drain).await
}

/// [`serve`] for an already built application, with the default
/// connection limits.
pub async fn run_app(
    listener: tokio::net::TcpListener,
    app: axum::Router,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
    drain: Duration,
) -> std::io::Result<()> {
    serve(listener, app, Connections::default(), shutdown, drain).await
}
