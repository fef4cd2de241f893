//! GeoJSON and QGroundControl answers on a terrain, over HTTP: a ridge
//! grid sent inline under a geodetic platform. Footprints and path carry
//! heights on the surface, the hidden parts come as a MultiPolygon with
//! `role: occluded`, and the mission flies at absolute heights (frame 0)
//! and points at each aim point's height.

use crate::terrain_plan::{Grid, ridge};
use serde_json::{Value, json};

fn body(grid: &Grid, format: &str) -> Value {
    json!({
        "profile": {"camera": crate::common::camera()},
        "platform": {"altitude_amsl_m": 3000.0, "heading_deg": 20.0, "position_wgs84": [8.54, 47.37]},
        "roi": {"type": "polygon", "vertices_m": [[1200.0, -600.0], [2800.0, -600.0], [2800.0, 900.0], [1200.0, 900.0]]},
        "terrain": {"type": "grid", "origin_m": grid.origin, "spacing_m": [grid.spacing, grid.spacing], "heights_m": grid.rows},
        "path": "tour", "include_footprints": true, "format": format
    })
}

/// The numbers of an array, `null` as NaN (a mission item's unused params).
fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()
}

#[tokio::test]
async fn geojson_and_missions_on_a_terrain_carry_heights_and_the_hidden_parts() {
    let app = crate::common::spawn_app().await;
    let grid = Grid::new([-500.0, -1500.0], [4000.0, 3000.0], 25.0, ridge);
    let r = app.post("/v1/plans", &body(&grid, "json")).await;
    assert_eq!(r.status(), 200, "{}", r.text().await.unwrap());
    let plan: Value = r.json().await.unwrap();
    let cells = plan["cells"].as_array().unwrap();
    let order: Vec<usize> = plan["path"]["order"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
    let occluded = plan["metrics"]["occluded_fraction"].as_f64().unwrap();
    assert!(occluded > 0.02, "the ridge hides a band: {occluded}");
    // Footprints on the terrain lie on the grid's surface where they are
    // inside it (all of them here).
    for c in cells {
        for p in c["footprint_terrain_m"].as_array().unwrap() {
            let p = numbers(p);
            assert!((p[2] - grid.height(p[0], p[1])).abs() < 1e-2, "{p:?} is off the surface");
        }
    }

    let r = app.post("/v1/plans", &body(&grid, "geojson")).await;
    assert_eq!(r.status(), 200, "{}", r.text().await.unwrap());
    assert_eq!(r.headers()["content-type"], "application/geo+json");
    let fc: Value = r.json().await.unwrap();
    let features = fc["features"].as_array().unwrap();
    let kinds: Vec<&str> = features.iter().map(|f| f["properties"]["kind"].as_str().unwrap()).collect();
    let mut expected = vec!["roi"];
    expected.extend(std::iter::repeat_n("footprint", cells.len()));
    expected.extend(["path", "nadir", "occluded"]);
    assert_eq!(kinds, expected);
    for (c, f) in cells.iter().zip(&features[1..]) {
        let ring = f["geometry"]["coordinates"][0].as_array().unwrap();
        assert_eq!(ring.len(), 33, "32 sampled points, closed");
        assert_eq!(ring[0], ring[32]);
        // The same points as the JSON answer's, with the same heights.
        let heights: Vec<f64> = c["footprint_terrain_m"].as_array().unwrap().iter().map(|p| p[2].as_f64().unwrap()).collect();
        for p in &ring[..32] {
            let h = numbers(p)[2];
            assert!(heights.iter().any(|&z| (z - h).abs() < 1e-9), "height {h} is none of the footprint's");
        }
    }
    // The path runs through the aim points in visiting order.
    let path = features[1 + cells.len()]["geometry"]["coordinates"].as_array().unwrap();
    for (k, &i) in order.iter().enumerate() {
        let (a, p) = (numbers(&cells[i]["aim_wgs84"]), numbers(&path[k]));
        assert!(a.iter().zip(&p).all(|(x, y)| (x - y).abs() < 1e-9) && p.len() == 3, "{a:?} vs {p:?}");
    }
    let nadir = &features[2 + cells.len()]["properties"];
    assert_eq!(nadir["altitude_amsl_m"], 3000.0);
    assert!((nadir["altitude_m"].as_f64().unwrap() - (3000.0 - ridge(0.0, 0.0))).abs() < 1e-3, "{nadir}");
    let hidden = features.last().unwrap();
    assert_eq!(hidden["properties"]["role"], "occluded");
    assert_eq!(hidden["properties"]["fraction"].as_f64().unwrap(), occluded);
    assert_eq!(hidden["geometry"]["type"], "MultiPolygon");
    let roi = numbers_of_ring(&features[0]["geometry"]["coordinates"][0]);
    let (lo, hi) = bounds(&roi);
    let parts = hidden["geometry"]["coordinates"].as_array().unwrap();
    assert!(!parts.is_empty());
    let mut area = 0.0;
    for part in parts {
        for (k, ring) in part.as_array().unwrap().iter().enumerate() {
            let ring = numbers_of_ring(ring);
            assert_eq!(ring.first(), ring.last(), "closed");
            let a = signed_area(&ring);
            assert!((k == 0) == (a > 0.0), "outer rings counter-clockwise, holes clockwise");
            area += a;
            let (l, h) = bounds(&ring);
            assert!(l[0] >= lo[0] - 1e-9 && l[1] >= lo[1] - 1e-9 && h[0] <= hi[0] + 1e-9 && h[1] <= hi[1] + 1e-9, "inside the ROI");
        }
    }
    // The hidden parts' share of the ROI's map area is the estimate's.
    let share = area / signed_area(&roi);
    assert!((share - occluded).abs() < 0.01, "hidden parts {share} of the ROI vs occluded_fraction {occluded}");

    let r = app.post("/v1/plans", &body(&grid, "qgc_plan")).await;
    assert_eq!(r.status(), 200, "{}", r.text().await.unwrap());
    let mission: Value = r.json().await.unwrap();
    let home = numbers(&mission["mission"]["plannedHomePosition"]);
    assert!((home[2] - ridge(0.0, 0.0)).abs() < 1e-3, "home on the ground under the platform: {home:?}");
    let items = mission["mission"]["items"].as_array().unwrap();
    assert_eq!((items[0]["command"].as_u64(), items[0]["frame"].as_u64()), (Some(16), Some(0)));
    assert_eq!(items[0]["params"][6], 3000.0);
    let rois: Vec<&Value> = items.iter().filter(|i| i["command"] == 195).collect();
    assert_eq!(rois.len(), cells.len());
    for (item, &i) in rois.iter().zip(&order) {
        assert_eq!(item["frame"], 0, "absolute heights");
        let a = numbers(&cells[i]["aim_wgs84"]);
        let p = numbers(&item["params"]);
        assert!((p[4] - a[1]).abs() < 1e-9 && (p[5] - a[0]).abs() < 1e-9 && (p[6] - a[2]).abs() < 1e-9, "{p:?} vs aim {a:?}");
    }

    // The picture: the terrain's hillshade under the footprints on the
    // surface, and the hidden parts marked.
    let r = app.post("/v1/plans/svg", &body(&grid, "json")).await;
    assert_eq!(r.status(), 200);
    let svg = r.text().await.unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("well-formed SVG");
    let by_id = |id: &str| doc.descendants().find(|n| n.attribute("id") == Some(id));
    let shade = by_id("hillshade").expect("a hillshade");
    let greys: Vec<&str> = shade.children().filter(|n| n.has_tag_name("rect")).filter_map(|n| n.attribute("fill")).collect();
    assert!(greys.len() > 200, "{} shade runs", greys.len());
    let distinct: std::collections::BTreeSet<&str> = greys.iter().copied().collect();
    assert!(distinct.len() >= 5, "the ridge's slopes shade differently: {distinct:?}");
    assert!(by_id("hidden").is_some_and(|n| n.has_tag_name("path")), "the hidden parts are marked");
    let drawn = doc.descendants().filter(|n| n.attribute("class") == Some("footprint")).count();
    assert_eq!(drawn, cells.len());
}

fn numbers_of_ring(v: &Value) -> Vec<[f64; 2]> {
    v.as_array().unwrap().iter().map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()]).collect()
}

fn bounds(r: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    r.iter().fold(([f64::MAX; 2], [f64::MIN; 2]), |(l, h), p| ([l[0].min(p[0]), l[1].min(p[1])], [h[0].max(p[0]), h[1].max(p[1])]))
}

/// Shoelace area of a closed ring, positive counter-clockwise.
fn signed_area(r: &[[f64; 2]]) -> f64 {
    r.windows(2).map(|w| w[0][0] * w[1][1] - w[1][0] * w[0][1]).sum::<f64>() / 2.0
}

#[tokio::test]
async fn a_moving_plan_on_a_terrain_answers_from_where_each_stare_is_taken() {
    let app = crate::common::spawn_app().await;
    let grid = Grid::new([-500.0, -1500.0], [4000.0, 3000.0], 25.0, ridge);
    let v = [40.0, 10.0];
    let with = |format: &str| {
        let mut b = body(&grid, format);
        b["platform"]["velocity_m_s"] = json!(v);
        b["profile"]["gimbal"] = json!({"max_rate_deg_s": [60.0, 90.0], "settle_s": 0.05});
        b
    };
    let r = app.post("/v1/plans", &with("json")).await;
    assert_eq!(r.status(), 200, "{}", r.text().await.unwrap());
    let plan: Value = r.json().await.unwrap();
    assert_eq!(plan["metrics"]["coverage_rate"], 1.0);
    assert!(plan["metrics"]["occluded_fraction"].as_f64().unwrap() > 0.02);
    let cells = plan["cells"].as_array().unwrap();
    for c in cells {
        let (t, p) = (c["time_s"].as_f64().unwrap(), numbers(&c["platform_m"]));
        assert!((p[0] - v[0] * t).abs() < 1e-6 && (p[1] - v[1] * t).abs() < 1e-6, "{c}");
        let aim = numbers(&c["aim_m"]);
        assert!((aim[2] - grid.height(aim[0], aim[1])).abs() < 1e-2, "{aim:?} is off the surface");
    }
    // The mission flies the track at the plan's absolute height and ends
    // where the scan does.
    let r = app.post("/v1/plans", &with("qgc_plan")).await;
    assert_eq!(r.status(), 200, "{}", r.text().await.unwrap());
    let mission: Value = r.json().await.unwrap();
    let waypoints: Vec<&Value> = mission["mission"]["items"].as_array().unwrap().iter().filter(|i| i["command"] == 16).collect();
    assert_eq!(waypoints.len(), 2, "start and end of the track");
    for w in &waypoints {
        assert_eq!((w["frame"].as_u64(), w["params"][6].as_f64()), (Some(0), Some(3000.0)));
    }
    let r = app.post("/v1/plans", &with("geojson")).await;
    let fc: Value = r.json().await.unwrap();
    let track = fc["features"].as_array().unwrap().iter().find(|f| f["properties"]["kind"] == "track").expect("a track");
    assert_eq!(track["properties"]["velocity_m_s"], json!(v));
}
