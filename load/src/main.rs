//! Closed-loop load test of the stepstare service.
//!
//! Starts the release server on 127.0.0.1:0 with a temporary SQLite
//! database, registers a profile, then drives `c` keep-alive HTTP/1.1
//! connections, each sending its next request as soon as the previous answer
//! is read (no sleep-based pacing), for a fixed time after a warm-up.
//! Plan requests are paper-sized ROIs (6..=15 AHG cells, circles and
//! polygons alternately, Sec. 5.1) with `ahg` + `tour`; a row of region
//! requests (L/U/comb shapes, shapes with holes, stars; 6..=30 cells) follows,
//! then one of paper-sized regions with holes (6..=15 cells). With `--wrk`,
//! wrk drives the same rows afterwards.
//! Latencies go into HDR histograms. A last scenario keeps six connections busy with expensive
//! work (PSO, sidewinder, flood-fill batches) while one connection plans
//! AHG + tour and one polls `/healthz`. Then the plan requests go as one
//! streamed NDJSON batch through one connection (100 000 lines), compared
//! with the single POSTs at the largest connection count, with the
//! server's RSS sampled and single plans sent beside it. Exits non-zero
//! when an assertion fails.

mod client;
mod scenario;
mod server;
mod stream;
mod wrk;

use bytes::Bytes;
use clap::Parser;
use client::{Target, build, connect, send};
use scenario::{expensive_scenario, run_scenario};
use server::{server_binary, start_server};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Duration;
use stepstare::coverage::{Method, PlanOptions, plan};
use stepstare::dataset::RoiSampler;
use stepstare::dataset::regions::{Family, with_ahg_cells};
use stepstare::geometry::{Camera, GimbalLimits, Platform};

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
    /// Lines of the streamed batch (default 100 000, quick 5 000).
    #[arg(long)]
    stream_lines: Option<usize>,
    /// Least plans/s of the streamed batch, as a fraction of single POSTs
    /// at the largest connection count (default 0.8, quick 0.5).
    #[arg(long)]
    stream_ratio: Option<f64>,
    /// Also drive the rows with this wrk binary (`-t2`, the largest
    /// connection count), after the closed loops here.
    #[arg(long)]
    wrk: Option<PathBuf>,
}

pub(crate) fn ms(us: u64) -> f64 {
    us as f64 / 1000.0
}

/// An `ahg` + `tour` plan request for `roi` with the stored profile.
fn plan_body(profile_id: &str, roi: &stepstare::geometry::RoiShape) -> Bytes {
    let roi = serde_json::to_value(stepstare::api::dto::RoiDto::from_domain(roi)).expect("an ROI serialises");
    let body = serde_json::json!({
        "profile_id": profile_id,
        "platform": {"altitude_m": 5000.0, "heading_deg": 20.0, "position_m": [0.0, 0.0]},
        "roi": roi, "method": "ahg", "path": "tour"
    });
    Bytes::from(body.to_string())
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
        let Ok(scene) = stepstare::planner::scene(camera, Platform::table1(), GimbalLimits::default(), Some(2.0), &roi) else { continue };
        let Ok(cov) = plan(Method::Ahg, &scene, &PlanOptions::default()) else { continue };
        if !(6..=15).contains(&cov.cells.len()) {
            continue;
        }
        out.push(plan_body(profile_id, &roi));
    }
    out
}

/// Region plan requests of `families` (drawn in turn) with AHG cell
/// counts in `cells`, for the stored profile.
fn region_bodies(profile_id: &str, families: &[Family], n: usize, cells: std::ops::RangeInclusive<usize>) -> Vec<Bytes> {
    with_ahg_cells(20261215, families, n, cells).iter().map(|(roi, _)| plan_body(profile_id, roi)).collect()
}

/// Store the Table 1 profile; its id.
async fn register(sender: &mut client::Sender, addr: &str) -> Result<String, String> {
    let profile = serde_json::json!({"name": "table1", "camera": {"focal_length_mm": 50.0, "pixel_size_um": 12.0, "pixels_x": 640, "pixels_y": 480},
                                     "resolution_threshold_m": 2.0});
    let (status, body) =
        send(sender, build(addr, &Target::Post("/v1/profiles", Arc::new(vec![Bytes::from(profile.to_string())])), 0)).await?;
    if status != 201 {
        return Err(format!("registering the profile answered {status}: {}", String::from_utf8_lossy(&body)));
    }
    Ok(serde_json::from_slice::<serde_json::Value>(&body).map_err(|e| e.to_string())?["id"].as_str().unwrap_or_default().to_string())
}

/// On a fresh server (so that its memory is the batch's, not what the
/// rows before left): the plan requests as single POSTs on `c`
/// connections, then `n` of them as one streamed batch beside one
/// connection of single plans.
async fn streamed_row(
    bin: &std::path::Path,
    c: usize,
    n: usize,
    warmup: Duration,
    duration: Duration,
    ratio: f64,
    p99_max: f64,
) -> Result<bool, String> {
    let server = start_server(&bin.to_path_buf())?;
    let addr = server.addr.clone();
    let id = register(&mut connect(&addr).await?, &addr).await?;
    let bodies = Arc::new(plan_bodies(&id, 200));
    let singles = run_scenario(&addr, server.pid(), &Target::Post("/v1/plans", bodies.clone()), c, warmup, duration).await?;
    let singles_rps = singles.count as f64 / singles.seconds;
    println!("fresh server {addr}: single POSTs at {c} connections {singles_rps:.0} req/s, {} errors", singles.errors);
    let streamed = stream::stream_batch(&addr, server.pid(), bodies.clone(), n).await?;
    let mut ok = singles.errors == 0 && stream::report("streamed batch", &streamed, n, singles_rps, ratio, 100.0, p99_max);
    // The same lines through curl, as a user would send them.
    if let Some(curl) = which("curl") {
        let file = server.dir.join("requests.jsonl");
        let text: Vec<u8> = (0..n).flat_map(|k| bodies[k % bodies.len()].iter().copied().chain(std::iter::once(b'\n'))).collect();
        std::fs::write(&file, text).map_err(|e| e.to_string())?;
        let curled = tokio::task::block_in_place(|| stream::curl_batch(&curl, &addr, server.pid(), &file))?;
        ok &= stream::report("streamed batch through curl", &curled, n, singles_rps, ratio, 100.0, p99_max);
    }
    Ok(ok)
}

/// `name` on the `PATH`.
fn which(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|p| std::env::split_paths(&p).map(|d| d.join(name)).find(|f| f.is_file()))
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
    let id = register(&mut sender, &addr).await?;
    let bodies = Arc::new(plan_bodies(&id, 200));
    // Concave shapes, shapes with holes and stars, up to 30 cells (tours
    // beyond the exact range among them); then shapes with holes of the
    // plan requests' sizes (exact tours).
    let regions = Arc::new(region_bodies(&id, &[Family::Lucomb, Family::Holes, Family::Star], 60, 6..=30));
    let holes = Arc::new(region_bodies(&id, &[Family::Holes], 60, 6..=15));
    // Every request body must plan before we time it.
    for (i, b) in bodies.iter().chain(regions.iter()).chain(holes.iter()).enumerate() {
        let (s, text) = send(&mut sender, build(&addr, &Target::Post("/v1/plans", Arc::new(vec![b.clone()])), 0)).await?;
        if s != 200 {
            return Err(format!("plan request {i} answered {s}: {}", String::from_utf8_lossy(&text)));
        }
    }
    println!(
        "server {addr}, {} plan requests (ahg + tour, 6..=15 cells), {} region requests (L/U/comb, holes, stars; 6..=30 cells) and {} with holes (6..=15 cells), warm-up {:?}, measured {:?} per row",
        bodies.len(),
        regions.len(),
        holes.len(),
        warmup,
        duration
    );
    println!(
        "{:<10} {:>5} {:>10} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7} {:>9} {:>12}",
        "endpoint", "conns", "req/s", "p50 ms", "p90 ms", "p99 ms", "p99.9 ms", "max ms", "errors", "srv cores", "req/core-s"
    );
    let mut ok = true;
    let mut rps = std::collections::HashMap::new();
    let mut per_core = std::collections::HashMap::new();
    let rows = [
        ("healthz", Target::Get("/healthz")),
        ("plans", Target::Post("/v1/plans", bodies.clone())),
        ("regions", Target::Post("/v1/plans", regions.clone())),
        ("holes", Target::Post("/v1/plans", holes.clone())),
    ];
    for (name, target) in rows {
        for &c in &args.connections {
            let o = run_scenario(&addr, server.pid(), &target, c, warmup, duration).await?;
            let h = &o.hist;
            let r = o.count as f64 / o.seconds;
            rps.insert((name, c), r);
            // The server's CPU while measured: what a replica's capacity
            // per core is (the load generator shares the machine).
            let cores = o.server_cpu_s / o.seconds;
            let per_core_s = if o.server_cpu_s > 0.0 { o.count as f64 / o.server_cpu_s } else { 0.0 };
            per_core.insert((name, c), (per_core_s, cores));
            println!(
                "{:<10} {:>5} {:>10.0} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>7} {:>9.2} {:>12.0}",
                name,
                c,
                r,
                ms(h.value_at_quantile(0.5)),
                ms(h.value_at_quantile(0.9)),
                ms(h.value_at_quantile(0.99)),
                ms(h.value_at_quantile(0.999)),
                ms(h.max()),
                o.errors,
                cores,
                per_core_s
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
    ok &= expensive_scenario(&addr, server.pid(), &id, bodies.clone(), warmup, duration, interactive_p99).await?;
    let top = args.connections.iter().copied().max().unwrap_or(1);
    for (label, row) in [("plan", "plans"), ("region plan", "regions"), ("holed region plan", "holes")] {
        if let (Some(p), Some(h)) = (rps.get(&(row, top)), rps.get(&("healthz", top))) {
            println!("{label} / healthz throughput at {top} connections: {:.1} %", 100.0 * p / h);
        }
    }
    if let Some((n, cores)) = per_core.get(&("plans", top)) {
        println!("capacity: {n:.0} plans per server CPU-second at {top} connections (the server busy on {cores:.2} cores)");
    }
    if let Some(bin) = &args.wrk {
        // wrk runs as a child process; this worker waits for it.
        let rows: [(&str, &[Bytes]); 3] = [("plans", &bodies), ("regions", &regions), ("holes", &holes)];
        ok &= tokio::task::block_in_place(|| wrk_rows(bin, &server.dir, &addr, &rows, top, warmup, duration))?;
    }
    drop(server);
    let n = args.stream_lines.unwrap_or(if args.quick { 5_000 } else { 100_000 });
    let ratio = args.stream_ratio.unwrap_or(if args.quick { 0.5 } else { 0.8 });
    ok &= streamed_row(&bin, top, n, warmup, duration, ratio, interactive_p99).await?;
    Ok(ok)
}

/// The rows again under wrk at `connections`: a warm-up run, then the
/// measured one; false when wrk saw errors.
fn wrk_rows(
    bin: &std::path::Path,
    dir: &std::path::Path,
    addr: &str,
    rows: &[(&str, &[Bytes])],
    connections: usize,
    warmup: Duration,
    duration: Duration,
) -> Result<bool, String> {
    let (script, paths) = wrk::write_files(dir, rows)?;
    let mut ok = true;
    let mut measured = Vec::new();
    println!("{:<10} {:>5} {:>10} {:>8} {:>8} {:>8} {:>7}", "wrk -t2", "conns", "req/s", "p50 ms", "p90 ms", "p99 ms", "errors");
    let all = std::iter::once(("healthz", None)).chain(rows.iter().zip(&paths).map(|((name, _), path)| (*name, Some(path.as_path()))));
    for (name, path) in all {
        wrk::run(bin, &script, addr, path, connections, warmup)?;
        let o = wrk::run(bin, &script, addr, path, connections, duration)?;
        println!("{:<10} {:>5} {:>10.0} {:>8.3} {:>8.3} {:>8.3} {:>7}", name, connections, o.rps, o.p50_ms, o.p90_ms, o.p99_ms, o.errors);
        if o.errors > 0 {
            eprintln!("FAIL: wrk saw {} errors on {name}", o.errors);
            ok = false;
        }
        measured.push((name, o.rps));
    }
    let healthz = measured[0].1;
    for (name, rps) in &measured[1..] {
        println!("wrk {name} / healthz throughput at {connections} connections: {:.1} %", 100.0 * rps / healthz);
    }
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
