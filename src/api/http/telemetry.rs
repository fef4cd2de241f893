//! Prometheus metrics and the one-line-per-request log.

use axum::extract::{MatchedPath, Request, State};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::{Histogram, exponential_buckets};
use prometheus_client::registry::Registry;
use std::sync::Arc;
use std::time::Instant;

/// Labels of the per-request series.
#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct RouteStatus {
    route: String,
    status: u16,
}

/// Labels of the per-method series.
#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct MethodLabel {
    method: String,
}

type HistogramFamily<L> = Family<L, Histogram, fn() -> Histogram>;

fn latency_histogram() -> Histogram {
    // 50 µs … about 1.6 s.
    Histogram::new(exponential_buckets(50e-6, 2.0, 16))
}

/// The service's metrics and their registry.
pub struct Metrics {
    registry: Registry,
    requests: Family<RouteStatus, Counter>,
    latency: HistogramFamily<RouteStatus>,
    in_flight: Gauge,
    plans: Family<MethodLabel, Counter>,
    planner_seconds: HistogramFamily<MethodLabel>,
    cells: Histogram,
    store_errors: Counter,
    abandoned: Counter,
}

impl Default for Metrics {
    fn default() -> Self {
        let mut registry = Registry::with_prefix("stepstare");
        let requests = Family::<RouteStatus, Counter>::default();
        registry.register("http_requests", "HTTP requests by route template and status", requests.clone());
        let latency: HistogramFamily<RouteStatus> = Family::new_with_constructor(latency_histogram);
        registry.register("http_request_duration_seconds", "HTTP request latency by route template and status", latency.clone());
        let in_flight = Gauge::default();
        registry.register("http_requests_in_flight", "HTTP requests being answered", in_flight.clone());
        let plans = Family::<MethodLabel, Counter>::default();
        registry.register("plans", "Plans answered, by coverage method", plans.clone());
        let planner_seconds: HistogramFamily<MethodLabel> = Family::new_with_constructor(latency_histogram);
        registry.register("planner_duration_seconds", "Coverage plus path planning time, by method", planner_seconds.clone());
        let cells = Histogram::new(exponential_buckets(1.0, 2.0, 13));
        registry.register("plan_cells", "Cells per answered plan", cells.clone());
        let store_errors = Counter::default();
        registry.register("store_errors", "Profile store calls that failed to reach the database", store_errors.clone());
        let abandoned = Counter::default();
        registry.register(
            "http_requests_abandoned",
            "Requests dropped before their answer (client gone or outer timeout)",
            abandoned.clone(),
        );
        Metrics { registry, requests, latency, in_flight, plans, planner_seconds, cells, store_errors, abandoned }
    }
}

impl Metrics {
    /// Record an answered plan.
    pub fn plan(&self, method: &str, cells: usize, seconds: f64) {
        let label = MethodLabel { method: method.to_string() };
        self.plans.get_or_create(&label).inc();
        self.planner_seconds.get_or_create(&label).observe(seconds);
        self.cells.observe(cells as f64);
    }

    /// Record a store call that could not reach the database.
    pub fn store_error(&self) {
        self.store_errors.inc();
    }

    /// The exposition text.
    pub fn render(&self) -> String {
        let mut out = String::new();
        prometheus_client::encoding::text::encode(&mut out, &self.registry).expect("writing to a String cannot fail");
        out
    }
}

/// Serve the metrics in the OpenMetrics text format (which Prometheus scrapes).
pub async fn metrics_handler(State(m): State<Arc<Metrics>>) -> Response {
    ([(axum::http::header::CONTENT_TYPE, "application/openmetrics-text; version=1.0.0; charset=utf-8")], m.render()).into_response()
}

/// Count, time and log every request: one log line at INFO with the request
/// id, method, route template, status and latency.
///
/// The bookkeeping lives in a drop guard: when an outer layer (the request
/// timeout, a closed connection) drops this future before the answer, the
/// in-flight gauge still goes down and the request is still logged, as
/// abandoned.
pub async fn observe(State(m): State<Arc<Metrics>>, req: Request, next: Next) -> Response {
    let route = req.extensions().get::<MatchedPath>().map_or_else(|| "unmatched".to_string(), |p| p.as_str().to_string());
    let id = req.headers().get("x-request-id").and_then(|v| v.to_str().ok()).unwrap_or("").to_string();
    let mut guard = InFlight { m: m.clone(), start: Instant::now(), route, method: req.method().to_string(), id, status: None };
    m.in_flight.inc();
    let resp = next.run(req).await;
    guard.status = Some(resp.status().as_u16());
    resp
}

/// One request in flight; counts and logs it when dropped.
struct InFlight {
    m: Arc<Metrics>,
    start: Instant,
    route: String,
    method: String,
    id: String,
    /// `None` until the answer is ready: dropped before that, the request
    /// was abandoned.
    status: Option<u16>,
}

impl Drop for InFlight {
    fn drop(&mut self) {
        self.m.in_flight.dec();
        let secs = self.start.elapsed().as_secs_f64();
        let (id, method, route) = (&self.id, &self.method, &self.route);
        match self.status {
            Some(status) => {
                let labels = RouteStatus { route: route.clone(), status };
                self.m.requests.get_or_create(&labels).inc();
                self.m.latency.get_or_create(&labels).observe(secs);
                tracing::info!(request_id = %id, method = %method, route = %route, status, latency_ms = secs * 1e3, "request");
            }
            None => {
                self.m.abandoned.inc();
                tracing::info!(request_id = %id, method = %method, route = %route, latency_ms = secs * 1e3, "request abandoned before its answer");
            }
        }
    }
}
