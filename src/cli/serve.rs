//! `stepstare serve`: the HTTP planning service.

use std::process::ExitCode;
use stepstare::api::http::{AppState, BATCH_IN_FLIGHT_PER_THREAD, Connections, ServiceConfig};
use stepstare::coverage::PlanOptions;
use stepstare::path::TourOptions;

/// Log line format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LogFormat {
    /// Human-readable lines.
    Text,
    /// One JSON object per line.
    Json,
}

/// Flags of `stepstare serve`.
#[derive(clap::Args)]
pub struct ServeArgs {
    /// Address to listen on.
    #[arg(long, env = "STEPSTARE_LISTEN", default_value = "127.0.0.1:8080")]
    pub listen: String,
    /// Profile store: sqlite://PATH, postgres://user:pass@host:port/db or memory://.
    #[arg(long, env = "STEPSTARE_DATABASE", default_value = "sqlite://data/stepstare.db")]
    pub database: String,
    /// Refuse plans with more cells than this (422).
    #[arg(long, env = "STEPSTARE_MAX_CELLS", default_value_t = PlanOptions::default().max_cells)]
    pub max_cells: usize,
    /// Refuse `sidewinder` plans estimated at more cells than this (its
    /// time grows with the square of its cells: 150 take about a second).
    #[arg(long, env = "STEPSTARE_SIDEWINDER_MAX_CELLS", default_value_t = PlanOptions::default().sidewinder_max_cells)]
    pub sidewinder_max_cells: usize,
    /// Largest request body, bytes (413 beyond).
    #[arg(long, env = "STEPSTARE_BODY_LIMIT", default_value_t = ServiceConfig::default().body_limit)]
    pub body_limit: usize,
    /// Largest batch (422 beyond).
    #[arg(long, env = "STEPSTARE_MAX_BATCH", default_value_t = ServiceConfig::default().max_batch)]
    pub max_batch: usize,
    /// Items of one batch planned or waiting to be written at once (default:
    /// 4 × the planner threads); a streamed batch's body is read no further
    /// while that many are.
    #[arg(long, env = "STEPSTARE_BATCH_IN_FLIGHT", value_parser = clap::value_parser!(u32).range(1..))]
    pub batch_in_flight: Option<u32>,
    /// Largest number of lines of a streamed (NDJSON) batch.
    #[arg(long, env = "STEPSTARE_MAX_BATCH_LINES", default_value_t = ServiceConfig::default().max_batch_lines)]
    pub max_batch_lines: usize,
    /// Largest terrain file (GeoTIFF) accepted by `POST /v1/terrains`, MiB.
    #[arg(long, env = "STEPSTARE_MAX_TERRAIN_MB", default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub max_terrain_mb: u32,
    /// Memory for decoded terrain grids, MiB; a terrain whose grid alone
    /// would need more is refused at upload.
    #[arg(long, env = "STEPSTARE_TERRAIN_CACHE_MB", default_value_t = 256, value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub terrain_cache_mb: u32,
    /// Open connections at most; more wait in the listen backlog.
    #[arg(long, env = "STEPSTARE_MAX_CONNECTIONS", default_value_t = Connections::default().max as u32, value_parser = clap::value_parser!(u32).range(1..))]
    pub max_connections: u32,
    /// Close a connection whose request head (line and headers) has not
    /// arrived this many milliseconds after its first byte.
    #[arg(long, env = "STEPSTARE_HEADER_READ_TIMEOUT_MS", default_value_t = Connections::default().header_read_timeout.as_millis() as u64)]
    pub header_read_timeout_ms: u64,
    /// Close a keep-alive connection that has sent nothing for this many
    /// milliseconds since its last answer.
    #[arg(long, env = "STEPSTARE_IDLE_TIMEOUT_MS", default_value_t = Connections::default().idle_timeout.as_millis() as u64)]
    pub idle_timeout_ms: u64,
    /// Answer every request within this many milliseconds (504 otherwise).
    #[arg(long, env = "STEPSTARE_REQUEST_TIMEOUT_MS", default_value_t = ServiceConfig::default().request_timeout.as_millis() as u64)]
    pub request_timeout_ms: u64,
    /// Requests in flight before new ones are shed with 503.
    #[arg(long, env = "STEPSTARE_MAX_IN_FLIGHT", default_value_t = ServiceConfig::default().max_in_flight)]
    pub max_in_flight: usize,
    /// Planner threads for cheap plans at once (default: the number of
    /// cores); more requests queue.
    #[arg(long, env = "STEPSTARE_PLANNER_THREADS")]
    pub planner_threads: Option<usize>,
    /// Planner threads for expensive work (pso, sidewinder, flood_fill,
    /// plans over 200 cells, batches), apart from the cheap ones.
    #[arg(long, env = "STEPSTARE_EXPENSIVE_THREADS", default_value_t = ServiceConfig::default().expensive_threads as u16, value_parser = clap::value_parser!(u16).range(1..))]
    pub expensive_threads: u16,
    /// Perturbation rounds of the heuristic tour of plans beyond the exact
    /// range (16 cells): fewer answer faster with slightly longer tours
    /// (each answer's `path.lower_bound_deg` shows the gap).
    #[arg(long, env = "STEPSTARE_TOUR_KICKS", default_value_t = TourOptions::default().kicks)]
    pub tour_kicks: usize,
    /// Comma-separated origins allowed by CORS (none by default).
    #[arg(long, env = "STEPSTARE_CORS_ORIGINS", value_delimiter = ',')]
    pub cors_origins: Vec<String>,
    /// When set, profile and terrain writes need `Authorization: Bearer <token>`.
    #[arg(long, env = "STEPSTARE_API_TOKEN", hide_env_values = true)]
    pub api_token: Option<String>,
    /// After SIGTERM or Ctrl-C, answer `/readyz` with 503 but keep serving
    /// (new connections too) for this many milliseconds before draining,
    /// so that a load balancer has stopped sending here first.
    #[arg(long, env = "STEPSTARE_SHUTDOWN_DELAY_MS", default_value_t = 0)]
    pub shutdown_delay_ms: u64,
    /// Then wait at most this long for open requests.
    #[arg(long, env = "STEPSTARE_DRAIN_TIMEOUT_MS", default_value_t = 10_000)]
    pub drain_timeout_ms: u64,
    /// Log format.
    #[arg(long, env = "STEPSTARE_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,
}

fn init_logs(format: LogFormat) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into());
    let builder = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr);
    if format == LogFormat::Json {
        builder.json().init();
        // The default panic hook prints plain text; in JSON mode every line
        // on stderr must be an object, so panics go through tracing too.
        std::panic::set_hook(Box::new(|info| {
            let location = info.location().map(|l| format!("{}:{}", l.file(), l.line())).unwrap_or_default();
            let payload = info
                .payload()
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| info.payload().downcast_ref::<String>().cloned())
                .unwrap_or_default();
            tracing::error!(panic = %payload, %location, "panic");
        }));
    } else {
        builder.init();
    }
}

/// Resolves at SIGTERM or SIGINT (Ctrl-C). The handlers are registered
/// when this is called, not when the future is first polled: the serve
/// loop may poll it only after answering the first requests, and a stop
/// arriving before then would otherwise kill the process outright.
#[cfg(unix)]
fn stop_signal() -> std::io::Result<impl std::future::Future<Output = ()>> {
    use tokio::signal::unix::{SignalKind, signal};
    let mut term = signal(SignalKind::terminate())?;
    let mut interrupt = signal(SignalKind::interrupt())?;
    Ok(async move {
        tokio::select! { _ = term.recv() => {}, _ = interrupt.recv() => {} }
    })
}

/// Resolves at Ctrl-C.
#[cfg(not(unix))]
fn stop_signal() -> std::io::Result<impl std::future::Future<Output = ()>> {
    Ok(async {
        let _ = tokio::signal::ctrl_c().await;
    })
}

/// Resolves when the server should stop accepting and drain: `delay` after
/// the stop signal, during which `/readyz` already answers 503.
async fn shutdown_signal(stop: impl std::future::Future<Output = ()>, state: AppState, delay: std::time::Duration) {
    stop.await;
    state.begin_shutdown();
    if delay.is_zero() {
        tracing::info!("shutdown signal received; draining");
        return;
    }
    tracing::info!(shutdown_delay_ms = delay.as_millis() as u64, "shutdown signal received; not ready, still serving");
    tokio::time::sleep(delay).await;
    tracing::info!("shutdown delay over; draining");
}

/// Run `stepstare serve`.
pub fn run(args: ServeArgs) -> ExitCode {
    init_logs(args.log_format);
    let timeout = std::time::Duration::from_millis(args.request_timeout_ms.max(1));
    let defaults = ServiceConfig::default();
    let planner_threads = args.planner_threads.unwrap_or(defaults.planner_threads).max(1);
    let ms = |n: u64| std::time::Duration::from_millis(n.max(1));
    let mut cfg = ServiceConfig {
        body_limit: args.body_limit,
        max_batch: args.max_batch,
        batch_in_flight: args.batch_in_flight.map_or(BATCH_IN_FLIGHT_PER_THREAD * planner_threads, |n| n as usize),
        max_batch_lines: args.max_batch_lines,
        max_terrain_bytes: (args.max_terrain_mb as usize) << 20,
        terrain_cache_bytes: (args.terrain_cache_mb as usize) << 20,
        connections: Connections {
            max: args.max_connections as usize,
            header_read_timeout: ms(args.header_read_timeout_ms),
            idle_timeout: ms(args.idle_timeout_ms),
        },
        max_in_flight: args.max_in_flight.max(1),
        planner_threads,
        expensive_threads: usize::from(args.expensive_threads),
        cors_origins: args.cors_origins.into_iter().map(|o| o.trim().to_string()).filter(|o| !o.is_empty()).collect(),
        api_token: args.api_token.filter(|t| !t.is_empty()),
        ..defaults
    }
    .with_request_timeout(timeout);
    cfg.limits.coverage.max_cells = args.max_cells;
    cfg.limits.coverage.sidewinder_max_cells = args.sidewinder_max_cells;
    cfg.limits.tour.kicks = args.tour_kicks;
    let store = match stepstare::store::open(&args.database) {
        Ok(s) => s,
        Err(e) => {
            tracing::error!(error = %e, database = %args.database, "cannot open the profile store");
            return ExitCode::FAILURE;
        }
    };
    let rt = match tokio::runtime::Runtime::new() {
        Ok(rt) => rt,
        Err(e) => {
            tracing::error!(error = %e, "cannot start the runtime");
            return ExitCode::FAILURE;
        }
    };
    let drain = std::time::Duration::from_millis(args.drain_timeout_ms);
    let delay = std::time::Duration::from_millis(args.shutdown_delay_ms);
    let result = rt.block_on(async move {
        let stop = stop_signal()?;
        let listener = tokio::net::TcpListener::bind(&args.listen).await?;
        let addr = listener.local_addr()?;
        tracing::info!(%addr, database = %args.database, "listening on http://{addr}");
        let state = AppState::new(store, cfg);
        stepstare::api::http::run(listener, state.clone(), shutdown_signal(stop, state, delay), drain).await
    });
    // Planning jobs still running after the drain deadline were cancelled
    // with their requests; do not wait for them (a runtime's drop would).
    rt.shutdown_timeout(std::time::Duration::from_millis(200));
    match result {
        Ok(()) => {
            tracing::info!("stopped");
            ExitCode::SUCCESS
        }
        Err(e) => {
            tracing::error!(error = %e, "the server failed");
            ExitCode::FAILURE
        }
    }
}
