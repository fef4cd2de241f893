//! The scan schedule of a profile with gimbal rates (docs/geometry.md, "Time"),
//! checked from outside: every `time_s`, `scan_time_s` and `revisit_s` of an
//! answer recomputed independently from its angles and order, and
//! `path_cost: time` refused without rates.

use crate::common::{camera, problem, spawn_app};
use reqwest::StatusCode;
use serde_json::{Value, json};

/// Rest-to-rest time of a move of `d` degrees (docs/geometry.md, "Time").
fn axis(d: f64, w: f64, a: Option<f64>) -> f64 {
    match a {
        None => d / w,
        Some(a) if d <= w * w / a => 2.0 * (d / a).sqrt(),
        Some(a) => d / w + w / a,
    }
}

fn request(gimbal: Value, exposure: f64, path: &str, cost: &str) -> Value {
    let mut cam = camera();
    cam["exposure_s"] = json!(exposure);
    json!({"profile": {"camera": cam, "gimbal": gimbal}, "platform": {"altitude_m": 5000.0, "heading_deg": 20.0},
           "roi": {"type": "polygon", "vertices_m": [[-1500.0, -1000.0], [2500.0, -800.0], [2000.0, 1800.0], [-1200.0, 1500.0]]},
           "path": path, "path_cost": cost})
}

#[tokio::test]
async fn answers_carry_a_schedule_that_recomputes_from_their_angles() {
    let app = spawn_app().await;
    let cases = [
        (json!({"max_rate_deg_s": [60.0, 40.0], "max_accel_deg_s2": [200.0, 120.0], "settle_s": 0.05}), 0.01, "tour", "time"),
        (json!({"max_rate_deg_s": [30.0, 30.0], "settle_s": 0.0}), 0.02, "tour", "angle"),
        (json!({"max_rate_deg_s": [90.0, 45.0], "max_accel_deg_s2": [600.0, 80.0]}), 0.0, "boustrophedon", "time"),
        (json!({"max_rate_deg_s": [20.0, 20.0]}), 0.05, "none", "angle"),
    ];
    for (gimbal, exposure, path, cost) in cases {
        let r = app.post("/v1/plans", &request(gimbal.clone(), exposure, path, cost)).await;
        assert_eq!(r.status(), StatusCode::OK);
        let v: Value = r.json().await.unwrap();
        let cells = v["cells"].as_array().unwrap();
        let n = cells.len();
        let order: Vec<usize> =
            v["path"]["order"].as_array().map_or_else(|| (0..n).collect(), |o| o.iter().map(|i| i.as_u64().unwrap() as usize).collect());
        let rate = |k: usize| gimbal["max_rate_deg_s"][k].as_f64().unwrap();
        let accel = |k: usize| gimbal["max_accel_deg_s2"][k].as_f64();
        let settle = gimbal["settle_s"].as_f64().unwrap_or(0.0);
        let angle = |i: usize, key: &str| cells[i][key].as_f64().unwrap();
        let step = |i: usize, j: usize| {
            let dp = (angle(i, "pitch_deg") - angle(j, "pitch_deg")).abs();
            let dr = (angle(i, "roll_deg") - angle(j, "roll_deg")).abs();
            axis(dp, rate(0), accel(0)).max(axis(dr, rate(1), accel(1)))
        };
        let mut start = 0.0;
        let mut steps = 0.0;
        for (k, &i) in order.iter().enumerate() {
            if k > 0 {
                let s = step(order[k - 1], i);
                steps += s;
                start += exposure + s + settle;
            }
            let t = cells[i]["time_s"].as_f64().unwrap();
            assert!((t - (start + exposure / 2.0)).abs() < 1e-9, "{path}/{cost} cell {i}: {t} vs {}", start + exposure / 2.0);
            assert_eq!(cells[i]["platform_m"], json!([0.0, 0.0]));
        }
        let scan = start + exposure;
        assert!((v["metrics"]["scan_time_s"].as_f64().unwrap() - scan).abs() < 1e-9);
        let closed = path == "tour";
        if closed {
            let back = step(order[n - 1], order[0]);
            steps += back;
            assert!((v["metrics"]["revisit_s"].as_f64().unwrap() - (scan + back + settle)).abs() < 1e-9);
        } else {
            assert!(v["metrics"].get("revisit_s").is_none());
        }
        if path != "none" {
            assert_eq!(v["path"]["cost"], cost);
            assert!((v["path"]["length_s"].as_f64().unwrap() - steps).abs() < 1e-9, "{path}/{cost}");
            assert_eq!(v["path"].get("lower_bound_s").is_some(), closed && cost == "time");
            assert_eq!(v["path"].get("lower_bound_deg").is_some(), closed && cost == "angle");
        }
    }
}

#[tokio::test]
async fn a_time_optimal_tour_is_no_slower_than_the_angle_optimal_one() {
    let app = spawn_app().await;
    let gimbal = json!({"max_rate_deg_s": [80.0, 20.0], "max_accel_deg_s2": [400.0, 60.0], "settle_s": 0.02});
    // A 12-cell circle: both tours are exact.
    let circle = |cost: &str| {
        let mut r = request(gimbal.clone(), 0.01, "tour", cost);
        r["roi"] = json!({"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0});
        r
    };
    let by_time: Value = app.post("/v1/plans", &circle("time")).await.json().await.unwrap();
    let by_angle: Value = app.post("/v1/plans", &circle("angle")).await.json().await.unwrap();
    assert_eq!(by_angle["path"]["optimal"], true);
    assert_eq!(by_time["path"]["optimal"], true);
    let (t, a) = (by_time["metrics"]["revisit_s"].as_f64().unwrap(), by_angle["metrics"]["revisit_s"].as_f64().unwrap());
    assert!(t <= a + 1e-12, "time-optimal {t} s vs angle-optimal {a} s");
    let (dt, da) = (by_time["path"]["length_deg"].as_f64().unwrap(), by_angle["path"]["length_deg"].as_f64().unwrap());
    assert!(da <= dt + 1e-12, "angle-optimal {da}° vs time-optimal {dt}°");
}

#[tokio::test]
async fn timing_mistakes_are_named() {
    let app = spawn_app().await;
    let v = problem(app.post("/v1/plans", &request(json!({}), 0.0, "tour", "time")).await, 422).await;
    assert_eq!(v["errors"][0]["field"], "path_cost");
    let v = problem(app.post("/v1/plans", &request(json!({"max_rate_deg_s": [0.0, 10.0]}), 0.0, "tour", "angle")).await, 422).await;
    assert_eq!(v["errors"][0]["field"], "profile.gimbal.max_rate_deg_s");
    let v = problem(app.post("/v1/plans", &request(json!({"max_accel_deg_s2": [10.0, 10.0]}), 0.0, "tour", "angle")).await, 422).await;
    assert_eq!(v["errors"][0]["field"], "profile.gimbal.max_accel_deg_s2");
    let v = problem(app.post("/v1/plans", &request(json!({"max_rate_deg_s": [10.0, 10.0]}), -1.0, "tour", "angle")).await, 422).await;
    assert_eq!(v["errors"][0]["field"], "profile.camera.exposure_s");
    let v = problem(
        app.post("/v1/plans", &request(json!({"max_rate_deg_s": [10.0, 10.0], "settle_s": -0.1}), 0.0, "tour", "angle")).await,
        422,
    )
    .await;
    assert_eq!(v["errors"][0]["field"], "profile.gimbal.settle_s");
    // A stored profile is checked the same way.
    let bad = json!({"name": "slow", "camera": camera(), "gimbal": {"max_rate_deg_s": [-5.0, 5.0]}});
    let v = problem(app.post("/v1/profiles", &bad).await, 422).await;
    assert_eq!(v["errors"][0]["field"], "gimbal.max_rate_deg_s");
    // Without rates the answer has no schedule at all.
    let r: Value = app.post("/v1/plans", &request(json!({}), 0.0, "tour", "angle")).await.json().await.unwrap();
    assert!(r["cells"][0].get("time_s").is_none() && r["metrics"].get("scan_time_s").is_none() && r["path"].get("length_s").is_none());
}
