//! The server loop: connections accepted up to a cap, each served by
//! hyper's HTTP/1.1 and watched, so that a client that connects and then
//! stalls (an unfinished request head, or an idle keep-alive connection)
//! is closed after a timeout instead of holding its connection for ever.

use axum::body::Bytes;
use hyper::body::{Body, Frame, Incoming, SizeHint};
use hyper_util::rt::TokioIo;
use std::pin::Pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tower::ServiceExt;

/// What one client may hold: how many connections are open at once, and
/// how long a connection may sit without a request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Connections {
    /// Open connections at most; beyond it new ones wait in the listen
    /// backlog until one closes. Lowered to what the open-file limit
    /// allows, with a warning.
    pub max: usize,
    /// From the first byte of a request until its head (request line and
    /// headers) is complete; the connection is closed after it.
    pub header_read_timeout: Duration,
    /// A keep-alive connection with no request (not a byte since its last
    /// answer was sent, or since it was opened) is closed after it.
    pub idle_timeout: Duration,
}

impl Default for Connections {
    fn default() -> Self {
        Connections { max: 10_000, header_read_timeout: Duration::from_secs(10), idle_timeout: Duration::from_secs(30) }
    }
}

impl Connections {
    /// How often a connection is checked: a tenth of the shorter timeout,
    /// so that one closes at most 10 % late.
    fn tick(&self) -> Duration {
        (self.header_read_timeout.min(self.idle_timeout) / 10).clamp(Duration::from_millis(10), Duration::from_secs(1))
    }
}

/// Serve `app` on `listener` until `shutdown` resolves, then drain open
/// requests for at most `drain`. Returns at the latest `drain` after
/// `shutdown`: connections still open then are dropped, which cancels their
/// planning jobs (see `AppState`'s lanes).
pub async fn serve(
    listener: tokio::net::TcpListener,
    app: axum::Router,
    limits: Connections,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
    drain: Duration,
) -> std::io::Result<()> {
    let slots = Arc::new(tokio::sync::Semaphore::new(connection_cap(limits.max)));
    let mut last_warning: Option<Instant> = None;
    let (stop, stopping) = tokio::sync::watch::channel(false);
    let mut open = tokio::task::JoinSet::new();
    tokio::pin!(shutdown);
    loop {
        let permit = tokio::select! {
            p = slots.clone().acquire_owned() => p.expect("the connection slots are never closed"),
            Some(_) = open.join_next(), if !open.is_empty() => continue,
            () = &mut shutdown => break,
        };
        let stream = tokio::select! {
            r = listener.accept() => match r {
                Ok((stream, _)) => stream,
                Err(e) => {
                    // Out of file descriptors or the like: the connections
                    // already open still work; try again shortly, and say
                    // so at most once a second.
                    if last_warning.is_none_or(|t| t.elapsed() >= Duration::from_secs(1)) {
                        tracing::warn!(error = %e, "accepting a connection failed");
                        last_warning = Some(Instant::now());
                    }
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
            Some(_) = open.join_next(), if !open.is_empty() => continue,
            () = &mut shutdown => break,
        };
        open.spawn(connection(stream, app.clone(), limits, stopping.clone(), permit));
    }
    drop(listener);
    let _ = stop.send(true);
    let drained = tokio::time::timeout(drain, async { while open.join_next().await.is_some() {} }).await;
    if drained.is_err() {
        tracing::warn!(drain_ms = drain.as_millis() as u64, open = open.len(), "requests still open after the drain deadline; stopping");
        open.shutdown().await;
    }
    Ok(())
}

/// File descriptors kept for the listener, the store, logs and the like.
const SPARE_FILES: u64 = 64;

/// `max` connections, or fewer where the process's open-file limit would
/// make accepting them fail (then it says so).
fn connection_cap(max: usize) -> usize {
    let max = max.max(1);
    match open_file_limit() {
        Some(limit) if (max as u64).saturating_add(SPARE_FILES) > limit => {
            let cap = limit.saturating_sub(SPARE_FILES).max(1) as usize;
            tracing::warn!(
                max_connections = max,
                open_file_limit = limit,
                cap,
                "the open-file limit (ulimit -n) is below --max-connections; accepting at most {cap} connections"
            );
            cap
        }
        _ => max,
    }
}

/// The soft limit on open files, where `/proc` tells it (Linux).
fn open_file_limit() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits.lines().find(|l| l.starts_with("Max open files"))?;
    line.trim_start_matches("Max open files").split_whitespace().next()?.parse().ok()
}

async fn connection(
    stream: tokio::net::TcpStream,
    app: axum::Router,
    limits: Connections,
    mut stopping: tokio::sync::watch::Receiver<bool>,
    _slot: tokio::sync::OwnedSemaphorePermit,
) {
    // Streamed answers go out line by line, not when a segment fills.
    let _ = stream.set_nodelay(true);
    let activity = Arc::new(Activity::new());
    let io = TokioIo::new(Watched { inner: stream, activity: activity.clone() });
    let seen = activity.clone();
    let service = hyper::service::service_fn(move |req: hyper::Request<Incoming>| {
        let open = Open::begin(seen.clone());
        let app = app.clone();
        async move {
            let Ok(resp) = app.oneshot(req).await;
            Ok::<_, std::convert::Infallible>(resp.map(|inner| Tracked { inner, _open: open }))
        }
    });
    let conn = hyper::server::conn::http1::Builder::new().serve_connection(io, service);
    tokio::pin!(conn);
    let mut tick = tokio::time::interval(limits.tick());
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut draining = false;
    loop {
        tokio::select! {
            _ = conn.as_mut() => return,
            _ = stopping.changed(), if !draining => {
                draining = true;
                conn.as_mut().graceful_shutdown();
            }
            _ = tick.tick() => {
                if let Some(why) = activity.stalled(&limits) {
                    tracing::debug!(why, "closing a stalled connection");
                    return;
                }
            }
        }
    }
}

const NONE: u64 = u64::MAX;

/// What a connection is doing, as its socket and its requests tell: the
/// requests whose answers are not yet sent, and since when it has been
/// idle or reading a request head (milliseconds from its start).
struct Activity {
    start: Instant,
    open: AtomicUsize,
    idle_since_ms: AtomicU64,
    head_since_ms: AtomicU64,
}

impl Activity {
    fn new() -> Self {
        Activity { start: Instant::now(), open: AtomicUsize::new(0), idle_since_ms: AtomicU64::new(0), head_since_ms: AtomicU64::new(NONE) }
    }

    fn now_ms(&self) -> u64 {
        self.start.elapsed().as_millis() as u64
    }

    /// Bytes arrived: with no request open they begin the next one's head.
    fn read(&self) {
        if self.open.load(Ordering::Relaxed) == 0 && self.head_since_ms.load(Ordering::Relaxed) == NONE {
            self.head_since_ms.store(self.now_ms(), Ordering::Relaxed);
        }
    }

    /// Why the connection should be closed, if it should.
    fn stalled(&self, limits: &Connections) -> Option<&'static str> {
        if self.open.load(Ordering::Relaxed) > 0 {
            return None;
        }
        let now = self.now_ms();
        match self.head_since_ms.load(Ordering::Relaxed) {
            NONE => (now.saturating_sub(self.idle_since_ms.load(Ordering::Relaxed)) >= limits.idle_timeout.as_millis() as u64)
                .then_some("idle keep-alive timeout"),
            since => (now.saturating_sub(since) >= limits.header_read_timeout.as_millis() as u64).then_some("header read timeout"),
        }
    }
}

/// A request in progress on a connection, from its complete head until
/// its answer's body has been sent (or dropped).
struct Open(Arc<Activity>);

impl Open {
    fn begin(a: Arc<Activity>) -> Self {
        a.open.fetch_add(1, Ordering::Relaxed);
        a.head_since_ms.store(NONE, Ordering::Relaxed);
        Open(a)
    }
}

impl Drop for Open {
    fn drop(&mut self) {
        if self.0.open.fetch_sub(1, Ordering::Relaxed) == 1 {
            self.0.idle_since_ms.store(self.0.now_ms(), Ordering::Relaxed);
        }
    }
}

/// An answer's body that ends its request when it is done.
struct Tracked {
    inner: axum::body::Body,
    _open: Open,
}

impl Body for Tracked {
    type Data = Bytes;
    type Error = axum::Error;

    fn poll_frame(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Option<Result<Frame<Bytes>, axum::Error>>> {
        Pin::new(&mut self.inner).poll_frame(cx)
    }

    fn is_end_stream(&self) -> bool {
        self.inner.is_end_stream()
    }

    fn size_hint(&self) -> SizeHint {
        self.inner.size_hint()
    }
}

/// A socket that tells its [`Activity`] when bytes arrive.
struct Watched {
    inner: tokio::net::TcpStream,
    activity: Arc<Activity>,
}

impl AsyncRead for Watched {
    fn poll_read(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &mut ReadBuf<'_>) -> Poll<std::io::Result<()>> {
        let before = buf.filled().len();
        let r = Pin::new(&mut self.inner).poll_read(cx, buf);
        if buf.filled().len() > before {
            self.activity.read();
        }
        r
    }
}

impl AsyncWrite for Watched {
    fn poll_write(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &[u8]) -> Poll<std::io::Result<usize>> {
        Pin::new(&mut self.inner).poll_write(cx, buf)
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.inner).poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.inner).poll_shutdown(cx)
    }

    fn poll_write_vectored(mut self: Pin<&mut Self>, cx: &mut Context<'_>, bufs: &[std::io::IoSlice<'_>]) -> Poll<std::io::Result<usize>> {
        Pin::new(&mut self.inner).poll_write_vectored(cx, bufs)
    }

    fn is_write_vectored(&self) -> bool {
        self.inner.is_write_vectored()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The open-file limit is read (these machines run Linux), and a cap
    /// above it is lowered below it.
    #[test]
    fn the_cap_stays_below_the_open_file_limit() {
        let limit = open_file_limit().expect("/proc/self/limits names the open-file limit");
        assert!(limit > SPARE_FILES);
        assert_eq!(connection_cap(8), 8);
        assert_eq!(connection_cap(usize::MAX) as u64, limit - SPARE_FILES);
    }
}
