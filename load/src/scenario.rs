//! Closed-loop scenarios: measured loops, unmeasured background loops, and
//! the interactive-under-expensive-load scenario.

use crate::client::{Target, build, connect, send};
use crate::ms;
use bytes::Bytes;
use hdrhistogram::Histogram;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

pub struct Outcome {
    pub hist: Histogram<u64>,
    pub count: u64,
    pub errors: u64,
    pub seconds: f64,
    /// CPU seconds the server used while measured (0 where /proc cannot tell).
    pub server_cpu_s: f64,
}

/// Closed loop on `c` connections to the server `pid` at `addr`: warm up,
/// then measure for `duration`.
pub async fn run_scenario(
    addr: &str,
    pid: u32,
    target: &Target,
    c: usize,
    warmup: Duration,
    duration: Duration,
) -> Result<Outcome, String> {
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
    let cpu_before = crate::stream::cpu_seconds(pid);
    tokio::time::sleep(duration).await;
    measuring.store(false, Ordering::Relaxed);
    let server_cpu_s = crate::stream::cpu_seconds(pid) - cpu_before;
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
    Ok(Outcome { hist, count, errors, seconds, server_cpu_s })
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
pub async fn expensive_scenario(
    addr: &str,
    pid: u32,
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
    let (p, h) = tokio::join!(run_scenario(addr, pid, &plans, 1, warmup, duration), run_scenario(addr, pid, &health, 1, warmup, duration));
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
