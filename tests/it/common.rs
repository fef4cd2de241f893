//! Helpers shared by the integration tests that run the real binary.
#![allow(dead_code)]

use reqwest::{Client, Response};
use serde_json::{Value, json};
use std::sync::Arc;
use std::time::Duration;
use stepstare::api::http::{AppState, ServiceConfig, app_with, serve};
use stepstare::store::{MemoryStore, ProfileStore};

/// A server of the library on 127.0.0.1:0 and a client for it.
pub struct TestApp {
    pub base: String,
    pub client: Client,
    _shutdown: tokio::sync::oneshot::Sender<()>,
}

/// A server with `cfg` and the test routes `/test/panic` and `/test/slow`.
pub async fn spawn_with(cfg: ServiceConfig) -> TestApp {
    let store: Arc<dyn ProfileStore> = Arc::new(MemoryStore::default());
    let extra = axum::Router::new().route("/test/panic", axum::routing::get(|| async { panic!("deliberate") as &'static str })).route(
        "/test/slow",
        axum::routing::get(|| async {
            tokio::time::sleep(Duration::from_secs(3)).await;
            "late"
        }),
    );
    let connections = cfg.connections;
    let app = app_with(AppState::new(store, cfg), extra);
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let base = format!("http://{}", listener.local_addr().unwrap());
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    tokio::spawn(serve(
        listener,
        app,
        connections,
        async move {
            let _ = rx.await;
        },
        Duration::from_secs(1),
    ));
    TestApp { base, client: Client::new(), _shutdown: tx }
}

/// A server with the default configuration.
pub async fn spawn_app() -> TestApp {
    spawn_with(ServiceConfig::default()).await
}

pub fn camera() -> Value {
    json!({"focal_length_mm": 50.0, "pixel_size_um": 12.0, "pixels_x": 640, "pixels_y": 480})
}

pub fn profile(name: &str) -> Value {
    json!({"name": name, "camera": camera(), "gimbal": {"pitch_limits_deg": [-80.0, 80.0], "roll_limits_deg": [-80.0, 80.0]}, "resolution_threshold_m": 2.0})
}

pub fn plan_inline(roi: Value) -> Value {
    json!({"profile": {"camera": camera()}, "platform": {"altitude_m": 5000.0, "heading_deg": 20.0}, "roi": roi, "path": "tour"})
}

pub fn circle() -> Value {
    json!({"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0})
}

pub async fn problem(r: Response, status: u16) -> Value {
    assert_eq!(r.status().as_u16(), status, "status");
    let ct = r.headers().get("content-type").map(|v| v.to_str().unwrap().to_string()).unwrap_or_default();
    assert_eq!(ct, "application/problem+json");
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["status"], status);
    for k in ["type", "title", "detail"] {
        assert!(v[k].is_string(), "problem lacks {k}: {v}");
    }
    v
}

impl TestApp {
    pub fn url(&self, p: &str) -> String {
        format!("{}{p}", self.base)
    }
    pub async fn post(&self, p: &str, body: &Value) -> Response {
        self.client.post(self.url(p)).json(body).send().await.unwrap()
    }
}

/// Start the real binary, read the address it reports.
pub fn start_binary(db: &str) -> (std::process::Child, String) {
    start_binary_with(db, &[])
}

/// [`start_binary`] with more `serve` flags.
pub fn start_binary_with(db: &str, flags: &[&str]) -> (std::process::Child, String) {
    start_binary_env(db, flags, &[])
}

/// [`start_binary_with`] with more environment variables (`--listen`,
/// `--database` and the flags win over them; the logs are text).
pub fn start_binary_env(db: &str, flags: &[&str], env: &[(String, String)]) -> (std::process::Child, String) {
    use std::io::{BufRead, BufReader};
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_stepstare"))
        .args(["serve", "--listen", "127.0.0.1:0", "--database", db])
        .args(flags)
        .envs(env.iter().map(|(k, v)| (k, v)))
        .env("STEPSTARE_LOG_FORMAT", "text")
        .env("NO_COLOR", "1")
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let addr = loop {
        let line = lines.next().expect("the server reports its address").unwrap();
        if let Some(i) = line.find("http://127.0.0.1:") {
            let rest = &line[i + 7..];
            break rest.split(|c: char| c.is_whitespace()).next().unwrap().to_string();
        }
    };
    // Keep draining stderr so the server never blocks on a full pipe.
    std::thread::spawn(move || for _ in lines {});
    (child, format!("http://{addr}"))
}

/// Wait until `{base}/readyz` answers 200, at most `within`.
pub async fn wait_ready(client: &Client, base: &str, within: Duration) {
    let deadline = std::time::Instant::now() + within;
    while !client.get(format!("{base}/readyz")).send().await.is_ok_and(|r| r.status() == 200) {
        assert!(std::time::Instant::now() < deadline, "{base} not ready within {within:?}");
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

/// Send SIGTERM to `pid`.
pub fn sigterm(pid: u32) {
    let ok = std::process::Command::new("kill").args(["-TERM", &pid.to_string()]).status().unwrap();
    assert!(ok.success());
}

/// Plan a request body (profile inline) as the CLI does: the plan and how
/// to answer it, or the problem.
pub fn plan_body(body: &Value) -> Result<(stepstare::planner::Planned, stepstare::api::Output), stepstare::api::ApiError> {
    use stepstare::api::{PlanRequest, ProfileSource, parse_value, profile_source};
    let req: PlanRequest = parse_value(body.clone())?;
    let ProfileSource::Inline(profile) = profile_source(&req)? else { panic!("the tests plan inline profiles") };
    stepstare::api::plan(&req, profile, None, &Default::default(), &stepstare::budget::Budget::unlimited())
}

/// Run a GDAL tool, failing the test with its message when it fails.
pub fn gdal(tool: &str, args: &[&str]) {
    let out = std::process::Command::new(tool).args(args).output().unwrap_or_else(|e| panic!("{tool}: {e} (apt-get install gdal-bin)"));
    assert!(out.status.success(), "{tool} {args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

/// `POST {base}/v1/terrains` with the GeoTIFF at `tif`.
pub async fn post_terrain(client: &Client, base: &str, tif: &std::path::Path) -> Response {
    client.post(format!("{base}/v1/terrains")).header("content-type", "image/tiff").body(std::fs::read(tif).unwrap()).send().await.unwrap()
}
