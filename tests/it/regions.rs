//! Regions beyond the paper: concave polygons, holes, several parts.
//!
//! On generated regions of every family (stars, L/U/combs, random simple
//! polygons, 1–3 holes, 2–4 parts, and awkward ones: slits, annuli, holes
//! touching their outer ring, vertices exactly on a band edge) AHG covers
//! 100 % by exact clipping (geo's boolean operations), never needs more
//! cells than AHG on the region's convex hull, and never more than the
//! parts planned alone. `REGION_CASES` sets the regions per family.

use crate::common::{camera, plan_inline, problem, spawn_app};
use serde_json::{Value, json};
use stepstare::coverage::{Method, PlanOptions, Scene, plan};
use stepstare::dataset::regions::{Family, generate};
use stepstare::geometry::{Camera, GimbalLimits, Platform, PolygonShape, Roi, RoiShape};
use stepstare::metrics::coverage_rate;

fn scene(roi: &RoiShape) -> Scene {
    stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), roi).expect("a valid region")
}

fn cells(method: Method, roi: &RoiShape) -> usize {
    plan(method, &scene(roi), &PlanOptions::default()).expect("plannable").cells.len()
}

fn cases() -> usize {
    std::env::var("REGION_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(25)
}

#[test]
fn every_family_is_covered_by_no_more_cells_than_the_hull_and_the_parts() {
    let data = generate(11, cases());
    let mut ratio = std::collections::HashMap::<Family, (f64, usize)>::new();
    for (i, (family, shape)) in data.iter().enumerate() {
        let sc = scene(shape);
        let Roi::Region(region) = sc.roi() else { panic!("#{i} {family:?} is not a region") };
        let cov = plan(Method::Ahg, &sc, &PlanOptions::default()).unwrap_or_else(|e| panic!("#{i} {family:?}: {e}"));
        let cr = coverage_rate(&sc, &cov);
        assert!(cr >= 1.0 - 1e-9, "#{i} {family:?}: CR {cr}");
        let hull = cells(Method::Ahg, &RoiShape::Polygon { vertices: region.hull(), holes: vec![] });
        assert!(cov.cells.len() <= hull, "#{i} {family:?}: {} cells, the hull {hull}", cov.cells.len());
        let alone: usize = region
            .parts()
            .iter()
            .map(|p| cells(Method::Ahg, &RoiShape::Polygon { vertices: p.outer.clone(), holes: p.holes.clone() }))
            .sum();
        assert!(cov.cells.len() <= alone, "#{i} {family:?}: {} cells, the parts alone {alone}", cov.cells.len());
        // Cells run west to east within zones in pitch order.
        for w in cov.cells.windows(2) {
            assert!(w[0].zone < w[1].zone || (w[0].zone == w[1].zone && w[0].orientation.roll <= w[1].orientation.roll));
        }
        let e = ratio.entry(*family).or_default();
        e.0 += cov.cells.len() as f64 / hull as f64;
        e.1 += 1;
    }
    // Concave shapes save cells against their hulls on average (the mean
    // ratios are measured in docs/results.md).
    for f in [Family::Star, Family::Lucomb, Family::Parts] {
        let (sum, n) = ratio[&f];
        assert!(sum / (n as f64) < 0.95, "{f:?}: mean {}", sum / n as f64);
    }
}

fn poly(outer: &[[f64; 2]], holes: &[&[[f64; 2]]]) -> RoiShape {
    RoiShape::Polygon { vertices: outer.to_vec(), holes: holes.iter().map(|h| h.to_vec()).collect() }
}

#[test]
fn the_other_methods_plan_regions() {
    let u = poly(
        &[
            [-2000.0, -1500.0],
            [2000.0, -1500.0],
            [2000.0, 1500.0],
            [800.0, 1500.0],
            [800.0, -500.0],
            [-800.0, -500.0],
            [-800.0, 1500.0],
            [-2000.0, 1500.0],
        ],
        &[],
    );
    let annulus = {
        let ring = |r: f64, n: usize| {
            (0..n)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    [500.0 + r * a.cos(), -300.0 + r * a.sin()]
                })
                .collect::<Vec<_>>()
        };
        RoiShape::Polygon { vertices: ring(1800.0, 24), holes: vec![ring(1000.0, 16)] }
    };
    let parts = RoiShape::MultiPolygon {
        polygons: vec![
            PolygonShape { vertices: vec![[-3000.0, -2000.0], [-2000.0, -2000.0], [-2500.0, -1000.0]], holes: vec![] },
            PolygonShape { vertices: vec![[2000.0, 2000.0], [3000.0, 2000.0], [2500.0, 3000.0]], holes: vec![] },
        ],
    };
    for roi in [&u, &annulus, &parts] {
        let sc = scene(roi);
        for m in [Method::GridDco, Method::ShgFill] {
            let cov = plan(m, &sc, &PlanOptions::default()).unwrap();
            assert!(coverage_rate(&sc, &cov) >= 1.0 - 1e-9, "{m:?} is complete on regions too");
        }
        for m in [Method::GridFill, Method::FloodFill] {
            let cov = plan(m, &sc, &PlanOptions::default()).unwrap();
            assert!(coverage_rate(&sc, &cov) > 0.8, "{m:?} covers most of a region");
        }
        let side = plan(Method::Sidewinder, &sc, &PlanOptions::default()).unwrap();
        assert!(coverage_rate(&sc, &side) > 0.99, "the sidewinder sweeps regions too");
    }
    // Flood fill seeds every part: both far-apart triangles get cells.
    let sc = scene(&parts);
    let ff = plan(Method::FloodFill, &sc, &PlanOptions::default()).unwrap();
    let rolls: Vec<f64> = ff.cells.iter().map(|c| c.orientation.roll).collect();
    assert!(rolls.iter().any(|&r| r > 0.0) && rolls.iter().any(|&r| r < 0.0), "{rolls:?}");
    let pso = plan(Method::Pso, &sc, &PlanOptions::default()).unwrap();
    assert!(coverage_rate(&sc, &pso) >= stepstare::coverage::PSO_THRESHOLD - 1e-9);
}

#[test]
fn convex_polygons_keep_the_papers_plan() {
    // A convex polygon given as a one-part multipolygon, or with a closing
    // vertex, is the paper's polygon: the same cells.
    let tri = vec![[-500.0, -400.0], [900.0, -300.0], [700.0, 800.0]];
    let a = plan(Method::Ahg, &scene(&poly(&tri, &[])), &PlanOptions::default()).unwrap();
    let b = plan(
        Method::Ahg,
        &scene(&RoiShape::MultiPolygon { polygons: vec![PolygonShape { vertices: tri.clone(), holes: vec![] }] }),
        &PlanOptions::default(),
    )
    .unwrap();
    assert!(matches!(scene(&poly(&tri, &[])).roi(), Roi::Polygon { .. }));
    assert_eq!(a, b);
}

fn region_request(roi: Value) -> Value {
    let mut r = plan_inline(roi);
    r["include_footprints"] = json!(true);
    r["path"] = json!("tour");
    r
}

const HOLED: &str = r#"{"type": "polygon", "vertices_m": [[-1500, -1200], [1800, -1200], [1800, 1500], [-1500, 1500]],
    "holes_m": [[[-500, -400], [600, -400], [600, 500], [-500, 500]]]}"#;

#[tokio::test]
async fn plans_of_regions_over_http() {
    let app = spawn_app().await;
    let holed: Value = serde_json::from_str(HOLED).unwrap();
    let multi = json!({"type": "multipolygon", "polygons": [
        {"vertices_m": [[-3000, -2000], [-2000, -2000], [-2500, -1000]]},
        {"vertices_m": [[2000, 2000], [3000, 2000], [2500, 3000]], "holes_m": [[[2400, 2200], [2600, 2200], [2500, 2400]]]}
    ]});
    for roi in [holed.clone(), multi.clone()] {
        let r = app.post("/v1/plans", &region_request(roi)).await;
        assert_eq!(r.status(), 200);
        let body: Value = r.json().await.unwrap();
        assert_eq!(body["metrics"]["coverage_rate"], 1.0, "{body}");
        assert_eq!(body["path"]["order"].as_array().unwrap().len(), body["cells"].as_array().unwrap().len());
    }
    // The SVG draws the holes as holes.
    let svg = app.post("/v1/plans/svg", &region_request(holed.clone())).await.text().await.unwrap();
    assert!(svg.contains(r#"fill-rule="evenodd""#) && svg.matches('M').count() >= 2, "{svg}");
    // Refusals name the ring and vertex.
    let bad = json!({"type": "polygon", "vertices_m": [[0, 0], [2000, 0], [2000, 2000], [0, 2000]], "holes_m": [[[500, 500], [900, 900], [900, 500], [500, 900]]]});
    let p = problem(app.post("/v1/plans", &region_request(bad)).await, 422).await;
    assert_eq!(p["errors"][0]["field"], "roi.holes_m[0][0]", "{p}");
    assert!(p["errors"][0]["message"].as_str().unwrap().contains("crosses"));
    let overlap = json!({"type": "multipolygon", "polygons": [
        {"vertices_m": [[0, 0], [2000, 0], [2000, 2000], [0, 2000]]},
        {"vertices_m": [[100, 100], [300, 100], [300, 300]]}
    ]});
    let p = problem(app.post("/v1/plans", &region_request(overlap)).await, 422).await;
    assert_eq!(p["errors"][0]["field"], "roi.polygons[1].vertices_m", "{p}");
}

fn geo_request(geometry: Value) -> Value {
    json!({"profile": {"camera": camera()}, "platform": {"altitude_m": 5000.0, "heading_deg": 20.0, "position_wgs84": [7.75, 46.017]},
           "roi": {"type": "geojson", "geometry": geometry}, "path": "tour", "include_footprints": true, "format": "geojson"})
}

fn signed_area(ring: &Value) -> f64 {
    let p: Vec<[f64; 2]> = ring.as_array().unwrap().iter().map(|c| [c[0].as_f64().unwrap(), c[1].as_f64().unwrap()]).collect();
    (0..p.len() - 1).map(|k| p[k][0] * p[k + 1][1] - p[k + 1][0] * p[k][1]).sum::<f64>() / 2.0
}

#[tokio::test]
async fn geojson_polygons_with_holes_and_multipolygons() {
    let app = spawn_app().await;
    let outer = json!([[7.735, 46.005], [7.765, 46.005], [7.765, 46.03], [7.735, 46.03], [7.735, 46.005]]);
    let hole = json!([[7.745, 46.012], [7.745, 46.02], [7.755, 46.02], [7.755, 46.012], [7.745, 46.012]]);
    let answer: Value =
        app.post("/v1/plans", &geo_request(json!({"type": "Polygon", "coordinates": [outer, hole]}))).await.json().await.unwrap();
    assert_eq!(answer["metrics"]["coverage_rate"], 1.0, "{answer}");
    let roi = &answer["features"][0];
    assert_eq!(roi["properties"]["kind"], "roi");
    assert_eq!(roi["geometry"]["type"], "Polygon");
    let rings = roi["geometry"]["coordinates"].as_array().unwrap();
    assert_eq!(rings.len(), 2, "the hole is in the answer");
    assert!(signed_area(&rings[0]) > 0.0 && signed_area(&rings[1]) < 0.0, "RFC 7946: outer counter-clockwise, holes clockwise");
    let second = json!([[7.78, 46.0], [7.79, 46.0], [7.785, 46.01], [7.78, 46.0]]);
    let multi = json!({"type": "MultiPolygon", "coordinates": [[outer, hole], [second]]});
    let answer: Value = app.post("/v1/plans", &geo_request(multi)).await.json().await.unwrap();
    assert_eq!(answer["metrics"]["coverage_rate"], 1.0, "{answer}");
    assert_eq!(answer["features"][0]["geometry"]["type"], "MultiPolygon");
    assert_eq!(answer["features"][0]["geometry"]["coordinates"].as_array().unwrap().len(), 2);
    // Errors name the GeoJSON position, in the field and in the message.
    let crossing = json!([[7.76, 46.012], [7.77, 46.012], [7.77, 46.02], [7.76, 46.012]]);
    let bad = json!({"type": "MultiPolygon", "coordinates": [[outer, crossing], [second]]});
    let p = problem(app.post("/v1/plans", &geo_request(bad)).await, 422).await;
    assert_eq!(p["errors"][0]["field"], "roi.geometry.coordinates[0][1][0]", "{p}");
    assert!(p["errors"][0]["message"].as_str().unwrap().contains("of roi.geometry.coordinates[0][0]"), "{p}");
}

#[test]
fn a_moving_platform_covers_a_region_with_its_moving_footprints() {
    let mut req: Value = serde_json::from_str(
        r#"{"profile": {"camera": {},
             "gimbal": {"max_rate_deg_s": [60, 60], "max_accel_deg_s2": [200, 200], "settle_s": 0.02}, "resolution_threshold_m": 2},
            "platform": {"altitude_m": 5000, "heading_deg": 20, "velocity_m_s": [20, 55]},
            "roi": {"type": "multipolygon", "polygons": [
                {"vertices_m": [[-1500, -1200], [1800, -1200], [1800, 1500], [-1500, 1500]], "holes_m": [[[-500, -400], [600, -400], [600, 500], [-500, 500]]]},
                {"vertices_m": [[2500, 2500], [3500, 2500], [3000, 3500]]}]},
            "path": "tour"}"#,
    )
    .unwrap();
    req["profile"]["camera"] = camera();
    req["profile"]["camera"]["exposure_s"] = json!(0.01);
    let (planned, _) = crate::common::plan_body(&req).unwrap();
    // The footprints seen from the moving platform, clipped against the
    // region with its hole by geo's boolean operations.
    let clipper = stepstare::geometry::RoiClipper::new(planned.scene.roi());
    assert!(clipper.coverage_rate_boolean(&planned.footprints) >= 1.0 - 1e-9);
    assert!(planned.schedule.is_some());
}
