//! Operations: Prometheus metrics that parse and move, JSON logs that are
//! one object per line, and the health check command. (The container
//! itself is built and run by `container.rs`.)

use serde_json::{Value, json};
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Duration;
use stepstare::api::http::{AppState, ServiceConfig, app, run_app};
use stepstare::store::MemoryStore;

/// Parse the exposition text strictly enough to catch format errors:
/// comment lines are HELP/TYPE/UNIT/EOF, samples are
/// `name{label="value",…} number`. Returns series → value.
fn parse_prometheus(text: &str) -> HashMap<String, f64> {
    let mut out = HashMap::new();
    let name_ok = |n: &str| {
        let mut cs = n.chars();
        cs.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_' || c == ':')
            && cs.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':')
    };
    for line in text.lines().filter(|l| !l.is_empty()) {
        if let Some(rest) = line.strip_prefix("# ") {
            let mut parts = rest.splitn(3, ' ');
            let kind = parts.next().unwrap();
            assert!(["HELP", "TYPE", "UNIT", "EOF"].contains(&kind), "bad comment line {line:?}");
            if kind != "EOF" {
                assert!(name_ok(parts.next().unwrap_or("")), "bad metric name in {line:?}");
            }
            continue;
        }
        let (series, value) = line.rsplit_once(' ').unwrap_or_else(|| panic!("no value in {line:?}"));
        let value: f64 = match value {
            "+Inf" => f64::INFINITY,
            "-Inf" => f64::NEG_INFINITY,
            v => v.parse().unwrap_or_else(|_| panic!("bad value in {line:?}")),
        };
        let name = series.split('{').next().unwrap();
        assert!(name_ok(name), "bad series name {line:?}");
        if let Some(labels) = series.strip_prefix(name)
            && !labels.is_empty()
        {
            let inner = labels.strip_prefix('{').and_then(|l| l.strip_suffix('}')).unwrap_or_else(|| panic!("bad labels {line:?}"));
            for pair in inner.split(',') {
                let (k, v) = pair.split_once('=').unwrap_or_else(|| panic!("bad label {pair:?} in {line:?}"));
                assert!(name_ok(k) && v.starts_with('"') && v.ends_with('"'), "bad label {pair:?} in {line:?}");
            }
        }
        out.insert(series.to_string(), value);
    }
    out
}

async fn start() -> (String, tokio::sync::oneshot::Sender<()>) {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let base = format!("http://{}", listener.local_addr().unwrap());
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let a = app(AppState::new(Arc::new(MemoryStore::default()), ServiceConfig::default()));
    tokio::spawn(run_app(
        listener,
        a,
        async move {
            let _ = rx.await;
        },
        Duration::from_secs(1),
    ));
    (base, tx)
}

fn plan_body() -> Value {
    json!({"profile": {"camera": crate::common::camera()},
           "platform": {"altitude_m": 5000}, "roi": {"type": "circle", "center_m": [0, 0], "radius_m": 800}, "method": "shg_fill"})
}

#[tokio::test]
async fn metrics_parse_and_move() {
    let (base, _stop) = start().await;
    let c = reqwest::Client::new();
    let scrape = || async {
        let r = c.get(format!("{base}/metrics")).send().await.unwrap();
        assert!(r.headers()["content-type"].to_str().unwrap().contains("openmetrics-text"));
        parse_prometheus(&r.text().await.unwrap())
    };
    let before = scrape().await;
    for name in ["stepstare_http_requests_in_flight", "stepstare_store_errors_total", "stepstare_plan_cells_count"] {
        assert!(before.contains_key(name), "missing {name}");
    }
    for _ in 0..3 {
        assert!(c.post(format!("{base}/v1/plans")).json(&plan_body()).send().await.unwrap().status().is_success());
    }
    assert_eq!(c.get(format!("{base}/nowhere")).send().await.unwrap().status(), 404);
    let after = scrape().await;
    let get = |m: &HashMap<String, f64>, k: &str| m.get(k).copied().unwrap_or(0.0);
    let plans = r#"stepstare_http_requests_total{route="/v1/plans",status="200"}"#;
    assert_eq!(get(&after, plans) - get(&before, plans), 3.0);
    assert_eq!(get(&after, r#"stepstare_plans_total{method="shg_fill"}"#), 3.0);
    assert_eq!(get(&after, "stepstare_plan_cells_count") - get(&before, "stepstare_plan_cells_count"), 3.0);
    assert!(get(&after, "stepstare_plan_cells_sum") > 0.0);
    assert_eq!(get(&after, r#"stepstare_http_requests_total{route="unmatched",status="404"}"#), 1.0);
    let hist = r#"stepstare_http_request_duration_seconds_count{route="/v1/plans",status="200"}"#;
    assert_eq!(get(&after, hist), 3.0);
    assert_eq!(get(&after, r#"stepstare_planner_duration_seconds_count{method="shg_fill"}"#), 3.0);
    // The scrape itself is in flight while it is rendered.
    assert_eq!(get(&after, "stepstare_http_requests_in_flight"), 1.0);
}

#[tokio::test]
async fn json_logs_are_one_object_per_line() {
    use std::io::{BufRead, BufReader, Read};
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_stepstare"))
        .args(["serve", "--listen", "127.0.0.1:0", "--database", "memory://"])
        .env("STEPSTARE_LOG_FORMAT", "json")
        .env_remove("RUST_LOG")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut first = String::new();
    stderr.read_line(&mut first).unwrap();
    let start: Value = serde_json::from_str(&first).expect("the start-up line is JSON");
    let addr = start["fields"]["addr"].as_str().expect("the start-up line names the address").to_string();
    let c = reqwest::Client::new();
    let base = format!("http://{addr}");
    c.get(format!("{base}/healthz")).send().await.unwrap();
    c.post(format!("{base}/v1/plans")).json(&plan_body()).send().await.unwrap();
    c.post(format!("{base}/v1/plans")).header("content-type", "application/json").body("{oops").send().await.unwrap();
    c.get(format!("{base}/missing")).header("x-request-id", "trace-me").send().await.unwrap();
    let ok = std::process::Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(ok.success());
    let status = child.wait().unwrap();
    let mut rest = String::new();
    stderr.read_to_string(&mut rest).unwrap();
    // Seen once under heavy load (a non-zero exit after SIGTERM): say how.
    assert!(status.success(), "exit {status:?} after SIGTERM; stderr:\n{first}{rest}");
    let mut stdout = String::new();
    child.stdout.take().unwrap().read_to_string(&mut stdout).unwrap();
    let lines: Vec<&str> = std::iter::once(first.trim_end()).chain(rest.lines()).chain(stdout.lines()).collect();
    let objects: Vec<Value> = lines
        .iter()
        .map(|l| {
            let v: Value = serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l:?}"));
            assert!(v.is_object(), "not an object: {l}");
            v
        })
        .collect();
    let requests: Vec<&Value> = objects.iter().filter(|o| o["fields"]["message"] == "request").collect();
    assert_eq!(requests.len(), 4, "one line per request: {lines:#?}");
    for r in &requests {
        let f = &r["fields"];
        assert!(f["request_id"].as_str().is_some_and(|s| !s.is_empty()) && f["route"].is_string(), "{r}");
        assert!(f["status"].is_u64() && f["latency_ms"].is_f64(), "{r}");
        assert_eq!(r["level"], "INFO");
    }
    assert!(requests.iter().any(|r| r["fields"]["request_id"] == "trace-me" && r["fields"]["status"] == 404));
    assert!(requests.iter().any(|r| r["fields"]["route"] == "/v1/plans" && r["fields"]["status"] == 400));
    assert!(objects.iter().any(|o| o["fields"]["message"] == "stopped"), "the shutdown is logged too");
}

#[test]
fn healthcheck_command_reports_the_service_state() {
    let rt = tokio::runtime::Runtime::new().unwrap();
    let (base, stop) = rt.block_on(start());
    let run = |url: &str| std::process::Command::new(env!("CARGO_BIN_EXE_stepstare")).args(["healthcheck", "--url", url]).status().unwrap();
    assert!(run(&format!("{base}/healthz")).success());
    assert!(!run(&format!("{base}/nope")).success(), "a 404 is unhealthy");
    drop(stop);
    drop(rt);
    assert!(!run("http://127.0.0.1:9/healthz").success(), "nothing listens there: unhealthy");
}

/// After SIGTERM with a shutdown delay, `/readyz` turns 503 at once while
/// new connections and plans are still served; the server stops, with exit
/// 0, only once the delay has passed.
#[tokio::test]
async fn sigterm_turns_readyz_away_but_serves_until_the_delay_ends() {
    // Long enough that a slow request under a loaded CI machine still
    // ends well inside it.
    const DELAY: Duration = Duration::from_millis(3000);
    let (mut child, base) = crate::common::start_binary_with("memory://", &["--shutdown-delay-ms", &DELAY.as_millis().to_string()]);
    // A fresh connection per request: new connections must be accepted too.
    let c = reqwest::Client::builder().pool_max_idle_per_host(0).build().unwrap();
    assert_eq!(c.get(format!("{base}/readyz")).send().await.unwrap().status(), 200);
    let signalled = std::time::Instant::now();
    crate::common::sigterm(child.id());
    let mut not_ready = None;
    while not_ready.is_none() && signalled.elapsed() < DELAY / 2 {
        let r = c.get(format!("{base}/readyz")).send().await.unwrap();
        if r.status() == 503 {
            not_ready = Some(crate::common::problem(r, 503).await);
        }
    }
    let problem = not_ready.expect("/readyz answered 503 within half the delay");
    assert_eq!(problem["type"], "/problems/shutting-down");
    assert!(problem["detail"].as_str().unwrap().contains("--shutdown-delay-ms"), "{problem}");
    let mut served = 0;
    while signalled.elapsed() < DELAY / 2 {
        assert_eq!(c.get(format!("{base}/healthz")).send().await.unwrap().status(), 200);
        let r = c.post(format!("{base}/v1/plans")).json(&plan_body()).send().await.unwrap();
        assert_eq!(r.status(), 200, "plans are served during the delay");
        served += 1;
    }
    assert!(served > 0);
    assert!(child.try_wait().unwrap().is_none(), "the server stopped before its delay passed");
    let status = tokio::task::spawn_blocking(move || child.wait().unwrap()).await.unwrap();
    let stopped = signalled.elapsed();
    assert!(status.success(), "exit {status:?}");
    assert!(stopped >= DELAY && stopped < DELAY + Duration::from_secs(5), "stopped after {stopped:?}");
}
