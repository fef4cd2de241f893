//! Streamed (NDJSON) batches and the connections they come on: every
//! line's index and status in both orders, bad lines among good ones,
//! bounded memory over 200 000 lines, a disconnect that frees the lanes, a
//! client that does not read, and connections that stall.

use crate::common::{TestApp, camera, circle, plan_inline, spawn_with, start_binary_with};
use reqwest::StatusCode;
use serde_json::{Value, json};
use std::io::{Read, Write};
use std::time::{Duration, Instant};
use stepstare::api::http::{Connections, MAX_LINE_BYTES, ServiceConfig};

/// POST `body` as NDJSON to the batch path (with `query`); the answer's
/// lines, parsed.
async fn stream(app: &TestApp, query: &str, body: String) -> Vec<Value> {
    let r = app
        .client
        .post(app.url(&format!("/v1/plans/batch{query}")))
        .header("content-type", "application/x-ndjson")
        .body(body)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    assert_eq!(r.headers()["content-type"], "application/x-ndjson");
    let text = r.text().await.unwrap();
    assert!(text.ends_with('\n'), "every line ends with a newline");
    text.lines().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}"))).collect()
}

fn without_times(mut plan: Value) -> Value {
    if let Some(m) = plan["metrics"].as_object_mut() {
        m.retain(|k, _| !k.ends_with("_time_us"));
    }
    plan
}

fn circle_at(x: f64) -> Value {
    plan_inline(json!({"type": "circle", "center_m": [x, -300.0], "radius_m": 700.0}))
}

/// In input order every line is answered once, by index, after every line
/// before it; bad lines (not JSON, not a plan request, invalid values,
/// over 1 MiB) get their own problem with single-plan field names, a blank
/// line is skipped but counted, and the batch goes on.
#[tokio::test]
async fn lines_answer_in_input_order_bad_ones_with_their_own_problem() {
    let app = spawn_with(ServiceConfig::default()).await;
    let bad_radius = plan_inline(json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": -1.0}));
    let long = format!("{{\"pad\": \"{}\"}}", "x".repeat(MAX_LINE_BYTES));
    let mut lines = vec![plan_inline(circle()).to_string(), "not json".into(), String::new(), r#"{"roi": 3}"#.into(), long];
    lines.push(bad_radius.to_string());
    lines.extend((0..24).map(|k| circle_at(900.0 + 40.0 * k as f64).to_string()));
    // The last line has no newline of its own.
    let answers = stream(&app, "", lines.join("\n")).await;
    let indices: Vec<u64> = answers.iter().map(|a| a["index"].as_u64().unwrap()).collect();
    let expected: Vec<u64> = (0..lines.len() as u64).filter(|&i| i != 2).collect();
    assert_eq!(indices, expected);
    let status = |i: usize| answers[i]["status"].as_u64().unwrap();
    assert_eq!([status(0), status(1), status(2), status(3), status(4)], [200, 400, 422, 413, 422]);
    assert_eq!(answers[1]["problem"]["type"], "/problems/malformed-request");
    assert!(answers[3]["problem"]["detail"].as_str().unwrap().contains("longer than 1048576 bytes"), "{}", answers[3]);
    assert_eq!(answers[4]["problem"]["errors"][0]["field"], "roi.radius_m");
    for a in &answers[5..] {
        assert_eq!(a["status"], 200, "{a}");
        assert!(a.get("problem").is_none());
    }
    // A line's plan is what a single POST answers.
    let single: Value = app.post("/v1/plans", &plan_inline(circle())).await.json().await.unwrap();
    assert_eq!(without_times(answers[0]["plan"].clone()), without_times(single));
}

/// With `order=completion` a slow line no longer holds back the ones after
/// it; every line is still answered exactly once.
#[tokio::test]
async fn completion_order_lets_fast_lines_pass_a_slow_one() {
    let app = spawn_with(ServiceConfig::default()).await;
    let mut slow = plan_inline(json!({"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 1500.0}));
    slow["method"] = json!("pso");
    let lines: Vec<String> =
        std::iter::once(slow.to_string()).chain((0..10).map(|k| circle_at(900.0 + 50.0 * k as f64).to_string())).collect();
    let body = lines.join("\n") + "\n";
    let input = stream(&app, "?order=input", body.clone()).await;
    assert_eq!(input.iter().map(|a| a["index"].as_u64().unwrap()).collect::<Vec<_>>(), (0..11).collect::<Vec<_>>());
    let done = stream(&app, "?order=completion", body).await;
    let mut indices: Vec<u64> = done.iter().map(|a| a["index"].as_u64().unwrap()).collect();
    assert_ne!(indices[0], 0, "the PSO line came first: {indices:?}");
    indices.sort_unstable();
    assert_eq!(indices, (0..11).collect::<Vec<_>>());
    assert!(done.iter().all(|a| a["status"] == 200));
    let r =
        app.client.post(app.url("/v1/plans/batch?order=sideways")).header("content-type", "application/x-ndjson").body("{}\n").send().await;
    let v = crate::common::problem(r.unwrap(), 422).await;
    assert_eq!(v["errors"][0]["field"], "order");
}

/// Send a streamed batch's head (with `headers` added) to `addr` by hand,
/// read the interim answer where `headers` expect one, then send `body`;
/// what the server answered by the time it closed (or 5 s).
fn by_hand(addr: &str, headers: &str, length: usize, body: &[u8]) -> String {
    let mut s = std::net::TcpStream::connect(addr).unwrap();
    let head = format!(
        "POST /v1/plans/batch HTTP/1.1\r\nHost: x\r\nContent-Type: application/x-ndjson\r\n{headers}Content-Length: {length}\r\n\r\n"
    );
    s.write_all(head.as_bytes()).unwrap();
    s.set_read_timeout(Some(Duration::from_millis(500))).unwrap();
    let mut interim = [0u8; 64];
    let k = if headers.contains("Expect") { s.read(&mut interim).expect("an interim answer within 500 ms") } else { 0 };
    let interim = String::from_utf8_lossy(&interim[..k]).to_string();
    s.write_all(body).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let mut text = Vec::new();
    let _ = s.read_to_end(&mut text);
    interim + &String::from_utf8_lossy(&text)
}

fn rss_kb(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    status.lines().find_map(|l| l.strip_prefix("VmRSS:")).and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok()).unwrap()
}

/// 200 000 lines through the real server: every one answered in order,
/// and its memory grows by a small fraction of the body (70 MB) or of the
/// answers (some 150 MB) while it streams.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_hundred_thousand_lines_in_bounded_memory() {
    let (mut child, base) = start_binary_with("memory://", &[]);
    let pid = child.id();
    let mut line = json!({"profile": {"camera": camera()}, "platform": {"altitude_m": 5000.0},
                          "roi": {"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 300.0}, "method": "grid_fill"})
    .to_string();
    line.push('\n');
    let n = 200_000;
    let body = line.repeat(n);
    let client = reqwest::Client::new();
    // Warm the server up, then take its memory.
    client.get(format!("{base}/healthz")).send().await.unwrap();
    let before = rss_kb(pid);
    let max = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(before));
    let seen = max.clone();
    let sampler = tokio::spawn(async move {
        while std::fs::metadata(format!("/proc/{pid}/status")).is_ok() {
            seen.fetch_max(rss_kb(pid), std::sync::atomic::Ordering::Relaxed);
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    });
    let mut r =
        client.post(format!("{base}/v1/plans/batch")).header("content-type", "application/x-ndjson").body(body).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let (mut lines, mut rest) = (0u64, Vec::new());
    while let Some(chunk) = r.chunk().await.unwrap() {
        rest.extend_from_slice(&chunk);
        while let Some(nl) = rest.iter().position(|&b| b == b'\n') {
            let head = String::from_utf8_lossy(&rest[..nl.min(40)]).to_string();
            assert!(head.starts_with(&format!("{{\"index\":{lines},\"status\":200,")), "line {lines}: {head}");
            rest.drain(..=nl);
            lines += 1;
        }
    }
    assert_eq!(lines, n as u64);
    sampler.abort();
    let during = max.load(std::sync::atomic::Ordering::Relaxed).max(rss_kb(pid));
    let _ = child.kill();
    let _ = child.wait();
    let grew_mb = (during.saturating_sub(before)) as f64 / 1024.0;
    eprintln!("RSS {before} kB before, {during} kB at most while streaming {n} lines");
    assert!(grew_mb < 40.0, "the server grew by {grew_mb:.1} MB ({before} kB before)");
}

/// A client that goes away mid-stream cancels the rest: the one expensive
/// lane is free at once for the next request, not after the batch's
/// queued PSO lines.
#[tokio::test]
async fn a_disconnect_mid_stream_frees_the_lanes() {
    let cfg = ServiceConfig { expensive_threads: 1, batch_in_flight: 8, ..ServiceConfig::default() }
        .with_request_timeout(Duration::from_millis(1000));
    let app = spawn_with(cfg).await;
    let mut pso = plan_inline(json!({"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 1500.0}));
    pso["method"] = json!("pso");
    let body = (pso.to_string() + "\n").repeat(8);
    let client = reqwest::Client::new();
    let mut r = client.post(app.url("/v1/plans/batch")).header("content-type", "application/x-ndjson").body(body).send().await.unwrap();
    // The first line (about half a second of PSO), then hang up.
    let first = r.chunk().await.unwrap().unwrap();
    assert!(first.starts_with(b"{\"index\":0,\"status\":200"), "{}", String::from_utf8_lossy(&first));
    drop(r);
    drop(client);
    // Seven more PSO lines would hold the lane for about 3.5 s.
    let start = Instant::now();
    let single = app.post("/v1/plans", &pso).await;
    assert_eq!(single.status(), StatusCode::OK);
    assert!(start.elapsed() < Duration::from_millis(1600), "{:?}", start.elapsed());
}

/// A streaming client that never reads its answers slows only itself: the
/// server stops reading its body (the client's writes block), and another
/// client is answered at once.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_does_not_read_is_held_back_alone() {
    let app = spawn_with(ServiceConfig::default()).await;
    let line = circle_at(1000.0).to_string() + "\n";
    let n = 150_000;
    let total = line.len() * n;
    let addr = app.base.trim_start_matches("http://").to_string();
    let written = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let count = written.clone();
    let mut socket = std::net::TcpStream::connect(&addr).unwrap();
    let other_end = socket.try_clone().unwrap();
    let writer = std::thread::spawn(move || {
        let head = format!(
            "POST /v1/plans/batch HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/x-ndjson\r\nContent-Length: {total}\r\n\r\n"
        );
        socket.write_all(head.as_bytes()).unwrap();
        for _ in 0..n {
            if socket.write_all(line.as_bytes()).is_err() {
                break;
            }
            count.fetch_add(line.len(), std::sync::atomic::Ordering::Relaxed);
        }
    });
    tokio::time::sleep(Duration::from_secs(2)).await;
    let then = written.load(std::sync::atomic::Ordering::Relaxed);
    let start = Instant::now();
    let r = app.post("/v1/plans", &plan_inline(circle())).await;
    assert_eq!(r.status(), StatusCode::OK);
    assert!(start.elapsed() < Duration::from_millis(200), "{:?}", start.elapsed());
    tokio::time::sleep(Duration::from_secs(1)).await;
    // What the sockets' buffers hold (some megabytes on loopback) and no
    // more: nothing was taken in the last second.
    let sent = written.load(std::sync::atomic::Ordering::Relaxed);
    assert_eq!(sent, then, "the server read on");
    assert!(sent < total / 2, "{sent} of {total} bytes taken");
    // Hang up: the blocked writer fails and the server drops the batch.
    other_end.shutdown(std::net::Shutdown::Both).unwrap();
    writer.join().unwrap();
}

/// An unfinished request head is closed after the header read timeout, an
/// idle connection (fresh, or after its answer) after the idle timeout,
/// and beyond the connection cap a new client waits for a slot.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stalled_connections_are_closed_and_capped() {
    let limits = Connections { max: 3, header_read_timeout: Duration::from_millis(300), idle_timeout: Duration::from_millis(700) };
    let app = spawn_with(ServiceConfig { connections: limits, ..ServiceConfig::default() }).await;
    let addr = app.base.trim_start_matches("http://").to_string();
    let closed_after = |mut s: std::net::TcpStream, start: Instant| {
        std::thread::spawn(move || {
            s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
            let mut buf = [0u8; 4096];
            let mut text = Vec::new();
            loop {
                match s.read(&mut buf) {
                    Ok(0) => break,
                    Ok(k) => text.extend_from_slice(&buf[..k]),
                    Err(e) => panic!("not closed within 5 s: {e}"),
                }
            }
            (start.elapsed(), String::from_utf8_lossy(&text).to_string())
        })
    };
    let start = Instant::now();
    let mut partial = std::net::TcpStream::connect(&addr).unwrap();
    partial.write_all(b"POST /v1/plans HTTP/1.1\r\nHost: x\r\nContent-Type: app").unwrap();
    let partial = closed_after(partial, start);
    let idle = closed_after(std::net::TcpStream::connect(&addr).unwrap(), start);
    let mut answered = std::net::TcpStream::connect(&addr).unwrap();
    answered.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
    let answered = closed_after(answered, start);
    // A fourth connection waits in the backlog for a slot.
    let mut fourth = std::net::TcpStream::connect(&addr).unwrap();
    fourth.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n").unwrap();
    let fourth = closed_after(fourth, start);
    let (t, text) = partial.join().unwrap();
    assert!(t >= Duration::from_millis(280) && t < Duration::from_millis(650), "an unfinished head closed after {t:?}");
    assert!(text.is_empty(), "{text}");
    let (t, text) = fourth.join().unwrap();
    assert!(text.starts_with("HTTP/1.1 200"), "{text}");
    assert!(t >= Duration::from_millis(280), "the fourth connection was served at {t:?}, beyond the cap of three");
    let (t, _) = idle.join().unwrap();
    assert!(t >= Duration::from_millis(680) && t < Duration::from_millis(1400), "an idle connection closed after {t:?}");
    let (t, text) = answered.join().unwrap();
    assert!(text.starts_with("HTTP/1.1 200"), "{text}");
    assert!(t >= Duration::from_millis(680) && t < Duration::from_millis(1400), "an idle keep-alive connection closed after {t:?}");
}

/// Beyond `--max-batch-lines` one problem line says so and the rest is not
/// read; a body that stops arriving is answered up to where it stopped,
/// then by a problem line naming `--idle-timeout-ms`.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn too_many_lines_and_a_stalled_body_end_the_batch_with_a_problem() {
    let connections = Connections { idle_timeout: Duration::from_millis(300), ..Connections::default() };
    let app = spawn_with(ServiceConfig { max_batch_lines: 3, connections, ..ServiceConfig::default() }).await;
    let line = circle_at(1000.0).to_string() + "\n";
    let answers = stream(&app, "", line.repeat(5)).await;
    assert_eq!(answers.len(), 4, "{answers:?}");
    assert!(answers[..3].iter().enumerate().all(|(i, a)| a["index"] == i && a["status"] == 200));
    assert_eq!((answers[3]["index"].as_u64(), answers[3]["status"].as_u64()), (Some(3), Some(413)));
    assert!(answers[3]["problem"]["detail"].as_str().unwrap().contains("--max-batch-lines"), "{}", answers[3]);
    let addr = app.base.trim_start_matches("http://").to_string();
    let text = tokio::task::spawn_blocking(move || by_hand(&addr, "", 100_000, line.repeat(2).as_bytes())).await.unwrap();
    assert!(text.starts_with("HTTP/1.1 200"), "{text}");
    let (a, b, c) =
        (text.find(r#"{"index":0,"status":200,"#), text.find(r#"{"index":1,"status":200,"#), text.find(r#"{"index":2,"status":504,"#));
    assert!(a < b && b < c && a.is_some(), "{text}");
    assert!(text.contains("--idle-timeout-ms"), "{text}");
}

/// `Expect: 100-continue` (curl sends it with bodies over a megabyte) is
/// answered with `100 Continue` before any answer line, so the client does
/// not wait its second for it.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn expect_continue_is_answered_at_once() {
    let app = spawn_with(ServiceConfig::default()).await;
    let addr = app.base.trim_start_matches("http://").to_string();
    let line = circle_at(1000.0).to_string() + "\n";
    let text =
        tokio::task::spawn_blocking(move || by_hand(&addr, "Expect: 100-continue\r\nConnection: close\r\n", line.len(), line.as_bytes()))
            .await
            .unwrap();
    assert!(text.starts_with("HTTP/1.1 100 Continue\r\n"), "{text}");
    assert!(text.contains("HTTP/1.1 200 OK") && text.contains(r#"{"index":0,"status":200,"#), "{text}");
}
