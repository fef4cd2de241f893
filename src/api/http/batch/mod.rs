//! `/v1/plans/batch`: many plan requests in one call, as one JSON document
//! answered whole, or as NDJSON streamed both ways.
//!
//! Every item is planned like a single `POST /v1/plans` (its own lanes, its
//! own deadline), in a task of its own so that items run on every core. At
//! most `batch_in_flight` items of one batch are planned or waiting to be
//! written at once; while that many are, the body is not read further, so a
//! batch of any size holds bounded memory, and a client that reads slowly
//! slows only its own batch.

use super::extract::JsonBody;
use super::plans::converted;
use super::state::{AppState, Queue};
use crate::api::dto::{PlanAnswer, PlanRequest};
use crate::api::error::{ApiError, Problem};
use crate::api::render::render;
use crate::api::{Shape, parse_plan_request, parse_value};
use axum::body::Bytes;
use axum::extract::{FromRequest, Query, Request, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use futures_util::stream::StreamExt;
use serde::{Deserialize, Serialize};
use std::pin::Pin;
use std::task::{Context, Poll};
use utoipa::{IntoParams, ToSchema};
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

mod lines;
mod stream;

/// The longest line of an NDJSON batch, bytes (without its newline).
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// The NDJSON media type.
pub const NDJSON: &str = "application/x-ndjson";

/// The batch route.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(create_batch))
}

/// A batch of plan requests.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct BatchRequest {
    /// The plan requests (each a `PlanRequest`), answered in order. Items are
    /// checked one by one: an invalid item gets its own problem in `results`
    /// and fails only itself.
    #[schema(value_type = Vec<PlanRequest>, min_items = 1, max_items = 100)]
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
    /// A plan, or what its `format` asks for.
    Plan(PlanAnswer),
    /// The problem with this request.
    Problem(Problem),
}

/// One line of a streamed batch's answer.
#[derive(Serialize, ToSchema)]
pub struct BatchLine {
    /// The input line this answers, counted from 0 (blank lines count).
    pub index: u64,
    /// The status a single `POST /v1/plans` of this line would have had.
    pub status: u16,
    /// The answer (a plan, or what `format` asks for), when `status` is 200.
    // Lines with a plan are written by hand around the rendered text
    // (`stream::line_bytes`), so this is `None` whenever it is serialised;
    // it is here for the schema.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<PlanAnswer>)]
    pub plan: Option<Box<serde_json::value::RawValue>>,
    /// What is wrong with this line, otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub problem: Option<Problem>,
}

/// In which order a streamed batch answers.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Order {
    /// Line `i` after every line before it (the default).
    #[default]
    Input,
    /// Each line as soon as it is planned.
    Completion,
}

/// Query of the batch route.
#[derive(Debug, Default, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct BatchQuery {
    /// `input` (default) or `completion`; only streamed batches honour it.
    #[serde(default)]
    #[param(inline)]
    pub order: Order,
}

/// Plan many ROIs; one bad item fails only itself.
///
/// With `content-type: application/x-ndjson` the body holds one plan request per line and the
/// answer streams one `BatchLine` per line as soon as it is planned (and,
/// unless `order=completion`, every line before it is). Every item is
/// planned as a single plan would be, with the same deadline. An NDJSON
/// body holds one `PlanRequest` object per line.
#[utoipa::path(
    post, path = "/v1/plans/batch", tag = "plans",
    params(BatchQuery),
    request_body(content(
        (BatchRequest = "application/json"),
        (String = "application/x-ndjson"),
    )),
    responses(
        (status = 200, description = "One result per request, in order; for an NDJSON body, one `BatchLine` per line", content(
            (BatchResponse = "application/json"),
            (BatchLine = "application/x-ndjson"),
        )),
        (status = 422, description = "Not a batch, empty, or over the batch cap", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn create_batch(
    State(state): State<AppState>,
    query: Result<Query<BatchQuery>, axum::extract::rejection::QueryRejection>,
    req: Request,
) -> Result<Response, ApiError> {
    let Query(query) = query.map_err(|e| ApiError::invalid("order", format!("expected input or completion ({})", e.body_text())))?;
    let ct = req.headers().get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or("");
    if ct.split(';').next().unwrap_or("").trim().eq_ignore_ascii_case(NDJSON) {
        return Ok(stream::answer(state, req.into_body(), query.order).await);
    }
    let JsonBody(batch) = JsonBody::<BatchRequest>::from_request(req, &state).await?;
    json_batch(state, batch).await
}

/// The JSON batch: every item planned like a streamed one, the answers
/// gathered into one document.
async fn json_batch(state: AppState, batch: BatchRequest) -> Result<Response, ApiError> {
    let max = state.cfg.max_batch;
    if batch.requests.is_empty() || batch.requests.len() > max {
        return Err(ApiError::invalid(
            "requests",
            format!(
                "a batch holds 1 to {max} requests, got {} (--max-batch); send more as an NDJSON batch (content-type: {NDJSON}), \
                 one request per line",
                batch.requests.len()
            ),
        ));
    }
    if let Some(i) = batch.requests.iter().position(|v| !v.is_object()) {
        return Err(ApiError::invalid(format!("requests[{i}]"), "each request must be a JSON object"));
    }
    let in_flight = state.cfg.batch_in_flight.max(1);
    let items = batch.requests.into_iter().map(|v| Item::spawn(state.clone(), Input::Value(v)));
    let results: Vec<Result<String, Problem>> = futures_util::stream::iter(items).buffered(in_flight).collect().await;
    let mut out = Vec::with_capacity(results.len());
    for (i, r) in results.into_iter().enumerate() {
        let text = r.unwrap_or_else(|p| p.in_batch(i).to_json());
        out.push(serde_json::value::RawValue::from_string(text).map_err(|e| ApiError::Internal(e.to_string()))?);
    }
    let mut body = serde_json::to_string(&BatchResponse { results: out }).map_err(|e| ApiError::Internal(e.to_string()))?;
    body.push('\n');
    Ok(([(header::CONTENT_TYPE, "application/json")], body).into_response())
}

/// What an item is planned from.
pub(super) enum Input {
    /// An element of a JSON batch.
    Value(serde_json::Value),
    /// A line of an NDJSON batch, or why it could not be read as one.
    Line(Result<Bytes, ApiError>),
}

/// One item's answer: the rendered plan (one JSON value, no newline), or
/// its problem. Planned in a task of its own, aborted when dropped (the
/// batch was abandoned).
pub(super) struct Item(tokio::task::JoinHandle<Result<String, Problem>>);

impl Item {
    pub(super) fn spawn(state: AppState, input: Input) -> Self {
        Item(tokio::spawn(async move { plan_item(&state, input).await.map_err(ApiError::problem) }))
    }
}

impl Future for Item {
    type Output = Result<String, Problem>;

    fn poll(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Self::Output> {
        Pin::new(&mut self.0).poll(cx).map(|r| r.unwrap_or_else(|e| Err(ApiError::Internal(format!("a batch item failed: {e}")).problem())))
    }
}

impl Drop for Item {
    fn drop(&mut self) {
        self.0.abort();
    }
}

async fn plan_item(state: &AppState, input: Input) -> Result<String, ApiError> {
    let req: PlanRequest = match input {
        Input::Value(v) => parse_value(v)?,
        Input::Line(line) => {
            let line = line?;
            parse_plan_request(std::str::from_utf8(&line).map_err(|_| ApiError::Malformed("the line is not UTF-8".into()))?)?
        }
    };
    let c = converted(state, &req, None).await?;
    let planned = state.planned(c.request, c.names, Queue::Free).await?;
    let mut body = render(&planned, &c.output)?.body;
    // An item of an array or a line, not a document: no newline of its own.
    body.truncate(body.trim_end().len());
    Ok(body)
}
