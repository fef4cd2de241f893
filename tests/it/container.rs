//! The container image for real: docker/Dockerfile built with podman and
//! run the way the README says — health check, a profile and a plan over
//! HTTP, the profile still there in a new container on the same volume, the
//! service as uid 10001 on a read-only root, SIGTERM ending it cleanly
//! within the drain deadline, and the image's size.
//!
//! Needs podman (as root, with a runtime this machine's cgroups accept:
//! `.ci/run` configures runc) and, where no image registry answers,
//! debootstrap for docker/local-images.sh.

use serde_json::{Value, json};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const IMAGE: &str = "localhost/stepstare:container-test";
/// Below the server's default (10 s), so that a stop that took the default
/// would show.
const DRAIN_MS: u64 = 4000;

fn root() -> &'static str {
    env!("CARGO_MANIFEST_DIR")
}

pub fn podman(args: &[&str]) -> Output {
    Command::new("podman").args(args).current_dir(root()).output().unwrap_or_else(|e| panic!("podman {args:?}: {e}"))
}

/// Runs podman, panics with its error output unless it succeeds; returns
/// standard output, trimmed.
pub fn podman_ok(args: &[&str]) -> String {
    let out = podman(args);
    assert!(out.status.success(), "podman {args:?}: {}\n{}", out.status, String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap().trim().to_string()
}

/// Removes the test's containers and volume however the test ends.
struct Cleanup {
    containers: Vec<String>,
    volume: String,
}

impl Drop for Cleanup {
    fn drop(&mut self) {
        for c in &self.containers {
            let _ = podman(&["rm", "-f", "-t", "0", c]);
        }
        let _ = podman(&["volume", "rm", "-f", &self.volume]);
    }
}

/// Starts the image on `volume` with a read-only root filesystem and the
/// port published on a free loopback port; returns the base URL.
fn start(name: &str, volume: &str) -> String {
    podman_ok(&[
        "run",
        "-d",
        "--name",
        name,
        "--read-only",
        "-v",
        &format!("{volume}:/data"),
        "-p",
        "127.0.0.1::8080",
        "-e",
        &format!("STEPSTARE_DRAIN_TIMEOUT_MS={DRAIN_MS}"),
        IMAGE,
    ]);
    let port = podman_ok(&["port", name, "8080/tcp"]);
    format!("http://{}", port.lines().next().unwrap())
}

/// Runs the image's HEALTHCHECK (podman runs no timer without systemd)
/// until it passes, then reads the state podman recorded.
fn wait_healthy(name: &str) {
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        if podman(&["healthcheck", "run", name]).status.success() {
            break;
        }
        assert!(Instant::now() < deadline, "{name} not healthy within 30 s:\n{}", podman_ok(&["logs", name]));
        std::thread::sleep(Duration::from_millis(250));
    }
    assert_eq!(podman_ok(&["inspect", "--format", "{{.State.Health.Status}}", name]), "healthy");
}

/// docker/local-images.sh, one call at a time (the tests that need it run
/// in parallel); with `postgres`, the PostgreSQL image too.
pub fn local_images(postgres: bool) {
    static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let script = format!("{}/docker/local-images.sh", root());
    let status = Command::new(script).args(if postgres { &["podman", "postgres"][..] } else { &["podman"][..] }).status().unwrap();
    assert!(status.success(), "docker/local-images.sh failed");
}

/// The service's image, built from docker/Dockerfile once per test run
/// (this test and the Kubernetes one share it); its name.
pub fn image() -> &'static str {
    static BUILT: std::sync::Mutex<bool> = std::sync::Mutex::new(false);
    let mut built = BUILT.lock().unwrap_or_else(|e| e.into_inner());
    if !*built {
        local_images(false);
        let started = Instant::now();
        podman_ok(&["build", "--network", "host", "--format", "docker", "-f", "docker/Dockerfile", "-t", IMAGE, "."]);
        eprintln!("image built in {:.0} s", started.elapsed().as_secs_f64());
        *built = true;
    }
    IMAGE
}

fn profile_body() -> Value {
    json!({"name": "container-lwir",
           "camera": crate::common::camera(),
           "gimbal": {"pitch_limits_deg": [-80.0, 80.0], "roll_limits_deg": [-80.0, 80.0]}})
}

#[test]
#[ignore = "needs podman (root, runc) and debootstrap or registry access: .ci/run installs them"]
fn image_builds_runs_keeps_data_and_stops_cleanly() {
    let tag = std::process::id();
    let volume = format!("stepstare-test-{tag}");
    let (first, second) = (format!("stepstare-test-{tag}-a"), format!("stepstare-test-{tag}-b"));
    let mut cleanup = Cleanup { containers: vec![first.clone(), second.clone()], volume: volume.clone() };

    image();

    let size: u64 = podman_ok(&["image", "inspect", "--format", "{{.Size}}", IMAGE]).parse().unwrap();
    eprintln!("runtime image: {:.1} MB", size as f64 / 1e6);
    assert!(size < 150_000_000, "runtime image is {size} bytes");
    let health = podman_ok(&["image", "inspect", "--format", "{{json .HealthCheck}}", IMAGE]);
    assert!(health.contains("healthcheck") && health.contains("/healthz"), "HEALTHCHECK kept: {health}");

    podman_ok(&["volume", "create", &volume]);
    let rt = tokio::runtime::Runtime::new().unwrap();
    let client = reqwest::Client::new();

    // First container: healthy, non-root, read-only root, a profile and a plan.
    let base = start(&first, &volume);
    wait_healthy(&first);
    let status = podman_ok(&["exec", &first, "cat", "/proc/1/status"]);
    let uid = status.lines().find(|l| l.starts_with("Uid:")).unwrap();
    assert!(uid.split_whitespace().skip(1).all(|u| u == "10001"), "process 1 runs as {uid}");
    let write = podman(&["exec", &first, "touch", "/usr/local/bin/written"]);
    assert!(!write.status.success(), "the root filesystem is writable");
    assert!(String::from_utf8_lossy(&write.stderr).contains("Read-only file system"));
    let (id, plan) = rt.block_on(async {
        let r = client.post(format!("{base}/v1/profiles")).json(&profile_body()).send().await.unwrap();
        assert_eq!(r.status(), 201);
        let created: Value = r.json().await.unwrap();
        let id = created["id"].as_str().unwrap().to_string();
        let body = json!({"profile_id": id, "platform": {"altitude_m": 5000.0},
                          "roi": {"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0}, "path": "tour"});
        let r = client.post(format!("{base}/v1/plans")).json(&body).send().await.unwrap();
        assert_eq!(r.status(), 200);
        (created, r.json::<Value>().await.unwrap())
    });
    assert!(!plan["cells"].as_array().unwrap().is_empty());
    assert!(plan["metrics"]["coverage_rate"].as_f64().unwrap() >= 1.0 - 1e-9, "{}", plan["metrics"]);
    assert_eq!(plan["path"]["order"].as_array().unwrap().len(), plan["cells"].as_array().unwrap().len());

    // SIGTERM: a clean exit (0) well inside podman's own grace period.
    let stopping = Instant::now();
    podman_ok(&["stop", "-t", "30", &first]);
    let stopped_in = stopping.elapsed();
    eprintln!("stopped in {:.2} s (drain deadline {DRAIN_MS} ms)", stopped_in.as_secs_f64());
    assert!(stopped_in < Duration::from_millis(DRAIN_MS + 2000), "stop took {stopped_in:?}");
    assert_eq!(podman_ok(&["inspect", "--format", "{{.State.ExitCode}}", &first]), "0");
    let logs = podman(&["logs", &first]);
    let logs = String::from_utf8_lossy(&logs.stderr).into_owned() + &String::from_utf8_lossy(&logs.stdout);
    assert!(logs.contains("shutdown signal received") && logs.contains("\"stopped\""), "{logs}");
    podman_ok(&["rm", &first]);
    cleanup.containers.retain(|c| c != &first);

    // A new container on the same volume reads the profile back.
    let base = start(&second, &volume);
    wait_healthy(&second);
    let again: Value = rt.block_on(async {
        let r = client.get(format!("{base}/v1/profiles/{}", id["id"].as_str().unwrap())).send().await.unwrap();
        assert_eq!(r.status(), 200);
        r.json().await.unwrap()
    });
    assert_eq!(again, id, "the profile survives on the volume");
    podman_ok(&["stop", "-t", "30", &second]);
    assert_eq!(podman_ok(&["inspect", "--format", "{{.State.ExitCode}}", &second]), "0");
}
