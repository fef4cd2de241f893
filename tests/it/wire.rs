//! What a client sees of an answer on the wire: bodies end with a newline,
//! times carry no float noise, a moving plan times its path, unknown fields
//! are named wherever they sit, and a GeoJSON Feature is taken for its
//! geometry.

use crate::common::{camera, circle, plan_inline, problem, spawn_app};
use serde_json::{Value, json};

/// Every body a plan can be answered with, a problem's too, ends with one
/// newline.
#[tokio::test]
async fn answers_end_with_a_newline() {
    let app = spawn_app().await;
    let mut geodetic = plan_inline(circle());
    geodetic["platform"]["position_wgs84"] = json!([7.75, 46.0]);
    for (path, body) in [
        ("/v1/plans", plan_inline(circle())),
        ("/v1/plans", with(&geodetic, "format", json!("geojson"))),
        ("/v1/plans/svg", plan_inline(circle())),
        ("/v1/plans/batch", json!({"requests": [plan_inline(circle())]})),
    ] {
        let r = app.post(path, &body).await;
        assert_eq!(r.status(), 200, "{path}");
        let text = r.text().await.unwrap();
        assert!(text.ends_with('\n') && !text.ends_with("\n\n"), "{path}: {:?}", &text[text.len().saturating_sub(20)..]);
    }
    let mut bad = plan_inline(circle());
    bad["roi"]["radius_m"] = json!(-1.0);
    let text = app.post("/v1/plans", &bad).await.text().await.unwrap();
    assert!(text.starts_with('{') && text.ends_with("}\n"), "a problem: {text}");
    let mut qgc = with(&geodetic, "format", json!("qgc_plan"));
    qgc["profile"]["gimbal"] = json!({"max_rate_deg_s": [60.0, 60.0]});
    let text = app.post("/v1/plans", &qgc).await.text().await.unwrap();
    assert!(text.ends_with("}\n"), "{text}");
}

fn with(v: &Value, key: &str, value: Value) -> Value {
    let mut v = v.clone();
    v[key] = value;
    v
}

/// Times are whole nanoseconds written as microseconds: at most three
/// decimals, and the total is the stages' sum and the few nanoseconds
/// between them.
#[tokio::test]
async fn times_carry_no_float_noise() {
    let app = spawn_app().await;
    for _ in 0..20 {
        let text = app.post("/v1/plans", &plan_inline(circle())).await.text().await.unwrap();
        let v: Value = serde_json::from_str(&text).unwrap();
        let m = &v["metrics"];
        for key in ["coverage_time_us", "path_time_us", "coverage_rate_time_us", "total_time_us"] {
            let raw = text.split(&format!("\"{key}\":")).nth(1).unwrap().split([',', '}']).next().unwrap();
            let decimals = raw.split('.').nth(1).map_or(0, str::len);
            assert!(decimals <= 3, "{key} = {raw}");
        }
        let ns = |k: &str| (m[k].as_f64().unwrap() * 1e3).round() as u64;
        let stages = ns("coverage_time_us") + ns("path_time_us") + ns("coverage_rate_time_us");
        assert!(stages <= ns("total_time_us") && ns("total_time_us") - stages < 20_000, "{m}");
    }
}

/// A moving plan's path is solved inside its planning loop, and its time is
/// reported as the path's, not folded into the coverage's.
#[tokio::test]
async fn a_moving_plan_times_its_path() {
    let app = spawn_app().await;
    let mut req = plan_inline(circle());
    req["profile"]["gimbal"] = json!({"max_rate_deg_s": [60.0, 60.0]});
    req["platform"]["velocity_m_s"] = json!([20.0, 55.0]);
    let v: Value = app.post("/v1/plans", &req).await.json().await.unwrap();
    let m = &v["metrics"];
    for key in ["path_time_us", "coverage_time_us", "coverage_rate_time_us"] {
        assert!(m[key].as_f64().unwrap() > 0.0, "{m}");
    }
    let stages: f64 = ["coverage_time_us", "path_time_us", "coverage_rate_time_us"].iter().map(|k| m[k].as_f64().unwrap()).sum();
    let total = m["total_time_us"].as_f64().unwrap();
    assert!(stages <= total + 1e-9 && total - stages < 20.0, "{m}");
}

/// An unknown field is named where it sits, inside `roi` as inside
/// `platform` or the camera.
#[tokio::test]
async fn unknown_fields_are_named_where_they_sit() {
    let app = spawn_app().await;
    let mut roi = plan_inline(circle());
    roi["roi"]["colour"] = json!("red");
    let mut platform = plan_inline(circle());
    platform["platform"]["altitude"] = json!(5000.0);
    let mut cam = plan_inline(circle());
    cam["profile"]["camera"]["focal_mm"] = json!(50.0);
    let mut top = plan_inline(circle());
    top["colour"] = json!("red");
    for (body, field) in [(roi, "roi.colour"), (platform, "platform.altitude"), (cam, "profile.camera.focal_mm"), (top, "colour")] {
        let p = problem(app.post("/v1/plans", &body).await, 422).await;
        assert_eq!(p["errors"][0]["field"], field, "{p}");
        assert!(p["errors"][0]["message"].as_str().unwrap().starts_with("unknown field"), "{p}");
    }
}

/// A GeoJSON Feature is planned as its geometry, and refusals inside it
/// name the Feature's geometry.
#[tokio::test]
async fn a_geojson_feature_is_taken_for_its_geometry() {
    let app = spawn_app().await;
    let ring = json!([[7.735, 46.008], [7.768, 46.010], [7.762, 46.030], [7.738, 46.026], [7.735, 46.008]]);
    let request = |geometry: Value| {
        json!({"profile": {"camera": camera(), "resolution_threshold_m": 2.0},
               "platform": {"altitude_m": 5000.0, "heading_deg": 20.0, "position_wgs84": [7.75, 46.017]},
               "roi": {"type": "geojson", "geometry": geometry}, "path": "tour"})
    };
    let polygon = json!({"type": "Polygon", "coordinates": [ring]});
    let feature = json!({"type": "Feature", "properties": {"name": "field 7"}, "geometry": polygon});
    let a: Value = app.post("/v1/plans", &request(polygon)).await.json().await.unwrap();
    let b: Value = app.post("/v1/plans", &request(feature)).await.json().await.unwrap();
    assert_eq!(a["cells"], b["cells"]);
    assert_eq!(a["metrics"]["coverage_rate"], 1.0);
    let open =
        json!({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [[[7.735, 46.008], [7.768, 46.010], [7.762, 46.030]]]}});
    let p = problem(app.post("/v1/plans", &request(open)).await, 422).await;
    assert_eq!(p["errors"][0]["field"], "roi.geometry.geometry.coordinates[0]", "{p}");
    let bare = json!({"type": "Feature", "properties": {}});
    let p = problem(app.post("/v1/plans", &request(bare)).await, 422).await;
    assert_eq!(p["errors"][0]["field"], "roi.geometry.geometry", "{p}");
    let point = json!({"type": "Point", "coordinates": [7.75, 46.0]});
    let p = problem(app.post("/v1/plans", &request(point)).await, 422).await;
    assert_eq!(p["errors"][0]["field"], "roi.geometry.type", "{p}");
}
