//! Hostile and expensive work against a real server: refused up front in
//! the time validation takes, cancelled when abandoned, kept apart from
//! cheap plans; and the defects fixed with the service reshaping, each with
//! its test.

use crate::common::{camera, circle, plan_inline, problem, profile, spawn_app, spawn_with};
use reqwest::StatusCode;
use serde_json::{Value, json};
use std::time::{Duration, Instant};
use stepstare::api::http::ServiceConfig;

fn paper_platform(roi: Value, method: &str) -> Value {
    json!({"profile": {"camera": camera()}, "platform": {"altitude_m": 5000.0, "heading_deg": 20.0}, "roi": roi, "method": method, "path": "tour"})
}

/// ROIs that no plan can serve are 422s naming the field, answered without
/// planning: well within a second even for the methods that would search
/// for minutes (the bound is a hostility check, not a speed target).
#[tokio::test]
async fn impossible_rois_are_refused_up_front_naming_the_field() {
    let app = spawn_app().await;
    let cases = [
        (json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 1e308}), "ahg", "invalid-input", "roi.radius_m"),
        (json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 1e308}), "sidewinder", "invalid-input", "roi.radius_m"),
        (json!({"type": "circle", "center_m": [1e300, 0.0], "radius_m": 10.0}), "pso", "invalid-input", "roi.center_m"),
        (json!({"type": "polygon", "vertices_m": [[0.0, 0.0], [1e12, 0.0], [0.0, 5.0]]}), "ahg", "invalid-input", "roi.vertices_m[1]"),
        // Beyond the horizon ahead and behind: the zone stack cannot reach it.
        (json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 1e6}), "flood_fill", "invalid-input", "roi"),
        (json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 1e9}), "pso", "invalid-input", "roi"),
        // A 40 km disk: ~11 000 nadir tiles, over the 5000-cell cap.
        (json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 40000.0}), "sidewinder", "too-many-cells", "roi"),
        // A 10 km disk: ~700 tiles, under the cap, but seconds to minutes
        // of sidewinder replanning.
        (json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 10000.0}), "sidewinder", "too-many-cells", "method"),
    ];
    for (roi, method, kind, field) in cases {
        let start = Instant::now();
        let v = problem(app.post("/v1/plans", &paper_platform(roi.clone(), method)).await, 422).await;
        let took = start.elapsed();
        assert_eq!(v["type"], format!("/problems/{kind}"), "{roi} {method}: {v}");
        assert_eq!(v["errors"][0]["field"], field, "{roi} {method}: {v}");
        assert!(took < Duration::from_secs(1), "{roi} {method} took {took:?}");
    }
    // An altitude past the bound, and a camera whose sizes would overflow.
    let mut req = plan_inline(circle());
    req["platform"]["altitude_m"] = json!(1e300);
    let v = problem(app.post("/v1/plans", &req).await, 422).await;
    assert_eq!(v["errors"][0]["field"], "platform.altitude_m");
    let mut req = plan_inline(circle());
    req["profile"]["camera"]["focal_length_mm"] = json!(1e308);
    let v = problem(app.post("/v1/plans", &req).await, 422).await;
    assert_eq!(v["errors"][0]["field"], "profile.camera.focal_length_mm");
}

/// `cfg` with the sidewinder's estimate limit lifted: its replanning on a
/// 25 km disk is the minutes of admitted work these tests cancel.
fn unlimited_sidewinder(mut cfg: ServiceConfig) -> ServiceConfig {
    cfg.limits.coverage.sidewinder_max_cells = usize::MAX;
    cfg
}

/// A plan that runs out of time answers 504 and its job stops: the
/// expensive lane (one slot) is free again right after, so a second
/// expensive request is served instead of queueing behind the abandoned one.
#[tokio::test]
async fn timed_out_work_is_cancelled_and_frees_its_lane() {
    let cfg = ServiceConfig { plan_deadline: Duration::from_millis(300), expensive_threads: 1, ..ServiceConfig::default() };
    let app = spawn_with(unlimited_sidewinder(cfg)).await;
    // The sidewinder on a 25 km disk (~4400 nadir tiles, under the cap)
    // rebuilds its tile grid after every stare: minutes of work.
    let big = json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 25000.0});
    for _ in 0..3 {
        let start = Instant::now();
        let v = problem(app.post("/v1/plans", &paper_platform(big.clone(), "sidewinder")).await, 504).await;
        assert_eq!(v["type"], "/problems/timeout");
        assert!(start.elapsed() < Duration::from_secs(2), "{:?}", start.elapsed());
    }
    // Had the three jobs kept running, this one would wait behind them in the
    // single expensive slot and time out too.
    let small = json!({"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0});
    let r = app.post("/v1/plans", &paper_platform(small, "flood_fill")).await;
    assert_eq!(r.status(), StatusCode::OK, "{}", r.text().await.unwrap());
}

/// `/healthz`, `/readyz` and `/metrics` answer while the in-flight limit
/// sheds everything else with 503.
#[tokio::test]
async fn operations_answer_under_overload() {
    let app = spawn_with(ServiceConfig { max_in_flight: 1, ..ServiceConfig::default() }).await;
    let slow = {
        let (client, url) = (app.client.clone(), app.url("/test/slow"));
        tokio::spawn(async move { client.get(url).send().await })
    };
    tokio::time::sleep(Duration::from_millis(200)).await;
    let v = problem(app.client.get(app.url("/v1/profiles")).send().await.unwrap(), 503).await;
    assert_eq!(v["type"], "/problems/overloaded");
    for p in ["/healthz", "/readyz", "/metrics"] {
        let r = app.client.get(app.url(p)).send().await.unwrap();
        assert_eq!(r.status(), StatusCode::OK, "{p}");
    }
    slow.abort();
}

/// A client that gives up leaves no in-flight request behind: the gauge
/// goes back to zero and the request is counted as abandoned.
#[tokio::test]
async fn abandoned_requests_are_accounted_for() {
    let app = spawn_app().await;
    let client = reqwest::Client::builder().timeout(Duration::from_millis(200)).build().unwrap();
    assert!(client.get(app.url("/test/slow")).send().await.is_err());
    tokio::time::sleep(Duration::from_millis(300)).await;
    let text = app.client.get(app.url("/metrics")).send().await.unwrap().text().await.unwrap();
    let value = |name: &str| -> f64 {
        text.lines().find(|l| l.starts_with(name)).and_then(|l| l.split_whitespace().last()).and_then(|v| v.parse().ok()).unwrap()
    };
    // The /metrics request itself is the one in flight.
    assert_eq!(value("stepstare_http_requests_in_flight"), 1.0, "{text}");
    assert_eq!(value("stepstare_http_requests_abandoned_total"), 1.0, "{text}");
}

#[tokio::test]
async fn if_match_uses_the_strong_comparison_and_reads_lists() {
    let app = spawn_app().await;
    let r = app.post("/v1/profiles", &profile("etags")).await;
    assert_eq!(r.status(), StatusCode::CREATED);
    let created: Value = r.json().await.unwrap();
    let url = app.url(&format!("/v1/profiles/{}", created["id"].as_str().unwrap()));
    let put = |tag: &'static str| app.client.put(&url).header("If-Match", tag).json(&profile("etags")).send();
    // RFC 9110 §13.1.1: a weak tag never matches in If-Match.
    let v = problem(put("W/\"1\"").await.unwrap(), 412).await;
    assert_eq!(v["type"], "/problems/stale-version");
    // A list matches when any of its tags does.
    let r = put("\"9\", \"1\"").await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    assert_eq!(r.headers()["etag"], "\"2\"");
    // A tag of another form is a valid tag that does not match.
    problem(put("\"abc\"").await.unwrap(), 412).await;
    // Not an entity tag at all.
    let v = problem(put("2").await.unwrap(), 400).await;
    assert_eq!(v["errors"][0]["field"], "If-Match");
    let del = app.client.delete(&url).header("If-Match", "W/\"2\"").send().await.unwrap();
    problem(del, 412).await;
    let del = app.client.delete(&url).header("If-Match", "\"1\", \"2\"").send().await.unwrap();
    assert_eq!(del.status(), StatusCode::NO_CONTENT);
}

#[tokio::test]
async fn accept_q_values_choose_the_answer_format() {
    let app = spawn_app().await;
    let req = json!({"profile": {"camera": camera()}, "platform": {"altitude_m": 5000.0, "position_wgs84": [7.75, 46.0]},
                     "roi": {"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0}});
    let ct = |accept: &'static str| {
        let r = app.client.post(app.url("/v1/plans")).header("Accept", accept).json(&req).send();
        async move {
            let r = r.await.unwrap();
            assert_eq!(r.status(), StatusCode::OK, "{accept}");
            r.headers()["content-type"].to_str().unwrap().to_string()
        }
    };
    assert_eq!(ct("application/geo+json;q=0, application/json").await, "application/json");
    assert_eq!(ct("application/json;q=0.5, application/geo+json").await, "application/geo+json");
    assert_eq!(ct("application/geo+json").await, "application/geo+json");
    assert_eq!(ct("*/*").await, "application/json");
    // The body's own `format` wins over Accept.
    let mut json_req = req.clone();
    json_req["format"] = json!("json");
    let r = app.client.post(app.url("/v1/plans")).header("Accept", "application/geo+json").json(&json_req).send().await.unwrap();
    assert_eq!(r.headers()["content-type"], "application/json");
}

#[tokio::test]
async fn seeds_are_int64() {
    let app = spawn_app().await;
    let mut req = plan_inline(circle());
    req["method"] = json!("pso");
    req["seed"] = json!(9223372036854775808u64);
    let v = problem(app.post("/v1/plans", &req).await, 422).await;
    assert_eq!(v["errors"][0]["field"], "seed");
    req["seed"] = json!(9223372036854775807u64);
    assert_eq!(app.post("/v1/plans", &req).await.status(), StatusCode::OK);
    req["seed"] = json!(-1);
    let v = problem(app.post("/v1/plans", &req).await, 422).await;
    assert_eq!(v["errors"][0]["field"], "seed");
}

#[tokio::test]
async fn a_profile_inline_and_by_id_together_is_refused() {
    let app = spawn_app().await;
    let mut req = plan_inline(circle());
    req["profile_id"] = json!("some-id");
    let v = problem(app.post("/v1/plans", &req).await, 422).await;
    assert_eq!(v["errors"][0]["field"], "profile_id");
}

#[test]
fn a_misspelt_log_format_is_refused() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_stepstare"))
        .args(["serve", "--listen", "127.0.0.1:0", "--database", "memory://", "--log-format", "jsn"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("jsn") && err.contains("json"), "{err}");
}

/// The health check resolves a name to all its addresses (`localhost` is
/// `::1` and `127.0.0.1`; the server listens on the second only) and reads
/// the whole answer.
#[test]
fn healthcheck_tries_every_resolved_address() {
    let (mut child, base) = crate::common::start_binary("memory://");
    let port = base.rsplit(':').next().unwrap().to_string();
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_stepstare"))
        .args(["healthcheck", "--url", &format!("http://localhost:{port}/healthz")])
        .status()
        .unwrap();
    let _ = child.kill();
    assert!(status.success());
}

/// SIGTERM ends the server within its drain deadline even while a planning
/// job that would run for seconds is in flight.
#[test]
fn sigterm_exits_within_the_drain_deadline_with_work_in_flight() {
    use std::io::{BufRead, BufReader};
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_stepstare"))
        .args(["serve", "--listen", "127.0.0.1:0", "--database", "memory://", "--drain-timeout-ms", "300"])
        .args(["--request-timeout-ms", "60000", "--sidewinder-max-cells", "100000"])
        .env("NO_COLOR", "1")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let addr = loop {
        let line = lines.next().unwrap().unwrap();
        if let Some(i) = line.find("http://127.0.0.1:") {
            break line[i..].split_whitespace().next().unwrap().to_string();
        }
    };
    std::thread::spawn(move || for _ in lines {});
    let body = paper_platform(json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 25000.0}), "sidewinder").to_string();
    let url = format!("{addr}/v1/plans");
    std::thread::spawn(move || {
        let rt = tokio::runtime::Runtime::new().unwrap();
        let _ = rt.block_on(reqwest::Client::new().post(url).header("content-type", "application/json").body(body).send());
    });
    std::thread::sleep(Duration::from_millis(500));
    let start = Instant::now();
    crate::common::sigterm(child.id());
    let code = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(start.elapsed() < Duration::from_secs(5), "still running 5 s after SIGTERM");
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(code.success(), "{code:?}");
    assert!(start.elapsed() < Duration::from_secs(2), "{:?}", start.elapsed());
}

/// A URL without a port means port 80 (the old probe could not resolve
/// `127.0.0.1` without one). Binding port 80 needs root: CI runs as root
/// and includes the ignored tests.
#[test]
#[ignore = "needs root (binds 127.0.0.1:80)"]
fn healthcheck_defaults_to_port_80() {
    let rt = tokio::runtime::Runtime::new().unwrap();
    let listener =
        rt.block_on(tokio::net::TcpListener::bind("127.0.0.1:80")).expect("port 80 must be free and bindable (root) for this test");
    let store: std::sync::Arc<dyn stepstare::store::ProfileStore> = std::sync::Arc::new(stepstare::store::MemoryStore::default());
    let app = stepstare::api::http::app(stepstare::api::http::AppState::new(store, ServiceConfig::default()));
    rt.spawn(async move { axum::serve(listener, app).await });
    let probe =
        |url: &str| std::process::Command::new(env!("CARGO_BIN_EXE_stepstare")).args(["healthcheck", "--url", url]).output().unwrap();
    let ok = probe("http://127.0.0.1/healthz");
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let missing = probe("http://127.0.0.1/nope");
    assert!(!missing.status.success());
    assert!(String::from_utf8_lossy(&missing.stderr).contains("404"), "{}", String::from_utf8_lossy(&missing.stderr));
}

/// A client that disconnects cancels its planning job: the one expensive
/// slot is free again at once, with the request deadline still far off.
#[tokio::test]
async fn a_disconnected_client_cancels_its_job() {
    let app = spawn_with(unlimited_sidewinder(ServiceConfig { expensive_threads: 1, ..ServiceConfig::default() })).await;
    let big = paper_platform(json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 25000.0}), "sidewinder");
    let impatient = reqwest::Client::builder().timeout(Duration::from_millis(300)).build().unwrap();
    assert!(impatient.post(app.url("/v1/plans")).json(&big).send().await.is_err(), "the client gave up");
    // Without the cancel, this would queue behind minutes of sidewinder work
    // and answer 504 after the 4.5 s plan deadline.
    let start = Instant::now();
    let small = paper_platform(json!({"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0}), "sidewinder");
    let r = app.post("/v1/plans", &small).await;
    assert_eq!(r.status(), StatusCode::OK);
    assert!(start.elapsed() < Duration::from_secs(2), "{:?}", start.elapsed());
}

/// `--tour-kicks` reaches the planner: on a region beyond the exact tour's
/// range where the kicks shorten the tour, a server started with
/// `--tour-kicks 0` answers the library's unkicked tour, the default
/// server the kicked one.
#[tokio::test]
async fn tour_kicks_flag_reaches_the_planner() {
    use stepstare::budget::Budget;
    use stepstare::coverage::{Method, PlanOptions, plan};
    use stepstare::path::{Chebyshev, PathKind, TourOptions, solve};
    let kicked_and_not = |cells: &[stepstare::coverage::Cell]| {
        let len = |kicks| solve(PathKind::Tour, cells, &Chebyshev, &TourOptions { kicks, ..TourOptions::default() }, &Budget::unlimited());
        (len(TourOptions::default().kicks).unwrap().unwrap().length, len(0).unwrap().unwrap().length)
    };
    let (roi, kicked, unkicked) = stepstare::dataset::regions::generate(20261215, 30)
        .into_iter()
        .find_map(|(_, roi)| {
            let scene = stepstare::dataset::table1_scene(&roi).ok()?;
            let cov = plan(Method::Ahg, &scene, &PlanOptions::default()).ok()?;
            let (k, u) = kicked_and_not(&cov.cells);
            (cov.cells.len() > 16 && cov.cells.len() <= 30 && u > k * (1.0 + 1e-9)).then_some((roi, k, u))
        })
        .expect("a region whose tour the kicks shorten");
    let body = json!({
        "profile": {"camera": camera(), "resolution_threshold_m": 2.0},
        "platform": {"altitude_m": 5000.0, "heading_deg": 20.0},
        "roi": serde_json::to_value(stepstare::api::dto::RoiDto::from_domain(&roi)).unwrap(), "path": "tour"
    });
    let client = reqwest::Client::new();
    for (flags, want) in [(&[][..], kicked), (&["--tour-kicks", "0"][..], unkicked)] {
        let (mut child, base) = crate::common::start_binary_with("memory://", flags);
        let answer: Value = client.post(format!("{base}/v1/plans")).json(&body).send().await.unwrap().json().await.unwrap();
        let _ = child.kill();
        let _ = child.wait();
        let got = answer["path"]["length_deg"].as_f64().unwrap_or_else(|| panic!("{answer}")).to_radians();
        assert!((got - want).abs() <= 1e-9 * want, "{flags:?}: {got} rad, want {want} rad");
    }
}
