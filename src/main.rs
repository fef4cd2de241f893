//! `stepstare` command line: thin argument parsing over the library.

// Problems travel only on the error path, once per request (see src/api).
#![allow(clippy::result_large_err)]

use clap::{Parser, Subcommand};
use std::io::{BufRead, Read, Write};
use std::process::ExitCode;
use stepstare::api::{self, PlanConfig, Problem};
use stepstare::coverage::PlanOptions;

#[derive(Parser)]
#[command(name = "stepstare", version, about = "Coverage path planning for step-stare imaging systems")]
struct Cli {
    /// What to do; `serve` when absent.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(clap::Args)]
struct ServeArgs {
    /// Address to listen on.
    #[arg(long, env = "STEPSTARE_LISTEN", default_value = "127.0.0.1:8080")]
    listen: String,
    /// Profile store: sqlite://PATH, postgres://user:pass@host:port/db or memory://.
    #[arg(long, env = "STEPSTARE_DATABASE", default_value = "sqlite://data/stepstare.db")]
    database: String,
    /// Refuse plans with more cells than this (422).
    #[arg(long, env = "STEPSTARE_MAX_CELLS", default_value_t = PlanOptions::default().max_cells)]
    max_cells: usize,
    /// Largest request body, bytes (413 beyond).
    #[arg(long, env = "STEPSTARE_BODY_LIMIT", default_value_t = 2 * 1024 * 1024)]
    body_limit: usize,
    /// Largest batch (422 beyond).
    #[arg(long, env = "STEPSTARE_MAX_BATCH", default_value_t = 100)]
    max_batch: usize,
    /// Answer every request within this many milliseconds (504 otherwise).
    #[arg(long, env = "STEPSTARE_REQUEST_TIMEOUT_MS", default_value_t = 5000)]
    request_timeout_ms: u64,
    /// Requests in flight before new ones are shed with 503.
    #[arg(long, env = "STEPSTARE_MAX_IN_FLIGHT", default_value_t = 256)]
    max_in_flight: usize,
    /// Planner threads at once (default: the number of cores); more requests queue.
    #[arg(long, env = "STEPSTARE_PLANNER_THREADS")]
    planner_threads: Option<usize>,
    /// Comma-separated origins allowed by CORS (none by default).
    #[arg(long, env = "STEPSTARE_CORS_ORIGINS", value_delimiter = ',')]
    cors_origins: Vec<String>,
    /// When set, profile writes need `Authorization: Bearer <token>`.
    #[arg(long, env = "STEPSTARE_API_TOKEN", hide_env_values = true)]
    api_token: Option<String>,
    /// After SIGTERM or Ctrl-C, wait at most this long for open requests.
    #[arg(long, env = "STEPSTARE_DRAIN_TIMEOUT_MS", default_value_t = 10_000)]
    drain_timeout_ms: u64,
    /// Log format: text or json.
    #[arg(long, env = "STEPSTARE_LOG_FORMAT", default_value = "text")]
    log_format: String,
}

#[derive(Subcommand)]
enum Command {
    /// Run the HTTP planning service.
    Serve(ServeArgs),
    /// Print the OpenAPI document (as served at /openapi.json).
    Openapi,
    /// Exit 0 when the service answers 2xx at URL (for container health checks).
    Healthcheck {
        /// The URL to GET.
        #[arg(long, default_value = "http://127.0.0.1:8080/healthz")]
        url: String,
    },
    /// Plan one request (JSON of api.md with the profile inline) from FILE or
    /// standard input and print the answer; with --jsonl, one request per line.
    Plan {
        /// Request file; standard input when absent or "-".
        file: Option<std::path::PathBuf>,
        /// Read one request per line and write one answer (or problem) per line.
        #[arg(long)]
        jsonl: bool,
        /// Also draw the plan as an SVG picture into this file (one request only).
        #[arg(long, conflicts_with = "jsonl")]
        svg: Option<std::path::PathBuf>,
        /// Refuse plans with more cells than this.
        #[arg(long, env = "STEPSTARE_MAX_CELLS", default_value_t = PlanOptions::default().max_cells)]
        max_cells: usize,
    },
    /// Regenerate the paper's experiments: draw the Sec. 5.1 dataset, run
    /// every method with both paths, write DIR/report.md (Tables 2-7,
    /// Fig. 13, headline claims) and DIR/dataset.json.
    Reproduce {
        /// Seed of the dataset (and of PSO).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Samples per group and ROI type (the paper: 40).
        #[arg(long, default_value_t = 40, value_parser = clap::value_parser!(u32).range(1..=10_000))]
        per_group: u32,
        /// Output directory (created when missing).
        #[arg(long, default_value = "reproduction")]
        out: std::path::PathBuf,
    },
}

fn reproduce(seed: u64, per_group: usize, out: &std::path::Path) -> Result<(), String> {
    use stepstare::experiment::{RunInfo, report, run_sample};
    let start = std::time::Instant::now();
    eprintln!("drawing the dataset (seed {seed}, {per_group} per group and type)...");
    let data = stepstare::dataset::generate(seed, per_group).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    // Field order as in api.md's "Dataset file".
    #[derive(serde::Serialize)]
    struct Entry {
        id: usize,
        group: usize,
        ahg_cells: usize,
        roi: stepstare::api::dto::RoiDto,
    }
    let dataset: Vec<Entry> = data
        .iter()
        .map(|s| Entry { id: s.id, group: s.group, ahg_cells: s.ahg_cells, roi: stepstare::api::dto::RoiDto::from_domain(&s.roi) })
        .collect();
    let path = out.join("dataset.json");
    let text = serde_json::to_string_pretty(&dataset).map_err(|e| e.to_string())?;
    std::fs::write(&path, text + "\n").map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let mut opts = PlanOptions::default();
    opts.pso.seed = seed;
    // The budget is a safety net only: a run that hit it would not be
    // reproducible, and no Table 1 sample comes near it.
    opts.pso.time_budget = std::time::Duration::from_secs(60);
    let tour = stepstare::path::TourOptions::default();
    let bar = indicatif::ProgressBar::new(data.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} samples  {elapsed_precise} (eta {eta})  {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut results = Vec::with_capacity(data.len());
    for s in &data {
        bar.set_message(format!("{} group {}", s.kind.name(), s.group));
        results.push(run_sample(s, &opts, &tour));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let command = format!("stepstare reproduce --seed {seed} --per-group {per_group} --out {}", out.display());
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let info = RunInfo { command, seed, per_group, cpus, seconds: start.elapsed().as_secs_f64() };
    let path = out.join("report.md");
    std::fs::write(&path, report(&results, &info)).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    eprintln!("wrote {} and {} ({} samples, {:.1} s)", path.display(), out.join("dataset.json").display(), data.len(), info.seconds);
    Ok(())
}

fn answer(line: &str, cfg: &PlanConfig) -> (String, bool) {
    let result = api::parse_plan_request(line)
        .and_then(|req| api::inline_profile(&req).and_then(|p| api::plan_body(&req, p, "profile.", cfg, api::wants_geojson(&req))));
    match result {
        Ok((_, Some(collection))) => (collection.to_string(), true),
        Ok((plan, None)) => (serde_json::to_string(&plan).expect("answers serialise"), true),
        Err(p) => (problem_json(&p), false),
    }
}

fn problem_json(p: &Problem) -> String {
    serde_json::to_string(p).expect("problems serialise")
}

fn run_plan(file: Option<std::path::PathBuf>, jsonl: bool, svg: Option<std::path::PathBuf>, cfg: &PlanConfig) -> std::io::Result<ExitCode> {
    let input: Box<dyn BufRead> = match file.as_deref() {
        Some(p) if p != std::path::Path::new("-") => Box::new(std::io::BufReader::new(std::fs::File::open(p)?)),
        _ => Box::new(std::io::BufReader::new(std::io::stdin())),
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if jsonl {
        let mut failures = 0usize;
        for (n, line) in input.lines().enumerate() {
            let line = line?;
            if line.trim().is_empty() {
                // Keep one answer per input line, blank lines included.
                let p = Problem::malformed("empty line: expected one plan request");
                writeln!(out, "{}", problem_json(&p))?;
                failures += 1;
                continue;
            }
            let (text, ok) = answer(&line, cfg);
            if !ok {
                failures += 1;
                eprintln!("line {}: {}", n + 1, text);
            }
            writeln!(out, "{text}")?;
        }
        out.flush()?;
        if failures > 0 {
            eprintln!("{failures} request(s) failed");
        }
        Ok(ExitCode::SUCCESS)
    } else {
        let mut text = String::new();
        let mut input = input;
        input.read_to_string(&mut text)?;
        let (answer, ok) = match svg {
            None => answer(&text, cfg),
            Some(path) => {
                let drawn = api::parse_plan_request(&text)
                    .and_then(|req| api::inline_profile(&req).and_then(|p| api::plan_svg(&req, p, "profile.", cfg)));
                match drawn {
                    Ok((plan, picture)) => {
                        std::fs::write(&path, picture)?;
                        (serde_json::to_string(&plan).expect("answers serialise"), true)
                    }
                    Err(p) => (problem_json(&p), false),
                }
            }
        };
        writeln!(out, "{answer}")?;
        out.flush()?;
        if !ok {
            eprintln!("the request failed: {answer}");
        }
        Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(2) })
    }
}

fn init_logs(format: &str) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into());
    let builder = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr);
    if format == "json" {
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

/// `stepstare healthcheck`: GET the URL over plain HTTP/1.1 and exit 0 on a
/// 2xx answer. For container health checks, where no curl is installed.
fn healthcheck(url: &str) -> ExitCode {
    use std::io::{Read, Write};
    let Some(rest) = url.strip_prefix("http://") else {
        eprintln!("healthcheck: only http:// URLs are supported");
        return ExitCode::FAILURE;
    };
    let (host, path) = rest.split_once('/').map_or((rest, "/".to_string()), |(h, p)| (h, format!("/{p}")));
    let addr = match std::net::ToSocketAddrs::to_socket_addrs(host).ok().and_then(|mut a| a.next()) {
        Some(a) => a,
        None => {
            eprintln!("healthcheck: cannot resolve {host}");
            return ExitCode::FAILURE;
        }
    };
    let timeout = std::time::Duration::from_secs(2);
    let result = (|| -> std::io::Result<String> {
        let mut s = std::net::TcpStream::connect_timeout(&addr, timeout)?;
        s.set_read_timeout(Some(timeout))?;
        write!(s, "GET {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n")?;
        let mut head = [0u8; 64];
        let n = s.read(&mut head)?;
        Ok(String::from_utf8_lossy(&head[..n]).into_owned())
    })();
    match result {
        Ok(head) if head.split_whitespace().nth(1).is_some_and(|c| c.starts_with('2')) => ExitCode::SUCCESS,
        Ok(head) => {
            eprintln!("healthcheck: {}", head.lines().next().unwrap_or("no answer"));
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("healthcheck: {e}");
            ExitCode::FAILURE
        }
    }
}

async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! { _ = ctrl_c => {}, _ = term => {} }
    tracing::info!("shutdown signal received; draining");
}

fn serve(args: ServeArgs) -> ExitCode {
    use stepstare::api::http::{AppState, ServiceConfig};
    init_logs(&args.log_format);
    let defaults = ServiceConfig::default();
    let timeout = std::time::Duration::from_millis(args.request_timeout_ms.max(1));
    let mut plan = PlanOptions { max_cells: args.max_cells, ..PlanOptions::default() };
    // PSO stops searching in time to answer with its best plan so far
    // rather than the deadline's 504.
    plan.pso.time_budget = plan.pso.time_budget.min(timeout.mul_f64(0.5));
    let cfg = ServiceConfig {
        plan: PlanConfig { plan, ..PlanConfig::default() },
        body_limit: args.body_limit,
        max_batch: args.max_batch,
        request_timeout: timeout,
        // Planner work gives up a little before the request does, so the
        // answer is the planner's own 504 problem.
        plan_deadline: timeout.mul_f64(0.9),
        max_in_flight: args.max_in_flight.max(1),
        planner_threads: args.planner_threads.unwrap_or(defaults.planner_threads),
        cors_origins: args.cors_origins.into_iter().map(|o| o.trim().to_string()).filter(|o| !o.is_empty()).collect(),
        api_token: args.api_token.filter(|t| !t.is_empty()),
    };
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
    let result = rt.block_on(async move {
        let listener = tokio::net::TcpListener::bind(&args.listen).await?;
        let addr = listener.local_addr()?;
        tracing::info!(%addr, database = %args.database, "listening on http://{addr}");
        stepstare::api::http::run(listener, AppState::new(store, cfg), shutdown_signal(), drain).await
    });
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = match cli.command {
        Some(c) => c,
        // No subcommand: serve with the defaults (and the environment).
        None => match Cli::try_parse_from(["stepstare", "serve"]) {
            Ok(Cli { command: Some(c) }) => c,
            Ok(_) => unreachable!("serve parses to a command"),
            Err(e) => e.exit(),
        },
    };
    match command {
        Command::Serve(args) => serve(args),
        Command::Healthcheck { url } => healthcheck(&url),
        Command::Openapi => {
            print!("{}", stepstare::api::http::openapi_json());
            ExitCode::SUCCESS
        }
        Command::Reproduce { seed, per_group, out } => match reproduce(seed, per_group as usize, &out) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("stepstare reproduce: {e}");
                ExitCode::FAILURE
            }
        },
        Command::Plan { file, jsonl, svg, max_cells } => {
            let cfg = PlanConfig { plan: PlanOptions { max_cells, ..PlanOptions::default() }, ..PlanConfig::default() };
            match run_plan(file, jsonl, svg, &cfg) {
                Ok(code) => code,
                Err(e) => {
                    eprintln!("stepstare plan: {e}");
                    ExitCode::FAILURE
                }
            }
        }
    }
}
