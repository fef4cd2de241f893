//! Quick plans, which the service makes on the request's own worker thread,
//! are exactly the plans a planner lane makes, refuse exactly what the lane
//! refuses, and are only ever the small ones (`prepare_quick`).

use crate::common::camera;
use serde_json::{Value, json};
use stepstare::api::dto::RoiDto;
use stepstare::api::{PlanRequest, convert, parse_value};
use stepstare::budget::Budget;
use stepstare::geometry::{Roi, RoiShape};
use stepstare::planner::{Limits, Planned, QUICK_CELLS, QUICK_ESTIMATE_CELLS, QUICK_VERTICES, Quick, Request, prepare, prepare_quick};

fn request(roi: Value, extra: Value) -> Request {
    let mut req = json!({
        "profile": {"camera": camera(), "resolution_threshold_m": 2.0},
        "platform": {"altitude_m": 5000.0, "heading_deg": 20.0},
        "roi": roi, "path": "tour"
    });
    for (k, v) in extra.as_object().unwrap() {
        req[k] = v.clone();
    }
    let wire: PlanRequest = parse_value(req).unwrap();
    convert(&wire, wire.profile.as_ref().unwrap(), None).unwrap().request
}

fn roi_json(roi: &RoiShape) -> Value {
    serde_json::to_value(RoiDto::from_domain(roi)).unwrap()
}

fn lane(req: &Request) -> Result<Planned, String> {
    prepare(req, &Limits::default()).and_then(|p| p.run(&Budget::unlimited())).map_err(|e| format!("{e:?}"))
}

/// The quick plan or refusal; `None` when the request goes to a lane.
fn quick(req: &Request) -> Option<Result<Planned, String>> {
    match prepare_quick(req, &Limits::default()) {
        Ok(Quick::Ready(p)) => Some(p.run(&Budget::unlimited()).map_err(|e| format!("{e:?}"))),
        Ok(_) => None,
        Err(e) => Some(Err(format!("{e:?}"))),
    }
}

/// The plan a lane makes of a request the quick path validated (and
/// perhaps estimated) and left to it, and whether the estimate was kept;
/// `None` when the quick path did not validate it.
fn finished_in_lane(req: &Request) -> Option<(Planned, bool)> {
    match prepare_quick(req, &Limits::default()).unwrap() {
        Quick::Estimated(p) => Some((p.run(&Budget::unlimited()).unwrap(), true)),
        Quick::Validated(p) => Some((p.estimated().unwrap().run(&Budget::unlimited()).unwrap(), false)),
        _ => None,
    }
}

fn same(a: &Planned, b: &Planned) {
    assert_eq!(a.coverage.cells, b.coverage.cells);
    assert_eq!(a.footprints, b.footprints);
    assert_eq!(a.coverage_rate, b.coverage_rate);
    let (pa, pb) = (a.path.as_ref().unwrap(), b.path.as_ref().unwrap());
    assert_eq!((&pa.order, pa.length, pa.optimal), (&pb.order, pb.length, pb.optimal));
}

#[test]
fn quick_plans_are_the_lane_plans_and_only_small_plans_are_quick() {
    let paper = stepstare::dataset::generate(5, 2).unwrap().into_iter().map(|s| s.roi);
    let regions = stepstare::dataset::regions::generate(8, 4).into_iter().map(|(_, r)| r);
    let (mut quick_n, mut lane_n, mut validated_n, mut estimated_n) = (0, 0, 0, 0);
    for roi in paper.chain(regions) {
        let req = request(roi_json(&roi), json!({}));
        let Ok(by_lane) = lane(&req) else { continue };
        let vertices: usize = match by_lane.scene.roi() {
            Roi::Region(r) => r.rings().map(<[_]>::len).sum(),
            _ => 0,
        };
        match quick(&req) {
            Some(q) => {
                let q = q.expect("a quick plan where the lane plans");
                same(&q, &by_lane);
                assert!(q.coverage.cells.len() <= QUICK_CELLS && vertices <= QUICK_VERTICES);
                quick_n += 1;
            }
            None => {
                assert!(by_lane.coverage.cells.len() > QUICK_CELLS || vertices > QUICK_VERTICES, "{roi:?} was small but not quick");
                // Left to a lane after validation, it is planned as if the
                // lane had prepared it.
                if let Some((p, estimated)) = finished_in_lane(&req) {
                    same(&p, &by_lane);
                    validated_n += 1;
                    // The estimate is kept up to its cap, and only there.
                    assert_eq!(estimated, p.coverage.cells.len() <= QUICK_ESTIMATE_CELLS, "{roi:?}");
                    estimated_n += usize::from(estimated);
                }
                lane_n += 1;
            }
        }
    }
    // Every paper-sized ROI (6..=15 cells) is quick; some regions are not.
    assert!(quick_n >= 40, "{quick_n} quick plans");
    assert!(lane_n >= 3, "{lane_n} plans left to the lanes");
    assert!(validated_n >= 1, "{validated_n} plans left to the lanes after validation");
    assert!(estimated_n >= 1, "{estimated_n} plans left to the lanes after the estimate");
    // A disk of many cells is left to the lanes after an AHG attempt,
    // without its estimate when that is over the estimate's cap.
    for (radius_m, kept) in [(1800.0, true), (3000.0, false)] {
        let big = request(json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": radius_m}), json!({}));
        let cells = lane(&big).unwrap().coverage.cells.len();
        assert!(cells > QUICK_CELLS && (cells <= QUICK_ESTIMATE_CELLS) == kept, "{radius_m} m: {cells} cells");
        assert!(quick(&big).is_none());
        let (p, estimated) = finished_in_lane(&big).expect("validated by the quick path");
        same(&p, &lane(&big).unwrap());
        assert_eq!(estimated, kept);
    }
}

#[test]
fn quick_refusals_are_the_lane_refusals() {
    let refused = [
        // Beyond the resolution disk.
        (json!({"type": "circle", "center_m": [40000.0, 0.0], "radius_m": 900.0}), json!({})),
        // A self-crossing polygon.
        (json!({"type": "polygon", "vertices_m": [[0.0, 0.0], [1000.0, 1000.0], [1000.0, 0.0], [0.0, 1000.0]]}), json!({})),
        // A boustrophedon path is fine, a seed out of range is not.
        (json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 900.0}), json!({"seed": u64::MAX})),
        // More cells than the service's cap.
        (json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 1.0e308}), json!({})),
    ];
    for (roi, extra) in refused {
        let req = request(roi, extra);
        let by_lane = lane(&req).expect_err("the lane refuses");
        if let Some(q) = quick(&req) {
            assert_eq!(q.expect_err("the quick path refuses"), by_lane);
        }
    }
}

#[test]
fn what_is_never_quick() {
    let disk = json!({"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0});
    assert!(quick(&request(disk.clone(), json!({}))).is_some_and(|p| p.is_ok()));
    // Methods that search, a moving platform, many vertices.
    for method in ["pso", "flood_fill", "sidewinder", "fewest_cells"] {
        assert!(quick(&request(disk.clone(), json!({"method": method}))).is_none(), "{method}");
    }
    assert!(quick(&request(disk, json!({"platform": {"altitude_m": 5000.0, "velocity_m_s": [30.0, 0.0]}}))).is_none());
    let n = QUICK_VERTICES + 1;
    let ring: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            [1000.0 + 600.0 * a.cos(), 600.0 * a.sin()]
        })
        .collect();
    assert!(quick(&request(json!({"type": "polygon", "vertices_m": ring}), json!({}))).is_none());
    // A small GeoJSON ROI is small like its metric form: the API converts
    // it before the planner sees it.
    let geo = json!({"type": "geojson", "geometry": {"type": "Polygon", "coordinates": [[[7.74, 46.01], [7.76, 46.01], [7.75, 46.02], [7.74, 46.01]]]}});
    assert!(quick(&request(geo, json!({"platform": {"altitude_m": 5000.0, "position_wgs84": [7.75, 46.015]}}))).is_some_and(|p| p.is_ok()));
}
