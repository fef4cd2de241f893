//! Big plans, stage by stage, across sizes: how each stage's time grows
//! with the cells (issue "Big plans in time"). Two series:
//!
//! - narrow sensor: the paper's circle (radius 900 m, centre [1200, −300],
//!   5000 m, heading 20°, Table 1 camera, 2 m resolution threshold) with
//!   the sensor narrowed to a few pixels across: long thin footprints;
//! - long lens: the Table 1 sensor behind a longer lens on a 2.5 km circle
//!   2.2 km from nadir (no resolution threshold): small footprints.
//!
//! Stages: `coverage` (validation, the estimate and AHG: `planner::prepare`
//! then the cells), `coverage_rate` (the footprints' exact coverage rate),
//! `tour` (the heuristic tour through the cells, Chebyshev cost), and the
//! whole plan without a path (`plan`) and with a tour (`plan_tour`).
//! After the runs, the medians are read back from criterion's files and
//! printed as a table with each stage's exponent, the slope of a
//! least-squares fit of log time on log cells.

use criterion::{BenchmarkId, Criterion};
use std::hint::black_box;
use std::time::Duration;
use stepstare::budget::Budget;
use stepstare::geometry::{Camera, Platform, RoiShape};
use stepstare::metrics::{coverage_rate_of, footprints};
use stepstare::path::{Chebyshev, PathKind, TourOptions, solve};
use stepstare::planner::{Equipment, Limits, Request, plan, prepare};

/// A request of the narrow-sensor series: `pixels_x` across, the circle's
/// radius.
fn narrow(pixels_x: u32, radius: f64) -> Request {
    let equipment = Equipment { camera: Camera { pixels_x, ..Camera::table1() }, ..Equipment::table1() };
    Request::new(equipment, Platform::table1(), RoiShape::Circle { center: [1200.0, -300.0], radius })
}

/// A request of the long-lens series: focal length in millimetres.
fn long_lens(focal_length_mm: f64) -> Request {
    let equipment = Equipment::camera(Camera { focal_length: focal_length_mm / 1e3, ..Camera::table1() });
    Request::new(equipment, Platform::table1(), RoiShape::Circle { center: [2200.0, 0.0], radius: 2500.0 })
}

/// The series: name and requests, about 100, 300, 1000, 3000 and 5000
/// cells (the narrow sensor's AHG count jumps from about 4000 to over the
/// 5000-cell cap between one pixel and the next, so its largest is 4034).
fn series() -> Vec<(&'static str, Vec<Request>)> {
    vec![
        ("narrow", vec![narrow(56, 900.0), narrow(18, 900.0), narrow(6, 900.0), narrow(2, 900.0), narrow(1, 895.0)]),
        ("long_lens", [80.0, 150.0, 270.0, 490.0, 620.0].into_iter().map(long_lens).collect()),
    ]
}

const STAGES: [&str; 5] = ["coverage", "coverage_rate", "tour", "plan", "plan_tour"];

fn main() {
    let mut c = Criterion::default().configure_from_args().sample_size(10).warm_up_time(Duration::from_millis(500));
    let limits = Limits::default();
    let budget = Budget::unlimited();
    let mut sizes: Vec<(&str, usize)> = Vec::new();
    for (name, requests) in series() {
        let mut g = c.benchmark_group(format!("big/{name}"));
        g.measurement_time(Duration::from_secs(3));
        for req in requests {
            let planned = plan(&req, &limits, &budget).expect("plans");
            let n = planned.coverage.cells.len();
            sizes.push((name, n));
            let fps = footprints(&planned.scene, &planned.coverage);
            let tour = Request { path: PathKind::Tour, ..req.clone() };
            g.bench_with_input(BenchmarkId::new("coverage", n), &req, |b, req| {
                b.iter(|| black_box(prepare(black_box(req), &limits).expect("prepares")))
            });
            g.bench_with_input(BenchmarkId::new("coverage_rate", n), &fps, |b, fps| {
                b.iter(|| black_box(coverage_rate_of(planned.scene.roi(), black_box(fps))))
            });
            g.bench_with_input(BenchmarkId::new("tour", n), &planned.coverage.cells, |b, cells| {
                b.iter(|| black_box(solve(PathKind::Tour, black_box(cells), &Chebyshev, &TourOptions::default(), &budget)))
            });
            g.bench_with_input(BenchmarkId::new("plan", n), &req, |b, req| b.iter(|| black_box(plan(black_box(req), &limits, &budget))));
            g.bench_with_input(BenchmarkId::new("plan_tour", n), &tour, |b, req| {
                b.iter(|| black_box(plan(black_box(req), &limits, &budget)))
            });
        }
        g.finish();
    }
    c.final_summary();
    summary(&sizes);
}

/// The medians criterion wrote (nanoseconds), as a table per series with
/// each stage's log–log slope; nothing when the files are missing (a
/// filtered run).
fn summary(sizes: &[(&str, usize)]) {
    let dir = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| std::path::PathBuf::from("target"), Into::into).join("criterion");
    let median = |group: &str, stage: &str, n: usize| -> Option<f64> {
        let path = dir.join(format!("big_{group}")).join(stage).join(n.to_string()).join("new/estimates.json");
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
        v["median"]["point_estimate"].as_f64()
    };
    for group in ["narrow", "long_lens"] {
        let ns: Vec<usize> = sizes.iter().filter(|(g, _)| *g == group).map(|(_, n)| *n).collect();
        println!("\n{group}: median ms per stage\n\n| cells | {} |\n|---|{}", STAGES.join(" | "), "---|".repeat(STAGES.len()));
        let mut columns: Vec<Vec<(f64, f64)>> = vec![Vec::new(); STAGES.len()];
        for &n in &ns {
            let row: Vec<String> = STAGES
                .iter()
                .enumerate()
                .map(|(k, stage)| match median(group, stage, n) {
                    Some(t) => {
                        columns[k].push(((n as f64).ln(), t.ln()));
                        format!("{:.3}", t / 1e6)
                    }
                    None => "–".into(),
                })
                .collect();
            println!("| {n} | {} |", row.join(" | "));
        }
        let slopes: Vec<String> = columns.iter().map(|pts| slope(pts).map_or("–".into(), |s| format!("{s:.2}"))).collect();
        println!("| exponent | {} |", slopes.join(" | "));
    }
}

/// Least-squares slope of `y` on `x`.
fn slope(pts: &[(f64, f64)]) -> Option<f64> {
    let n = pts.len() as f64;
    if pts.len() < 2 {
        return None;
    }
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}
