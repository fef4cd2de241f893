//! Flat ground at an elevation, on the reproduction's dataset: a request
//! with `terrain: {type: flat, elevation_m: 0}` plans bit for bit as one
//! without `terrain`, and the plane raised by Z with the platform's height
//! above it unchanged (given as `altitude_m`, or as `altitude_amsl_m` = Z +
//! h) plans the same stares: only the height above the ground matters.
//! AHG on all 40 samples of seed 1 (2 per group and type), `fewest_cells`
//! on every fourth.

use serde_json::{Value, json};
use stepstare::api::dto::RoiDto;
use stepstare::planner::Planned;

fn request(roi: &RoiDto, method: &str, extra: Value) -> Value {
    let mut v = json!({
        "profile": {"camera": crate::common::camera(), "resolution_threshold_m": 2.0},
        "platform": {"altitude_m": 5000.0, "heading_deg": 20.0, "position_m": [0.0, 0.0]},
        "roi": roi, "method": method, "path": "tour", "include_footprints": true
    });
    for (k, x) in extra.as_object().unwrap() {
        if k == "altitude_amsl_m" {
            let p = v["platform"].as_object_mut().unwrap();
            p.remove("altitude_m");
            p.insert(k.clone(), x.clone());
        } else {
            v[k] = x.clone();
        }
    }
    v
}

/// The stares (angles' bits), the path's order and the footprints' bits.
fn stares(p: &Planned) -> (Vec<(u64, u64)>, Option<Vec<usize>>) {
    let cells = p.coverage.cells.iter().map(|c| (c.orientation.pitch.to_bits(), c.orientation.roll.to_bits())).collect();
    (cells, p.path.as_ref().map(|path| path.order.clone()))
}

#[test]
fn flat_ground_at_zero_is_todays_plan_and_raising_it_changes_nothing_above_it() {
    let data = stepstare::dataset::generate(1, 2).unwrap();
    assert_eq!(data.len(), 40);
    for s in &data {
        let roi = RoiDto::from_domain(&s.roi);
        // fewest_cells (slower) on every fourth sample.
        let methods: &[&str] = if s.id % 4 == 0 { &["ahg", "fewest_cells"] } else { &["ahg"] };
        for &method in methods {
            let plan = |extra: Value| crate::common::plan_body(&request(&roi, method, extra)).unwrap().0;
            let today = plan(json!({}));
            let zero = plan(json!({"terrain": {"type": "flat", "elevation_m": 0.0}}));
            assert_eq!(stares(&today), stares(&zero), "sample {} {method}", s.id);
            assert_eq!(today.footprints, zero.footprints, "sample {} {method}", s.id);
            assert!(zero.terrain.is_none(), "a plane has no terrain facts");
            for z in [-120.0, 250.0, 3000.0] {
                let raised = plan(json!({"terrain": {"type": "flat", "elevation_m": z}}));
                let amsl = plan(json!({"terrain": {"type": "flat", "elevation_m": z}, "altitude_amsl_m": z + 5000.0}));
                assert_eq!(stares(&today), stares(&raised), "sample {} {method} at {z} m", s.id);
                assert_eq!(stares(&raised), stares(&amsl), "sample {} {method} at {z} m, amsl", s.id);
            }
        }
    }
}
