//! Two server processes on one PostgreSQL database: a profile made through
//! one is read, updated and deleted through the other; concurrent updates
//! with the same If-Match give one success and one 412; a database outage
//! answers 503 quickly and is survived without restarting the servers.
//!
//! Needs `STEPSTARE_TEST_POSTGRES` (admin URL), `STEPSTARE_TEST_PGDATA` and
//! `STEPSTARE_TEST_PG_CTL`, as exported by `.ci/postgres.sh` (`pg_up`).

use reqwest::{Client, StatusCode};
use serde_json::{Value, json};
use std::time::{Duration, Instant};

fn profile(name: &str) -> Value {
    json!({"name": name, "camera": crate::common::camera()})
}

fn pg_ctl(args: &[&str]) {
    let ctl = std::env::var("STEPSTARE_TEST_PG_CTL").expect("STEPSTARE_TEST_PG_CTL");
    let data = std::env::var("STEPSTARE_TEST_PGDATA").expect("STEPSTARE_TEST_PGDATA");
    let root = std::process::Command::new("id").arg("-u").output().unwrap().stdout == b"0\n";
    let mut cmd = if root {
        let mut c = std::process::Command::new("runuser");
        c.args(["-u", "postgres", "--", &ctl]);
        c
    } else {
        std::process::Command::new(&ctl)
    };
    let ok = cmd.args(["-D", &data, "-w"]).args(args).stdout(std::process::Stdio::null()).status().unwrap();
    assert!(ok.success(), "pg_ctl {args:?} failed");
}

#[tokio::test]
#[ignore = "needs PostgreSQL: STEPSTARE_TEST_POSTGRES from .ci/postgres.sh (pg_up)"]
async fn two_replicas_share_one_registry() {
    let db =
        stepstare::store::test_database("replicas").expect("STEPSTARE_TEST_POSTGRES is unset: run `source .ci/postgres.sh; pg_up` first");
    let (mut a_proc, a) = crate::common::start_binary(&db);
    let (mut b_proc, b) = crate::common::start_binary(&db);
    let c = Client::new();

    // Made through A, read, updated and deleted through B.
    let r = c.post(format!("{a}/v1/profiles")).json(&profile("shared")).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let id = r.json::<Value>().await.unwrap()["id"].as_str().unwrap().to_string();
    let r = c.get(format!("{b}/v1/profiles/{id}")).send().await.unwrap();
    assert_eq!((r.status(), r.headers()["etag"].to_str().unwrap()), (StatusCode::OK, "\"1\""));
    let r = c.put(format!("{b}/v1/profiles/{id}")).header("if-match", "\"1\"").json(&profile("shared-2")).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let seen: Value = c.get(format!("{a}/v1/profiles/{id}")).send().await.unwrap().json().await.unwrap();
    assert_eq!(seen["name"], "shared-2");
    // The duplicate-name rule holds across replicas.
    assert_eq!(c.post(format!("{b}/v1/profiles")).json(&profile("shared-2")).send().await.unwrap().status(), StatusCode::CONFLICT);

    // Two concurrent updates naming the same version: one wins, one gets 412.
    for round in 0..5 {
        let version = format!("\"{}\"", 2 + round);
        let ua = c.put(format!("{a}/v1/profiles/{id}")).header("if-match", &version).json(&profile(&format!("a{round}"))).send();
        let ub = c.put(format!("{b}/v1/profiles/{id}")).header("if-match", &version).json(&profile(&format!("b{round}"))).send();
        let (ra, rb) = tokio::join!(ua, ub);
        let mut codes = [ra.unwrap().status().as_u16(), rb.unwrap().status().as_u16()];
        codes.sort_unstable();
        assert_eq!(codes, [200, 412], "round {round}");
    }
    let r = c.delete(format!("{b}/v1/profiles/{id}")).header("if-match", "\"7\"").send().await.unwrap();
    assert_eq!(r.status(), StatusCode::NO_CONTENT);
    assert_eq!(c.get(format!("{a}/v1/profiles/{id}")).send().await.unwrap().status(), StatusCode::NOT_FOUND);

    // Outage: the database stops; store-backed requests answer 503 fast.
    let keep = c.post(format!("{a}/v1/profiles")).json(&profile("kept")).send().await.unwrap().json::<Value>().await.unwrap();
    let keep_id = keep["id"].as_str().unwrap().to_string();
    pg_ctl(&["-m", "immediate", "stop"]);
    for base in [&a, &b] {
        let t = Instant::now();
        let r = c.get(format!("{base}/v1/profiles/{keep_id}")).send().await.unwrap();
        assert_eq!(r.status(), StatusCode::SERVICE_UNAVAILABLE);
        assert_eq!(r.headers()["content-type"], "application/problem+json");
        assert!(t.elapsed() < Duration::from_millis(4500), "took {:?}", t.elapsed());
        assert_eq!(c.get(format!("{base}/readyz")).send().await.unwrap().status(), StatusCode::SERVICE_UNAVAILABLE);
        assert_eq!(
            c.post(format!("{base}/v1/profiles")).json(&profile("during")).send().await.unwrap().status(),
            StatusCode::SERVICE_UNAVAILABLE
        );
        let plan = json!({"profile": profile("inline"), "platform": {"altitude_m": 5000}, "roi": {"type": "circle", "center_m": [0, 0], "radius_m": 500}});
        assert_eq!(c.post(format!("{base}/v1/plans")).json(&plan).send().await.unwrap().status(), StatusCode::OK, "planning is stateless");
        assert_eq!(c.get(format!("{base}/healthz")).send().await.unwrap().status(), StatusCode::OK);
    }
    let metrics = c.get(format!("{a}/metrics")).send().await.unwrap().text().await.unwrap();
    let errors: f64 = metrics.lines().find_map(|l| l.strip_prefix("stepstare_store_errors_total ")).unwrap().parse().unwrap();
    assert!(errors >= 3.0, "store errors counted: {errors}");

    // The database returns; both servers recover by themselves.
    pg_ctl(&["start", "-l", &format!("{}/server.log", std::env::var("STEPSTARE_TEST_PGDATA").unwrap())]);
    for base in [&a, &b] {
        let deadline = Instant::now() + Duration::from_secs(15);
        loop {
            if c.get(format!("{base}/readyz")).send().await.unwrap().status() == StatusCode::OK {
                break;
            }
            assert!(Instant::now() < deadline, "{base} did not recover");
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
        let r = c.get(format!("{base}/v1/profiles/{keep_id}")).send().await.unwrap();
        assert_eq!(r.status(), StatusCode::OK);
    }
    a_proc.kill().unwrap();
    b_proc.kill().unwrap();
    a_proc.wait().unwrap();
    b_proc.wait().unwrap();
}
