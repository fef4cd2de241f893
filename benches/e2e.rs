//! One plan request end to end without HTTP: JSON decode, validation,
//! coverage, path, answer assembly (with the coverage rate by clipping)
//! and JSON encode.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stepstare::api;
use stepstare::budget::Budget;
use stepstare::planner::Limits;

/// What the service does with a body: parse, convert, plan, render.
fn answer(body: &str, limits: &Limits) -> String {
    let req = api::parse_plan_request(black_box(body)).unwrap();
    let (planned, output) = api::plan(&req, req.profile.as_ref().unwrap(), None, limits, &Budget::unlimited()).unwrap();
    api::render(&planned, &output).unwrap().body
}

fn request(roi: &str, path: &str) -> String {
    format!(
        r#"{{"profile": {{"camera": {{"focal_length_mm": 50, "pixel_size_um": 12, "pixels_x": 640, "pixels_y": 480}}, "resolution_threshold_m": 2}},
            "platform": {{"altitude_m": 5000, "heading_deg": 20}}, "roi": {roi}, "method": "ahg", "path": "{path}"}}"#
    )
}

fn bench(c: &mut Criterion) {
    let limits = Limits::default();
    let circle = r#"{"type": "circle", "center_m": [1200, -300], "radius_m": 900}"#;
    let polygon = r#"{"type": "polygon", "vertices_m": [[-1500, -1000], [2500, -800], [2000, 1800], [-1200, 1500]]}"#;
    let mut g = c.benchmark_group("e2e");
    for (kind, roi) in [("circle", circle), ("polygon", polygon)] {
        for path in ["none", "tour"] {
            let body = request(roi, path);
            g.bench_with_input(BenchmarkId::new(kind, path), &body, |b, body| b.iter(|| black_box(answer(body, &limits))));
        }
    }
    // The circle flown at 60 m/s along the heading with a 60 deg/s gimbal:
    // coverage, schedule, tour and aiming (docs/geometry.md, "Time").
    let moving = r#"{"profile": {"camera": {"focal_length_mm": 50, "pixel_size_um": 12, "pixels_x": 640, "pixels_y": 480, "exposure_s": 0.01},
                     "gimbal": {"max_rate_deg_s": [60, 60], "max_accel_deg_s2": [200, 200], "settle_s": 0.02}, "resolution_threshold_m": 2},
                     "platform": {"altitude_m": 5000, "heading_deg": 20, "velocity_m_s": [20.52, 56.38]},
                     "roi": {"type": "circle", "center_m": [1200, -300], "radius_m": 900}, "path": "tour"}"#;
    g.bench_function(BenchmarkId::new("circle", "tour moving 60 m/s"), |b| b.iter(|| black_box(answer(moving, &limits))));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
