//! Gimbal kinds (issue "Every gimbal"): AHG's planning time and cells per
//! kind on the reproduction dataset's ROIs, the whole plan without a path
//! (`planner::plan`: validation, the estimate, the cells, the footprints
//! and their exact coverage rate).
//!
//! Criterion times each kind over the same 80 ROIs (one iteration plans
//! all of them); afterwards the medians are read back and printed with each
//! kind's ratio to `roll_pitch`, and a table of cells per kind by the ROI's
//! distance from the nadir point, with every plan's coverage rate checked,
//! and each kind's `fewest_cells` and `grid_fill` cells beside AHG's.

use criterion::Criterion;
use std::hint::black_box;
use std::time::Duration;
use stepstare::budget::Budget;
use stepstare::coverage::Method;
use stepstare::dataset::{Sample, generate};
use stepstare::geometry::{GimbalKind, Platform, RoiShape};
use stepstare::planner::{Equipment, Limits, Request, plan};

const KINDS: [GimbalKind; 3] = [GimbalKind::RollPitch, GimbalKind::PitchRoll, GimbalKind::YawPitch];

fn request(kind: GimbalKind, roi: &RoiShape) -> Request {
    let equipment = Equipment { kind, ..Equipment::table1() };
    Request::new(equipment, Platform::table1(), roi.clone())
}

/// The distance from the nadir point to the ROI's centre, metres.
fn distance(s: &Sample) -> f64 {
    let c = match &s.roi {
        RoiShape::Circle { center, .. } => *center,
        RoiShape::Polygon { vertices, .. } => {
            let n = vertices.len() as f64;
            [vertices.iter().map(|v| v[0]).sum::<f64>() / n, vertices.iter().map(|v| v[1]).sum::<f64>() / n]
        }
        RoiShape::MultiPolygon { .. } => unreachable!("the dataset has none"),
    };
    c[0].hypot(c[1])
}

fn main() {
    let data = generate(5, 4).expect("the dataset fills");
    let limits = Limits::default();
    let budget = Budget::unlimited();
    let mut c = Criterion::default().configure_from_args().sample_size(20).warm_up_time(Duration::from_millis(500));
    let mut g = c.benchmark_group("kinds");
    g.measurement_time(Duration::from_secs(4));
    for kind in KINDS {
        let requests: Vec<Request> = data.iter().map(|s| request(kind, &s.roi)).collect();
        g.bench_function(kind.name(), |b| {
            b.iter(|| {
                for r in &requests {
                    black_box(plan(r, &limits, &budget).expect("plannable"));
                }
            })
        });
    }
    g.finish();
    c.final_summary();

    let median = |name: &str| -> Option<f64> {
        let path = format!("target/criterion/kinds/{name}/new/estimates.json");
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
        v["median"]["point_estimate"].as_f64()
    };
    let base = median("roll_pitch");
    println!("\n| kind | median for {} ROIs | per ROI | × roll_pitch |", data.len());
    println!("| --- | --- | --- | --- |");
    for kind in KINDS {
        if let (Some(m), Some(b)) = (median(kind.name()), base) {
            println!("| {} | {:.2} ms | {:.1} µs | {:.2} |", kind.name(), m / 1e6, m / 1e3 / data.len() as f64, m / b);
        }
    }
    // Cells per kind by the ROI's distance from the nadir point.
    let bins = [(0.0, 2000.0), (2000.0, 4000.0), (4000.0, 7000.0)];
    println!("\n| distance from nadir | ROIs | roll_pitch cells | pitch_roll × | yaw_pitch × | worst yaw_pitch × |");
    println!("| --- | --- | --- | --- | --- | --- |");
    let mut all = [0usize; 3];
    for (lo, hi) in bins {
        let inside: Vec<&Sample> = data.iter().filter(|s| (lo..hi).contains(&distance(s))).collect();
        let mut sums = [0usize; 3];
        let mut worst: f64 = 0.0;
        for s in &inside {
            let mut n = [0usize; 3];
            for (k, kind) in KINDS.iter().enumerate() {
                let p = plan(&request(*kind, &s.roi), &limits, &budget).expect("plannable");
                assert!(p.coverage_rate >= 1.0 - 1e-9, "#{} {}: CR {}", s.id, kind.name(), p.coverage_rate);
                n[k] = p.coverage.cells.len();
                sums[k] += n[k];
                all[k] += n[k];
            }
            worst = worst.max(n[2] as f64 / n[0] as f64);
        }
        let r = |k: usize| sums[k] as f64 / sums[0].max(1) as f64;
        println!("| {:.0}–{:.0} km | {} | {} | {:.3} | {:.3} | {:.2} |", lo / 1e3, hi / 1e3, inside.len(), sums[0], r(1), r(2), worst);
    }
    let r = |k: usize| all[k] as f64 / all[0] as f64;
    println!("| all | {} | {} | {:.3} | {:.3} | |", data.len(), all[0], r(1), r(2));

    // Each kind's own methods: fewest_cells (a proven cover, checked
    // here) and the grid_fill ablation against AHG, cells in all.
    println!("\n| kind | ahg cells | fewest_cells | grid_fill | ROIs with grid_fill < ahg |");
    println!("| --- | --- | --- | --- | --- |");
    for kind in KINDS {
        let mut sums = [0usize; 3];
        let mut fewer = 0;
        for s in &data {
            let mut n = [0usize; 3];
            for (k, method) in [Method::Ahg, Method::FewestCells, Method::GridFill].into_iter().enumerate() {
                let req = Request { method, ..request(kind, &s.roi) };
                let p = plan(&req, &limits, &budget).expect("plannable");
                if method != Method::GridFill {
                    assert!(p.coverage_rate >= 1.0 - 1e-9, "#{} {} {}: CR {}", s.id, kind.name(), method.name(), p.coverage_rate);
                }
                n[k] = p.coverage.cells.len();
                sums[k] += n[k];
            }
            fewer += usize::from(n[2] < n[0]);
        }
        println!("| {} | {} | {} | {} | {fewer} |", kind.name(), sums[0], sums[1], sums[2]);
    }
}
