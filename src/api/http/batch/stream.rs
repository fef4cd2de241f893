//! The streamed batch: a driver task reads the body line by line, spawns
//! an item per line while fewer than `batch_in_flight` are planned or
//! waiting, and forwards their answer lines in input or completion order.

use super::lines::{Broken, Lines};
use super::{BatchLine, Input, Item, NDJSON, Order};
use crate::api::error::{ApiError, Problem};
use crate::api::http::state::AppState;
use axum::body::{Body, Bytes};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use futures_util::stream::{FuturesOrdered, FuturesUnordered, StreamExt};
use std::pin::Pin;

/// The answer lines of a streamed batch, written by a driver task that
/// reads the body, spawns the items and forwards their answers; the
/// driver ends (aborting what is left) when this body is dropped.
///
/// The body's first bytes are awaited before the answer begins: that read
/// is what sends a client's `Expect: 100-continue` its `100 Continue`
/// (curl sends it with bodies over a megabyte, then waits a second for it).
pub(super) async fn answer(state: AppState, body: Body, order: Order) -> Response {
    let mut body = body.into_data_stream();
    let first = tokio::time::timeout(state.cfg.connections.idle_timeout, body.next()).await.unwrap_or(None);
    let body = futures_util::stream::iter(first).chain(body);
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

async fn drive<S>(state: AppState, body: S, order: Order, tx: tokio::sync::mpsc::Sender<Bytes>)
where
    S: futures_util::Stream<Item = Result<Bytes, axum::Error>> + Unpin + Send + 'static,
{
    let in_flight = state.cfg.batch_in_flight.max(1);
    let max_lines = state.cfg.max_batch_lines;
    let idle = state.cfg.connections.idle_timeout;
    let mut lines = Lines::new(body);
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
