//! Plans for a moving platform: complete by exact clipping at 0–80 m/s in
//! any direction with slow and fast gimbals, footprints seen from each
//! cell's `platform_m`, and the static plan flown at speed leaving gaps.

use crate::common::{camera, plan_body};
use serde_json::{Value, json};
use stepstare::api::PlanResponse;
use stepstare::api::render::{json::response, svg};
use stepstare::dataset::RoiSampler;
use stepstare::geometry::{Camera, Orientation, Platform, Roi, RoiShape};

fn request(roi: &RoiShape, velocity: [f64; 2], gimbal: Value, exposure: f64) -> Value {
    let roi = serde_json::to_value(stepstare::api::dto::RoiDto::from_domain(roi)).expect("an ROI serialises");
    let mut cam = camera();
    cam["exposure_s"] = json!(exposure);
    json!({"profile": {"camera": cam, "gimbal": gimbal, "resolution_threshold_m": 2.0},
           "platform": {"altitude_m": 5000.0, "heading_deg": 20.0, "velocity_m_s": velocity},
           "roi": roi, "path": "tour", "include_footprints": true})
}

fn answer(req: &Value) -> Result<PlanResponse, String> {
    let (planned, out) = plan_body(req).map_err(|e| format!("{e}"))?;
    response(&planned, &out).map_err(|e| format!("{e}"))
}

/// Paper-sized ROIs (Sec. 5.1, 6..=15 AHG cells), circles and polygons.
fn rois(n: usize) -> Vec<RoiShape> {
    let mut s = RoiSampler::table1(77);
    let mut out = Vec::new();
    let mut k = 0;
    while out.len() < n {
        let roi = if k % 2 == 0 { s.circle() } else { s.polygon() };
        k += 1;
        let plain = answer(&request(&roi, [0.0, 0.0], json!({}), 0.0));
        if plain.is_ok_and(|a| (6..=15).contains(&a.cells.len())) {
            out.push(roi);
        }
    }
    out
}

#[test]
fn moving_plans_cover_completely_at_every_speed_and_direction() {
    let gimbals = [
        (json!({"max_rate_deg_s": [60.0, 60.0], "max_accel_deg_s2": [200.0, 200.0], "settle_s": 0.02}), 0.01),
        (json!({"max_rate_deg_s": [20.0, 30.0], "max_accel_deg_s2": [80.0, 100.0], "settle_s": 0.1}), 0.05),
        (json!({"max_rate_deg_s": [120.0, 120.0], "settle_s": 0.0}), 0.002),
        (json!({"max_rate_deg_s": [100.0, 80.0], "max_accel_deg_s2": [600.0, 500.0], "settle_s": 0.05}), 0.03),
    ];
    let rois = rois(8);
    let (mut plans, mut cells_moving, mut cells_static, mut worst) = (0, 0usize, 0usize, 0.0f64);
    for (r, roi) in rois.iter().enumerate() {
        for (g, (gimbal, exposure)) in gimbals.iter().enumerate() {
            let still = answer(&request(roi, [0.0, 0.0], gimbal.clone(), *exposure)).unwrap();
            for speed in [20.0, 50.0, 80.0] {
                for dir_deg in [0.0f64, 20.0, 110.0, 245.0] {
                    let (s, c) = dir_deg.to_radians().sin_cos();
                    let v = [speed * s, speed * c];
                    let a =
                        answer(&request(roi, v, gimbal.clone(), *exposure)).unwrap_or_else(|e| panic!("roi {r} gimbal {g} v {v:?}: {e}"));
                    assert!(a.metrics.coverage_rate >= 1.0 - 1e-9, "roi {r} gimbal {g} v {v:?}: CR {}", a.metrics.coverage_rate);
                    // Each footprint is the real sensor's from the cell's own platform_m.
                    let cam = Camera::table1();
                    for cell in &a.cells {
                        let p = cell.platform_m.unwrap();
                        let t = cell.time_s.unwrap();
                        assert!((p[0] - v[0] * t).abs() < 1e-6 && (p[1] - v[1] * t).abs() < 1e-6);
                        let pf = Platform { position: p, altitude: 5000.0, heading: 20f64.to_radians() };
                        let fp = pf
                            .footprint(&cam, Orientation { pitch: cell.pitch_deg.to_radians(), roll: cell.roll_deg.unwrap().to_radians() })
                            .unwrap();
                        for (x, y) in fp.iter().zip(cell.footprint_m.as_ref().unwrap()) {
                            assert!((x[0] - y[0]).abs() < 1e-6 && (x[1] - y[1]).abs() < 1e-6);
                        }
                    }
                    plans += 1;
                    cells_moving += a.cells.len();
                    cells_static += still.cells.len();
                    worst = worst.max(a.cells.len() as f64 / still.cells.len() as f64);
                }
            }
        }
    }
    eprintln!(
        "{plans} moving plans complete; cells {:.3} x the static plans on average, worst {worst:.2} x",
        cells_moving as f64 / cells_static as f64
    );
}

/// The feature is needed: the static plan's stares flown at speed (same
/// angles, same order and schedule, the platform moving) leave gaps.
#[test]
fn the_static_plan_flown_at_speed_leaves_gaps() {
    let gimbal = json!({"max_rate_deg_s": [60.0, 60.0], "max_accel_deg_s2": [200.0, 200.0], "settle_s": 0.02});
    let mut gaps = 0;
    let rois = rois(6);
    for roi in &rois {
        let still = answer(&request(roi, [0.0, 0.0], gimbal.clone(), 0.01)).unwrap();
        let v = [60.0 * 20f64.to_radians().sin(), 60.0 * 20f64.to_radians().cos()];
        let cam = Camera::table1();
        let flown: Vec<[[f64; 2]; 4]> = still
            .cells
            .iter()
            .map(|c| {
                let t = c.time_s.unwrap();
                let pf = Platform { position: [v[0] * t, v[1] * t], altitude: 5000.0, heading: 20f64.to_radians() };
                pf.footprint(&cam, Orientation { pitch: c.pitch_deg.to_radians(), roll: c.roll_deg.unwrap().to_radians() }).unwrap()
            })
            .collect();
        let roi = stepstare::geometry::validate_roi(roi).unwrap();
        let cr = stepstare::metrics::coverage_rate_of(&roi, &flown);
        if cr < 1.0 - 1e-6 {
            gaps += 1;
        }
        let _: &Roi = &roi;
    }
    assert!(gaps * 2 > rois.len(), "only {gaps} of {} static plans left gaps at 60 m/s", rois.len());
}

/// The picture of a moving plan draws the platform's track; a static one none.
#[test]
fn pictures_show_the_track_of_a_moving_platform() {
    let roi = RoiShape::Circle { center: [1200.0, -300.0], radius: 900.0 };
    let gimbal = json!({"max_rate_deg_s": [60.0, 60.0]});
    for (v, track) in [([20.0, 55.0], true), ([0.0, 0.0], false)] {
        let (planned, _) = plan_body(&request(&roi, v, gimbal.clone(), 0.01)).unwrap();
        let svg = svg::render(&planned).unwrap();
        assert_eq!(svg.contains("id=\"track\""), track, "{v:?}");
    }
}
