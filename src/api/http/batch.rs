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
use crate::api::dto::{PlanRequest, PlanResponse};
use crate::api::error::{ApiError, Problem};
use crate::api::render::render;
use crate::api::{Shape, parse_plan_request, parse_value};
use axum::body::{Body, Bytes};
use axum::extract::{FromRequest, Query, Request, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use futures_util::stream::{FuturesOrdered, FuturesUnordered, Stream, StreamExt};
use serde::{Deserialize, Serialize};
use std::pin::Pin;
use std::task::{Context, Poll};
use utoipa::{IntoParams, ToSchema};
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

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

/// One line of a streamed batch's answer.
#[derive(Serialize, ToSchema)]
pub struct BatchLine {
    /// The input line this answers, counted from 0 (blank lines count).
    pub index: u64,
    /// The status a single `POST /v1/plans` of this line would have had.
    pub status: u16,
    /// The answer (a plan, or what `format` asks for), when `status` is 200.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<PlanResponse>)]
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
        return Ok(stream(state, req.into_body(), query.order));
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
enum Input {
    /// An element of a JSON batch.
    Value(serde_json::Value),
    /// A line of an NDJSON batch, or why it could not be read as one.
    Line(Result<Bytes, ApiError>),
}

/// One item's answer: the rendered plan (one JSON value, no newline), or
/// its problem. Planned in a task of its own, aborted when dropped (the
/// batch was abandoned).
struct Item(tokio::task::JoinHandle<Result<String, Problem>>);

impl Item {
    fn spawn(state: AppState, input: Input) -> Self {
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

/// The answer lines of a streamed batch, written by a driver task that
/// reads the body, spawns the items and forwards their answers; the
/// driver ends (aborting what is left) when this body is dropped.
fn stream(state: AppState, body: Body, order: Order) -> Response {
    let (tx, rx) = tokio::sync::mpsc::channel::<Bytes>(16);
    tokio::spawn(drive(state, body, order, tx));
    let lines =
        futures_util::stream::unfold(rx, |mut rx| async move { rx.recv().await.map(|b| (Ok::<_, std::convert::Infallible>(b), rx)) });
    ([(header::CONTENT_TYPE, NDJSON)], Body::from_stream(lines)).into_response()
}

/// Items waiting to be written, in input or completion order.
enum Pending {
    Input(FuturesOrdered<Indexed>),
    Completion(FuturesUnordered<Indexed>),
}

type Indexed = Pin<Box<dyn Future<Output = (u64, Result<String, Problem>)> + Send>>;

impl Pending {
    fn push(&mut self, f: Indexed) {
        match self {
            Pending::Input(q) => q.push_back(f),
            Pending::Completion(q) => q.push(f),
        }
    }

    fn len(&self) -> usize {
        match self {
            Pending::Input(q) => q.len(),
            Pending::Completion(q) => q.len(),
        }
    }

    async fn next(&mut self) -> Option<(u64, Result<String, Problem>)> {
        match self {
            Pending::Input(q) => q.next().await,
            Pending::Completion(q) => q.next().await,
        }
    }
}

async fn drive(state: AppState, body: Body, order: Order, tx: tokio::sync::mpsc::Sender<Bytes>) {
    let in_flight = state.cfg.batch_in_flight.max(1);
    let max_lines = state.cfg.max_batch_lines;
    let idle = state.cfg.connections.idle_timeout;
    let mut lines = Lines::new(body.into_data_stream());
    let mut pending = match order {
        Order::Input => Pending::Input(FuturesOrdered::new()),
        Order::Completion => Pending::Completion(FuturesUnordered::new()),
    };
    let mut reading = true;
    while reading || pending.len() > 0 {
        tokio::select! {
            biased;
            () = tx.closed() => return,
            Some((index, result)) = pending.next(), if pending.len() > 0 => {
                if tx.send(line_bytes(index, result)).await.is_err() {
                    return;
                }
            }
            next = tokio::time::timeout(idle, lines.next()), if reading && pending.len() < in_flight => match next {
                Err(_) => {
                    // The client stopped sending: answer what was read.
                    reading = false;
                    let e = ApiError::Timeout(format!(
                        "no byte of the body arrived for {} ms (--idle-timeout-ms); the lines from here on were not read",
                        idle.as_millis()
                    ));
                    pending.push(Box::pin(std::future::ready((lines.index, Err(e.problem())))));
                }
                Ok(None) => reading = false,
                Ok(Some((index, _))) if index >= max_lines as u64 => {
                    reading = false;
                    let e = ApiError::BodyTooLarge(format!(
                        "a streamed batch holds at most {max_lines} lines (--max-batch-lines); the lines from here on were not read"
                    ));
                    pending.push(Box::pin(std::future::ready((index, Err(e.problem())))));
                }
                Ok(Some((index, line))) => {
                    // A body that breaks off (the client went away) ends the
                    // batch after what was read.
                    reading = !matches!(line, Err(Broken::Read(_)));
                    let line = line.map_err(Broken::into_error);
                    if line.as_ref().is_ok_and(|l| l.iter().all(u8::is_ascii_whitespace)) {
                        continue;
                    }
                    let item = Item::spawn(state.clone(), Input::Line(line));
                    pending.push(Box::pin(async move { (index, item.await) }));
                }
            },
        }
    }
}

fn line_bytes(index: u64, result: Result<String, Problem>) -> Bytes {
    let text = match result {
        // The rendered plan is already one JSON value; wrapping it by hand
        // spares parsing it again (a `RawValue` would be checked).
        Ok(plan) => format!("{{\"index\":{index},\"status\":200,\"plan\":{plan}}}\n"),
        Err(p) => {
            let line = BatchLine { index, status: p.status, plan: None, problem: Some(p) };
            serde_json::to_string(&line).map_or_else(|_| format!("{{\"index\":{index},\"status\":500}}\n"), |t| t + "\n")
        }
    };
    Bytes::from(text)
}

/// Why a line is not a request to plan.
enum Broken {
    /// Longer than [`MAX_LINE_BYTES`] (its bytes were skipped).
    TooLong,
    /// The body could not be read on.
    Read(String),
}

impl Broken {
    fn into_error(self) -> ApiError {
        match self {
            Broken::TooLong => ApiError::BodyTooLarge(format!(
                "the line is longer than {MAX_LINE_BYTES} bytes, the most one line of a streamed batch may hold"
            )),
            Broken::Read(e) => ApiError::Malformed(format!("the body could not be read on: {e}")),
        }
    }
}

/// The lines of a body stream, each numbered from 0, with at most
/// [`MAX_LINE_BYTES`] of one held at a time.
struct Lines<S> {
    body: S,
    buf: Vec<u8>,
    chunk: Bytes,
    index: u64,
    skipping: bool,
    done: bool,
}

impl<S: Stream<Item = Result<Bytes, axum::Error>> + Unpin> Lines<S> {
    fn new(body: S) -> Self {
        Lines { body, buf: Vec::new(), chunk: Bytes::new(), index: 0, skipping: false, done: false }
    }

    async fn next(&mut self) -> Option<(u64, Result<Bytes, Broken>)> {
        loop {
            if let Some(nl) = self.chunk.iter().position(|&b| b == b'\n') {
                let head = self.chunk.split_to(nl + 1);
                let line = &head[..nl];
                let skipped = std::mem::replace(&mut self.skipping, false);
                let whole = if self.buf.is_empty() {
                    Bytes::copy_from_slice(line)
                } else {
                    self.buf.extend_from_slice(line);
                    Bytes::from(std::mem::take(&mut self.buf))
                };
                let result = if skipped || whole.len() > MAX_LINE_BYTES { Err(Broken::TooLong) } else { Ok(whole) };
                return Some(self.numbered(result));
            }
            if !self.chunk.is_empty() {
                let rest = std::mem::take(&mut self.chunk);
                if self.skipping || self.buf.len() + rest.len() > MAX_LINE_BYTES {
                    self.skipping = true;
                    self.buf = Vec::new();
                } else {
                    self.buf.extend_from_slice(&rest);
                }
            }
            if self.done {
                return None;
            }
            match self.body.next().await {
                Some(Ok(chunk)) => self.chunk = chunk,
                Some(Err(e)) => {
                    self.done = true;
                    return Some(self.numbered(Err(Broken::Read(e.to_string()))));
                }
                None => {
                    self.done = true;
                    // A last line without its newline.
                    if self.skipping || !self.buf.is_empty() {
                        let result = if std::mem::take(&mut self.skipping) {
                            Err(Broken::TooLong)
                        } else {
                            Ok(Bytes::from(std::mem::take(&mut self.buf)))
                        };
                        return Some(self.numbered(result));
                    }
                    return None;
                }
            }
        }
    }

    fn numbered(&mut self, r: Result<Bytes, Broken>) -> (u64, Result<Bytes, Broken>) {
        let i = self.index;
        self.index += 1;
        (i, r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines_of(chunks: &[&[u8]]) -> Vec<(u64, Result<Vec<u8>, bool>)> {
        let chunks: Vec<Result<Bytes, axum::Error>> = chunks.iter().map(|c| Ok(Bytes::copy_from_slice(c))).collect();
        let mut lines = Lines::new(futures_util::stream::iter(chunks));
        let rt = tokio::runtime::Builder::new_current_thread().build().unwrap();
        rt.block_on(async {
            let mut out = Vec::new();
            while let Some((i, l)) = lines.next().await {
                out.push((i, l.map(|b| b.to_vec()).map_err(|e| matches!(e, Broken::TooLong))));
            }
            out
        })
    }

    /// Lines split anywhere across chunks come out whole and numbered; a
    /// last line without its newline counts; an overlong line is reported
    /// once and the next line is read whole.
    #[test]
    fn lines_across_chunks() {
        let got = lines_of(&[b"ab", b"c\n\nd", b"e\nf"]);
        assert_eq!(got, vec![(0, Ok(b"abc".to_vec())), (1, Ok(vec![])), (2, Ok(b"de".to_vec())), (3, Ok(b"f".to_vec()))]);
        let long = vec![b'x'; MAX_LINE_BYTES + 1];
        let mut second = long.clone();
        second.extend_from_slice(b"\nok\n");
        let got = lines_of(&[&long[..10], &long[10..], b"\nok\n"]);
        assert_eq!(got, vec![(0, Err(true)), (1, Ok(b"ok".to_vec()))]);
        let got = lines_of(&[&second]);
        assert_eq!(got, vec![(0, Err(true)), (1, Ok(b"ok".to_vec()))]);
        let exact = vec![b'y'; MAX_LINE_BYTES];
        let got = lines_of(&[&exact[..5], &exact[5..]]);
        assert_eq!(got, vec![(0, Ok(exact.clone()))]);
    }
}
