//! Geodetic input and GeoJSON answers from outside: WGS84 circles and
//! GeoJSON polygons plan like their metre forms, answers follow RFC 7946,
//! each geodetic mistake is a 422 naming its field.

use crate::common::{camera, circle, plan_inline, problem, spawn_app};
use reqwest::StatusCode;
use serde_json::{Value, json};

fn geo_request(roi: Value) -> Value {
    json!({"profile": {"camera": camera()}, "platform": {"altitude_m": 5000.0, "heading_deg": 20.0, "position_wgs84": [7.75, 46.017]}, "roi": roi, "path": "tour", "include_footprints": true})
}

fn signed_area(ring: &[Value]) -> f64 {
    let p: Vec<[f64; 2]> = ring.iter().map(|c| [c[0].as_f64().unwrap(), c[1].as_f64().unwrap()]).collect();
    (0..p.len() - 1).map(|k| p[k][0] * p[k + 1][1] - p[k + 1][0] * p[k][1]).sum::<f64>() / 2.0
}

/// RFC 7946 rules a client relies on: closed rings of ≥ 4 positions,
/// counter-clockwise outer rings, [lon, lat] positions in range.
fn assert_rfc7946_polygon(geometry: &Value) {
    assert_eq!(geometry["type"], "Polygon");
    let rings = geometry["coordinates"].as_array().unwrap();
    assert_eq!(rings.len(), 1);
    let ring = rings[0].as_array().unwrap();
    assert!(ring.len() >= 4);
    assert_eq!(ring.first(), ring.last(), "closed ring");
    assert!(signed_area(ring) > 0.0, "outer rings are counter-clockwise");
    for p in ring {
        let p = p.as_array().unwrap();
        assert_eq!(p.len(), 2);
        let (lon, lat) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
        // The Zermatt ROIs lie within a few km: lon/lat order, not lat/lon.
        assert!((7.6..7.9).contains(&lon) && (45.9..46.1).contains(&lat), "[{lon}, {lat}]");
    }
}

#[tokio::test]
async fn wgs84_input_plans_as_its_local_metres() {
    use stepstare::geometry::LocalPlane;
    let app = spawn_app().await;
    let plane = LocalPlane::new([7.75, 46.017]).unwrap();
    let metric = |roi: Value| {
        let mut r = geo_request(roi);
        r["platform"] = json!({"altitude_m": 5000.0, "heading_deg": 20.0, "position_m": [0.0, 0.0]});
        r
    };
    // A circle centred in WGS84 plans exactly like its ENU centre.
    let centre = plane.to_wgs84([1200.0, -300.0]);
    let geo: Value = app
        .post("/v1/plans", &geo_request(json!({"type": "circle", "center_wgs84": centre, "radius_m": 900.0})))
        .await
        .json()
        .await
        .unwrap();
    let flat: Value = app.post("/v1/plans", &metric(circle())).await.json().await.unwrap();
    assert_eq!(geo["cells"].as_array().unwrap().len(), flat["cells"].as_array().unwrap().len());
    for (a, b) in geo["cells"].as_array().unwrap().iter().zip(flat["cells"].as_array().unwrap()) {
        assert!((a["pitch_deg"].as_f64().unwrap() - b["pitch_deg"].as_f64().unwrap()).abs() < 1e-9);
        assert!((a["roll_deg"].as_f64().unwrap() - b["roll_deg"].as_f64().unwrap()).abs() < 1e-9);
    }
    // A GeoJSON polygon plans like its vertices converted to metres.
    let verts = [[-900.0, -600.0], [1500.0, -500.0], [1200.0, 1100.0]];
    let mut ring: Vec<[f64; 2]> = verts.iter().map(|&v| plane.to_wgs84(v)).collect();
    ring.push(ring[0]);
    let gj = json!({"type": "geojson", "geometry": {"type": "Polygon", "coordinates": [ring]}});
    let geo: Value = app.post("/v1/plans", &geo_request(gj)).await.json().await.unwrap();
    let flat: Value = app.post("/v1/plans", &metric(json!({"type": "polygon", "vertices_m": verts}))).await.json().await.unwrap();
    assert_eq!(geo["metrics"]["cell_count"], flat["metrics"]["cell_count"]);
    assert!((geo["path"]["length_deg"].as_f64().unwrap() - flat["path"]["length_deg"].as_f64().unwrap()).abs() < 1e-6);
}

#[tokio::test]
async fn geojson_answers_follow_rfc_7946() {
    use stepstare::geometry::LocalPlane;
    let app = spawn_app().await;
    let plane = LocalPlane::new([7.75, 46.017]).unwrap();
    let centre = plane.to_wgs84([1200.0, -300.0]);
    let mut req = geo_request(json!({"type": "circle", "center_wgs84": centre, "radius_m": 900.0}));
    let plan: Value = app.post("/v1/plans", &req).await.json().await.unwrap();
    let n = plan["cells"].as_array().unwrap().len();
    for by_accept in [false, true] {
        let r = if by_accept {
            app.client.post(app.url("/v1/plans")).header("accept", "application/geo+json").json(&req).send().await.unwrap()
        } else {
            req["format"] = json!("geojson");
            app.post("/v1/plans", &req).await
        };
        assert_eq!(r.status(), StatusCode::OK);
        assert_eq!(r.headers()["content-type"], "application/geo+json");
        let fc: Value = r.json().await.unwrap();
        assert_eq!(fc["type"], "FeatureCollection");
        let features = fc["features"].as_array().unwrap();
        assert!(features.iter().all(|f| f["type"] == "Feature" && f["geometry"].is_object() && f["properties"].is_object()));
        let kind = |k: &str| features.iter().filter(move |f| f["properties"]["kind"] == k).collect::<Vec<_>>();
        assert_eq!(kind("roi").len(), 1);
        assert_rfc7946_polygon(&kind("roi")[0]["geometry"]);
        let fps = kind("footprint");
        assert_eq!(fps.len(), n, "one footprint per cell");
        let order: Vec<u64> = plan["path"]["order"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
        for f in &fps {
            assert_rfc7946_polygon(&f["geometry"]);
            let p = &f["properties"];
            let i = p["index"].as_u64().unwrap() as usize;
            let cell = &plan["cells"][i];
            assert_eq!(p["pitch_deg"], cell["pitch_deg"]);
            assert_eq!(p["roll_deg"], cell["roll_deg"]);
            assert_eq!(p["zone"], cell["zone"]);
            assert_eq!(order[p["visit"].as_u64().unwrap() as usize], i as u64, "visit = position in the path");
            // The footprint's corners come back to the JSON answer's metres.
            let ring = f["geometry"]["coordinates"][0].as_array().unwrap();
            for c in ring.iter().take(4) {
                let local = plane.to_local([c[0].as_f64().unwrap(), c[1].as_f64().unwrap()]);
                let near = cell["footprint_m"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|q| (q[0].as_f64().unwrap() - local[0]).abs() < 1e-6 && (q[1].as_f64().unwrap() - local[1]).abs() < 1e-6);
                assert!(near, "{local:?} is not a corner of cell {i}");
            }
        }
        let path = kind("path");
        assert_eq!(path.len(), 1);
        let line = path[0]["geometry"]["coordinates"].as_array().unwrap();
        assert_eq!(path[0]["geometry"]["type"], "LineString");
        assert_eq!(line.len(), n + 1, "a closed tour returns to its start");
        assert_eq!(line.first(), line.last());
        assert_eq!(kind("nadir")[0]["geometry"]["coordinates"], json!([7.75, 46.017]));
        assert_eq!(fc["metrics"]["cell_count"], n);
    }
}

/// A moving platform's GeoJSON carries its track: from where it starts to
/// where the scan ends, velocity × scan time away (and a still one none).
#[tokio::test]
async fn a_moving_platforms_track_is_a_feature() {
    use stepstare::geometry::LocalPlane;
    let app = spawn_app().await;
    let plane = LocalPlane::new([7.75, 46.017]).unwrap();
    let mut req = geo_request(json!({"type": "circle", "center_wgs84": plane.to_wgs84([1200.0, -300.0]), "radius_m": 900.0}));
    req["profile"]["gimbal"] = json!({"max_rate_deg_s": [60.0, 60.0], "max_accel_deg_s2": [200.0, 200.0]});
    req["format"] = json!("geojson");
    let still: Value = app.post("/v1/plans", &req).await.json().await.unwrap();
    assert!(still["features"].as_array().unwrap().iter().all(|f| f["properties"]["kind"] != "track"));
    req["platform"]["velocity_m_s"] = json!([30.0, 40.0]);
    let fc: Value = app.post("/v1/plans", &req).await.json().await.unwrap();
    let tracks: Vec<&Value> = fc["features"].as_array().unwrap().iter().filter(|f| f["properties"]["kind"] == "track").collect();
    assert_eq!(tracks.len(), 1);
    let t = tracks[0];
    assert_eq!(t["geometry"]["type"], "LineString");
    let scan = fc["metrics"]["scan_time_s"].as_f64().unwrap();
    assert_eq!(t["properties"]["scan_time_s"].as_f64().unwrap(), scan);
    assert_eq!(t["properties"]["velocity_m_s"], json!([30.0, 40.0]));
    let line = t["geometry"]["coordinates"].as_array().unwrap();
    let local = |c: &Value| plane.to_local([c[0].as_f64().unwrap(), c[1].as_f64().unwrap()]);
    let (a, b) = (local(&line[0]), local(&line[1]));
    assert!(a[0].abs() < 1e-6 && a[1].abs() < 1e-6, "starts at the nadir: {a:?}");
    assert!((b[0] - 30.0 * scan).abs() < 1e-3 && (b[1] - 40.0 * scan).abs() < 1e-3, "ends velocity × scan time on: {b:?}");
}

#[tokio::test]
async fn geodetic_mistakes_are_named() {
    let app = spawn_app().await;
    let tri = |ring: Value| json!({"type": "geojson", "geometry": {"type": "Polygon", "coordinates": ring}});
    let closed = json!([[[7.74, 46.01], [7.76, 46.01], [7.75, 46.02], [7.74, 46.01]]]);
    let cases: Vec<(Value, &str)> = vec![
        // GeoJSON needs the platform in WGS84.
        (
            {
                let mut r = geo_request(tri(closed.clone()));
                r["platform"] = json!({"altitude_m": 5000.0, "position_m": [0.0, 0.0]});
                r
            },
            "roi.geometry",
        ),
        (
            {
                let mut r = geo_request(circle());
                r["platform"]["position_m"] = json!([0.0, 0.0]);
                r
            },
            "platform.position_wgs84",
        ),
        (
            {
                let mut r = geo_request(circle());
                r["platform"]["position_wgs84"] = json!([46.017, 97.75]);
                r
            },
            "platform.position_wgs84",
        ),
        (geo_request(tri(json!([[[7.74, 46.01], [7.76, 46.01], [7.75, 46.02]]]))), "roi.geometry.coordinates[0]"),
        (geo_request(tri(json!([[[7.74, 46.01], [7.76, 46.01], [7.75, 96.02], [7.74, 46.01]]]))), "roi.geometry.coordinates[0][2]"),
        (
            geo_request(tri(json!([
                [[7.74, 46.01], [7.76, 46.01], [7.75, 46.02], [7.74, 46.01]],
                [[7.80, 46.012], [7.81, 46.012], [7.805, 46.013], [7.80, 46.012]]
            ]))),
            "roi.geometry.coordinates[1]",
        ),
        (geo_request(json!({"type": "geojson", "geometry": {"type": "Point", "coordinates": [7.75, 46.0]}})), "roi.geometry.type"),
        (
            geo_request(json!({"type": "circle", "center_wgs84": [7.75, 46.0], "center_m": [0.0, 0.0], "radius_m": 100.0})),
            "roi.center_wgs84",
        ),
        // A bow-tie ring: the converted polygon's error names the GeoJSON position.
        (
            geo_request(tri(json!([[[7.74, 46.01], [7.76, 46.02], [7.76, 46.01], [7.74, 46.02], [7.74, 46.01]]]))),
            "roi.geometry.coordinates[0]",
        ),
        // GeoJSON answers need WGS84.
        (
            {
                let mut r = plan_inline(circle());
                r["format"] = json!("geojson");
                r
            },
            "platform.position_wgs84",
        ),
    ];
    for (req, field) in cases {
        let p = problem(app.post("/v1/plans", &req).await, 422).await;
        let f = p["errors"][0]["field"].as_str().unwrap_or_default().to_string();
        assert!(f.starts_with(field), "{field}: got {p}");
    }
}
