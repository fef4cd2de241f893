//! Closed-loop load test of the stepstare service.
//!
//! Starts the release server on 127.0.0.1:0 with a temporary SQLite
//! database, registers a profile, then drives `c` keep-alive HTTP/1.1
//! connections, each sending its next request as soon as the previous answer
//! is read (no sleep-based pacing), for a fixed time after a warm-up.
//! Plan requests are paper-sized ROIs (6..=15 AHG cells, circles and
//! polygons alternately, Sec. 5.1) with `ahg` + `tour`. Latencies go into HDR
//! histograms. A last scenario keeps six connections busy with expensive
//! work (PSO, sidewinder, flood-fill batches) while one connection plans
//! AHG + tour and one polls `/healthz`. Exits non-zero when an assertion fails.

use bytes::Bytes;
use clap::Parser;
use hdrhistogram::Histogram;
use http_body_util::{BodyExt, Full};
use hyper::Request;
use hyper_util::rt::TokioIo;
use std::io::BufRead;
use std::path::PathBuf;
use std::process::{Child, Command, ExitCode, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use stepstare::coverage::{Method, PlanOptions, Scene, plan};
use stepstare::dataset::RoiSampler;
use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};

#[derive(Parser, Debug)]
#[command(about = "Closed-loop load test of the stepstare service")]
struct Args {
    /// A few seconds in all: for CI, with lenient latency bounds.
    #[arg(long)]
    quick: bool,
    /// Measured seconds per scenario (default 5, quick 1).
    #[arg(long)]
    duration_s: Option<f64>,
    /// Warm-up seconds per scenario (default 1, quick 0.3).
    #[arg(long)]
    warmup_s: Option<f64>,
    /// Connection counts to run.
    #[arg(long, value_delimiter = ',', default_value = "1,4,16")]
    connections: Vec<usize>,
    /// Largest p50 of plans at 4 connections, ms (default 1, quick 10).
    #[arg(long)]
    p50_ms: Option<f64>,
    /// Largest p99 of plans at 4 connections, ms (default 5, quick 50).
    #[arg(long)]
    p99_ms: Option<f64>,
    /// Largest p99 of the interactive AHG plans under expensive load, ms
    /// (default 25, quick 50).
    #[arg(long)]
    interactive_p99_ms: Option<f64>,
    /// The server binary (default: the workspace's target/release/stepstare,
    /// built first when missing).
    #[arg(long)]
    server: Option<PathBuf>,
}

struct Server {
    child: Child,
    addr: String,
    dir: PathBuf,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = Command::new("kill").args(["-TERM", &self.child.id().to_string()]).status();
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn server_binary(arg: Option<PathBuf>) -> Result<PathBuf, String> {
    if let Some(p) = arg {
        return Ok(p);
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let bin = root.join("target/release/stepstare");
    if !bin.exists() {
        eprintln!("building the release server…");
        let ok = Command::new(env!("CARGO"))
            .args(["build", "--release", "--locked", "--bin", "stepstare"])
            .current_dir(&root)
            .status()
            .map_err(|e| e.to_string())?;
        if !ok.success() {
            return Err("cargo build --release failed".into());
        }
    }
    Ok(bin)
}

fn start_server(bin: &PathBuf) -> Result<Server, String> {
    let dir = std::env::temp_dir().join(format!("stepstare-load-{}", std::process::id()));
    let db = format!("sqlite://{}/load.db", dir.display());
    let mut child = Command::new(bin)
        .args(["serve", "--listen", "127.0.0.1:0", "--database", &db])
        .env("STEPSTARE_LOG_FORMAT", "json")
        // Per-request log lines would cost the server more than some requests.
        .env("RUST_LOG", "warn,stepstare=info,stepstare::api::telemetry=warn")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", bin.display()))?;
    let stderr = child.stderr.take().ok_or("no stderr")?;
    let mut lines = std::io::BufReader::new(stderr).lines();
    let addr = loop {
        let Some(Ok(line)) = lines.next() else { return Err("the server exited before listening".into()) };
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(&line)
            && let Some(a) = v["fields"]["addr"].as_str()
        {
            break a.to_string();
        }
    };
    std::thread::spawn(move || for _ in lines {});
    Ok(Server { child, addr, dir })
}

/// One keep-alive connection.
async fn connect(addr: &str) -> Result<hyper::client::conn::http1::SendRequest<Full<Bytes>>, String> {
    let stream = tokio::net::TcpStream::connect(addr).await.map_err(|e| e.to_string())?;
    stream.set_nodelay(true).map_err(|e| e.to_string())?;
    let (sender, conn) = hyper::client::conn::http1::handshake(TokioIo::new(stream)).await.map_err(|e| e.to_string())?;
    tokio::spawn(conn);
    Ok(sender)
}

#[derive(Clone)]
enum Target {
    Get(&'static str),
    Post(&'static str, Arc<Vec<Bytes>>),
}

fn build(addr: &str, target: &Target, k: usize) -> Request<Full<Bytes>> {
    let b = Request::builder().header("host", addr);
    match target {
        Target::Get(path) => b.method("GET").uri(*path).body(Full::new(Bytes::new())),
        Target::Post(path, bodies) => {
            b.method("POST").uri(*path).header("content-type", "application/json").body(Full::new(bodies[k % bodies.len()].clone()))
        }
    }
    .expect("valid request")
}

async fn send(
    sender: &mut hyper::client::conn::http1::SendRequest<Full<Bytes>>,
    req: Request<Full<Bytes>>,
) -> Result<(u16, Bytes), String> {
    sender.ready().await.map_err(|e| e.to_string())?;
    let resp = sender.send_request(req).await.map_err(|e| e.to_string())?;
    let status = resp.status().as_u16();
    let body = resp.into_body().collect().await.map_err(|e| e.to_string())?.to_bytes();
    Ok((status, body))
}

struct Outcome {
    hist: Histogram<u64>,
    count: u64,
    errors: u64,
    seconds: f64,
}

/// Closed loop on `c` connections: warm up, then measure for `duration`.
async fn run_scenario(addr: &str, target: &Target, c: usize, warmup: Duration, duration: Duration) -> Result<Outcome, String> {
    let measuring = Arc::new(AtomicBool::new(false));
    let stop = Arc::new(AtomicBool::new(false));
    let mut tasks = Vec::with_capacity(c);
    for w in 0..c {
        let mut sender = connect(addr).await?;
        let (addr, target, measuring, stop) = (addr.to_string(), target.clone(), measuring.clone(), stop.clone());
        tasks.push(tokio::spawn(async move {
            let mut hist = Histogram::<u64>::new_with_bounds(1, 60_000_000, 3).expect("histogram bounds");
            let (mut count, mut errors) = (0u64, 0u64);
            let mut k = w * 7919;
            while !stop.load(Ordering::Relaxed) {
                let req = build(&addr, &target, k);
                k += 1;
                let t = Instant::now();
                let r = send(&mut sender, req).await;
                let us = t.elapsed().as_micros().max(1) as u64;
                let ok = matches!(r, Ok((s, _)) if (200..300).contains(&s));
                if !ok && r.is_err() {
                    // Reconnect after a transport error so the loop goes on.
                    match connect(&addr).await {
                        Ok(s) => sender = s,
                        Err(_) => tokio::time::sleep(Duration::from_millis(10)).await,
                    }
                }
                if measuring.load(Ordering::Relaxed) {
                    count += 1;
                    errors += u64::from(!ok);
                    let _ = hist.record(us.min(60_000_000));
                }
            }
            (hist, count, errors)
        }));
    }
    tokio::time::sleep(warmup).await;
    measuring.store(true, Ordering::Relaxed);
    let start = Instant::now();
    tokio::time::sleep(duration).await;
    measuring.store(false, Ordering::Relaxed);
    let seconds = start.elapsed().as_secs_f64();
    stop.store(true, Ordering::Relaxed);
    let mut hist = Histogram::<u64>::new_with_bounds(1, 60_000_000, 3).expect("histogram bounds");
    let (mut count, mut errors) = (0, 0);
    for t in tasks {
        let (h, n, e) = t.await.map_err(|e| e.to_string())?;
        hist.add(h).map_err(|e| e.to_string())?;
        count += n;
        errors += e;
    }
    Ok(Outcome { hist, count, errors, seconds })
}

/// Closed loops on `c` connections that nobody measures, until `stop`.
async fn background(
    addr: &str,
    target: &Target,
    c: usize,
    stop: Arc<AtomicBool>,
) -> Result<Vec<tokio::task::JoinHandle<(u64, u64)>>, String> {
    let mut tasks = Vec::with_capacity(c);
    for w in 0..c {
        let mut sender = connect(addr).await?;
        let (addr, target, stop) = (addr.to_string(), target.clone(), stop.clone());
        tasks.push(tokio::spawn(async move {
            let (mut done, mut failed) = (0u64, 0u64);
            let mut k = w * 104_729;
            while !stop.load(Ordering::Relaxed) {
                let r = send(&mut sender, build(&addr, &target, k)).await;
                k += 1;
                match r {
                    Ok((s, _)) if (200..300).contains(&s) => done += 1,
                    Ok(_) => failed += 1,
                    Err(_) => {
                        failed += 1;
                        match connect(&addr).await {
                            Ok(s) => sender = s,
                            Err(_) => tokio::time::sleep(Duration::from_millis(10)).await,
                        }
                    }
                }
            }
            (done, failed)
        }));
    }
    Ok(tasks)
}

/// Expensive work nonstop (two connections each of PSO, sidewinder and
/// 20-item flood-fill batches) while one connection plans AHG + tour and
/// one polls `/healthz`. Returns whether the interactive p99 held.
async fn expensive_scenario(
    addr: &str,
    profile_id: &str,
    cheap: Arc<Vec<Bytes>>,
    warmup: Duration,
    duration: Duration,
    p99_max: f64,
) -> Result<bool, String> {
    let with_method = |method: &str| -> Vec<Bytes> {
        cheap
            .iter()
            .map(|b| {
                let mut v: serde_json::Value = serde_json::from_slice(b).expect("our own bodies");
                v["method"] = serde_json::json!(method);
                v["profile_id"] = serde_json::json!(profile_id);
                Bytes::from(v.to_string())
            })
            .collect()
    };
    let batches: Vec<Bytes> = cheap
        .chunks(20)
        .map(|chunk| {
            let items: Vec<serde_json::Value> = chunk
                .iter()
                .map(|b| {
                    let mut v: serde_json::Value = serde_json::from_slice(b).expect("our own bodies");
                    v["method"] = serde_json::json!("flood_fill");
                    v
                })
                .collect();
            Bytes::from(serde_json::json!({"requests": items}).to_string())
        })
        .collect();
    let stop = Arc::new(AtomicBool::new(false));
    let mut bg = Vec::new();
    for target in [
        Target::Post("/v1/plans", Arc::new(with_method("pso"))),
        Target::Post("/v1/plans", Arc::new(with_method("sidewinder"))),
        Target::Post("/v1/plans/batch", Arc::new(batches)),
    ] {
        bg.extend(background(addr, &target, 2, stop.clone()).await?);
    }
    let plans = Target::Post("/v1/plans", cheap.clone());
    let health = Target::Get("/healthz");
    let (p, h) = tokio::join!(run_scenario(addr, &plans, 1, warmup, duration), run_scenario(addr, &health, 1, warmup, duration));
    stop.store(true, Ordering::Relaxed);
    let (p, h) = (p?, h?);
    let (mut done, mut failed) = (0, 0);
    for t in bg {
        let (d, f) = t.await.map_err(|e| e.to_string())?;
        done += d;
        failed += f;
    }
    let p99 = ms(p.hist.value_at_quantile(0.99));
    println!(
        "expensive load (6 conns: pso, sidewinder, 20-item flood_fill batches): {done} answered, {failed} not 2xx (queued past the deadline)"
    );
    for (name, o) in [("ahg+tour", &p), ("healthz", &h)] {
        println!(
            "  {:<9} 1 conn {:>8.0} req/s  p50 {:>7.3} ms  p99 {:>7.3} ms  max {:>7.3} ms  errors {}",
            name,
            o.count as f64 / o.seconds,
            ms(o.hist.value_at_quantile(0.5)),
            ms(o.hist.value_at_quantile(0.99)),
            ms(o.hist.max()),
            o.errors
        );
    }
    let mut ok = true;
    if p.errors > 0 || p.count == 0 {
        eprintln!("FAIL: interactive plans under expensive load: {} errors, {} answered", p.errors, p.count);
        ok = false;
    }
    if h.errors > 0 || h.count == 0 {
        eprintln!("FAIL: /healthz under expensive load: {} errors, {} answered", h.errors, h.count);
        ok = false;
    }
    if p99 > p99_max {
        eprintln!("FAIL: interactive p99 under expensive load {p99:.3} ms > {p99_max} ms");
        ok = false;
    }
    Ok(ok)
}

fn ms(us: u64) -> f64 {
    us as f64 / 1000.0
}

/// Paper-sized plan requests for the stored profile.
fn plan_bodies(profile_id: &str, n: usize) -> Vec<Bytes> {
    let mut sampler = RoiSampler::table1(20240604);
    let camera = Camera::table1();
    let mut out = Vec::with_capacity(n);
    let mut k = 0usize;
    while out.len() < n {
        let roi = if k.is_multiple_of(2) { sampler.circle() } else { sampler.polygon() };
        k += 1;
        let Ok(scene) = Scene::new(camera, Platform::table1(), GimbalLimits::default(), Some(2.0), &roi) else { continue };
        let Ok(cov) = plan(Method::Ahg, &scene, &PlanOptions::default()) else { continue };
        if !(6..=15).contains(&cov.cells.len()) {
            continue;
        }
        let roi_json = match roi {
            RoiShape::Circle { center, radius } => serde_json::json!({"type": "circle", "center_m": center, "radius_m": radius}),
            RoiShape::Polygon { vertices } => serde_json::json!({"type": "polygon", "vertices_m": vertices}),
        };
        let body = serde_json::json!({
            "profile_id": profile_id,
            "platform": {"altitude_m": 5000.0, "heading_deg": 20.0, "position_m": [0.0, 0.0]},
            "roi": roi_json, "method": "ahg", "path": "tour"
        });
        out.push(Bytes::from(body.to_string()));
    }
    out
}

async fn run(args: Args) -> Result<bool, String> {
    let duration = Duration::from_secs_f64(args.duration_s.unwrap_or(if args.quick { 1.0 } else { 5.0 }));
    let warmup = Duration::from_secs_f64(args.warmup_s.unwrap_or(if args.quick { 0.3 } else { 1.0 }));
    let p50_max = args.p50_ms.unwrap_or(if args.quick { 10.0 } else { 1.0 });
    let p99_max = args.p99_ms.unwrap_or(if args.quick { 50.0 } else { 5.0 });
    let bin = server_binary(args.server.clone())?;
    let server = start_server(&bin)?;
    let addr = server.addr.clone();
    let mut sender = connect(&addr).await?;
    let profile = serde_json::json!({"name": "table1", "camera": {"focal_length_mm": 50.0, "pixel_size_um": 12.0, "pixels_x": 640, "pixels_y": 480},
                                     "resolution_threshold_m": 2.0});
    let (status, body) =
        send(&mut sender, build(&addr, &Target::Post("/v1/profiles", Arc::new(vec![Bytes::from(profile.to_string())])), 0)).await?;
    if status != 201 {
        return Err(format!("registering the profile answered {status}: {}", String::from_utf8_lossy(&body)));
    }
    let id = serde_json::from_slice::<serde_json::Value>(&body).map_err(|e| e.to_string())?["id"].as_str().unwrap_or_default().to_string();
    let bodies = Arc::new(plan_bodies(&id, 200));
    // Every request body must plan before we time it.
    for (i, b) in bodies.iter().enumerate() {
        let (s, text) = send(&mut sender, build(&addr, &Target::Post("/v1/plans", Arc::new(vec![b.clone()])), 0)).await?;
        if s != 200 {
            return Err(format!("plan request {i} answered {s}: {}", String::from_utf8_lossy(&text)));
        }
    }
    println!(
        "server {addr}, {} plan requests (ahg + tour, 6..=15 cells), warm-up {:?}, measured {:?} per row",
        bodies.len(),
        warmup,
        duration
    );
    println!(
        "{:<10} {:>5} {:>10} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7}",
        "endpoint", "conns", "req/s", "p50 ms", "p90 ms", "p99 ms", "p99.9 ms", "max ms", "errors"
    );
    let mut ok = true;
    let mut rps = std::collections::HashMap::new();
    for (name, target) in [("healthz", Target::Get("/healthz")), ("plans", Target::Post("/v1/plans", bodies.clone()))] {
        for &c in &args.connections {
            let o = run_scenario(&addr, &target, c, warmup, duration).await?;
            let h = &o.hist;
            let r = o.count as f64 / o.seconds;
            rps.insert((name, c), r);
            println!(
                "{:<10} {:>5} {:>10.0} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>7}",
                name,
                c,
                r,
                ms(h.value_at_quantile(0.5)),
                ms(h.value_at_quantile(0.9)),
                ms(h.value_at_quantile(0.99)),
                ms(h.value_at_quantile(0.999)),
                ms(h.max()),
                o.errors
            );
            if o.errors > 0 {
                eprintln!("FAIL: {} errors on {name} at {c} connections", o.errors);
                ok = false;
            }
            if o.count == 0 {
                eprintln!("FAIL: no request completed on {name} at {c} connections");
                ok = false;
            }
            if name == "plans" && c == 4 {
                let (p50, p99) = (ms(h.value_at_quantile(0.5)), ms(h.value_at_quantile(0.99)));
                if p50 > p50_max {
                    eprintln!("FAIL: plans p50 at 4 connections {p50:.3} ms > {p50_max} ms");
                    ok = false;
                }
                if p99 > p99_max {
                    eprintln!("FAIL: plans p99 at 4 connections {p99:.3} ms > {p99_max} ms");
                    ok = false;
                }
            }
        }
    }
    let interactive_p99 = args.interactive_p99_ms.unwrap_or(if args.quick { 50.0 } else { 25.0 });
    ok &= expensive_scenario(&addr, &id, bodies.clone(), warmup, duration, interactive_p99).await?;
    let top = args.connections.iter().copied().max().unwrap_or(1);
    if let (Some(p), Some(h)) = (rps.get(&("plans", top)), rps.get(&("healthz", top))) {
        println!("plan / healthz throughput at {top} connections: {:.1} %", 100.0 * p / h);
    }
    drop(server);
    Ok(ok)
}

fn main() -> ExitCode {
    let args = Args::parse();
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().expect("runtime");
    match rt.block_on(run(args)) {
        Ok(true) => {
            println!("load test passed");
            ExitCode::SUCCESS
        }
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("load test failed: {e}");
            ExitCode::FAILURE
        }
    }
}
