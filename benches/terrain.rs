//! Plans on a terrain (issue "Real ground"): a synthetic 25 m DEM in
//! longitude and latitude (15 km square at 46° N, rolling hills and a
//! ridge, 260 m of relief and more), the 12 cases of the reproduction's
//! terrain table (`stepstare::experiment::terrain::cases`: ROIs of 1 and 2
//! km across, 1.5 and 3 km off nadir, from 2.5, 4 and 6 km above the datum). Each
//! case is one criterion benchmark of the whole plan (AHG and a tour);
//! afterwards a table gives per case the cells on the terrain, the cells
//! of the flat plan at the ROI's mean height (the paper's ground), the
//! hidden share, the share of the visible ROI that the flat plan's stares
//! see when flown over the terrain (sampled every 12.5 m), and criterion's
//! median, then the median and the largest of the medians; and the same
//! for the plans of a platform flying at 60 m/s along its heading (their
//! own criterion group, `terrain/moving`), each stare tested from where it
//! is taken; and the cells of `fewest_cells` on the terrain (planned once,
//! not timed by criterion: its search runs for up to a second), tested the
//! same way.

use criterion::{BenchmarkId, Criterion};
use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;
use stepstare::budget::Budget;
use stepstare::coverage::Cell;
use stepstare::coverage::Method;
use stepstare::experiment::terrain::{cases, seen_share, stares};
use stepstare::geometry::Roi;
use stepstare::planner::{Limits, plan};
use stepstare::terrain::HeightGrid;

const LAT0: f64 = 46.0;
const LON0: f64 = 7.5;
const SPACING_M: f64 = 25.0;
const SAMPLES: usize = 601;

fn heights(x: f64, y: f64) -> f64 {
    let ridge = 180.0 * (-((x - 0.3 * y - 2600.0) / 150.0).powi(2)).exp();
    800.0 + 130.0 * (x / 900.0).sin() * (y / 650.0).cos() + 50.0 * ((x - 0.6 * y) / 260.0).sin() + ridge
}

/// The DEM: samples 25 m apart around (LON0, LAT0), the platform's nadir.
fn dem() -> Arc<HeightGrid> {
    let dlat = SPACING_M / 111_132.0;
    let dlon = SPACING_M / (111_320.0 * LAT0.to_radians().cos());
    let half = (SAMPLES / 2) as f64;
    let rows: Vec<Vec<f64>> = (0..SAMPLES)
        .map(|j| (0..SAMPLES).map(|i| heights((i as f64 - half) * SPACING_M, (j as f64 - half) * SPACING_M)).collect())
        .collect();
    Arc::new(HeightGrid::new([LON0 - half * dlon, LAT0 - half * dlat], [dlon, dlat], &rows).unwrap())
}

fn main() {
    let mut c = Criterion::default().configure_from_args().sample_size(20).warm_up_time(Duration::from_millis(300));
    let (limits, budget) = (Limits::default(), Budget::unlimited());
    let grid = dem();
    let cases = cases(&grid, [LON0, LAT0]).expect("the cases lie on the DEM");
    let mut g = c.benchmark_group("terrain");
    g.measurement_time(Duration::from_secs(2));
    for case in &cases {
        g.bench_with_input(BenchmarkId::new("plan", &case.name), &case.terrain, |b, req| {
            b.iter(|| black_box(plan(black_box(req), &limits, &budget).expect("plans")))
        });
        g.bench_with_input(BenchmarkId::new("moving", &case.name), &case.moving, |b, req| {
            b.iter(|| black_box(plan(black_box(req), &limits, &budget).expect("plans")))
        });
    }
    g.finish();
    c.final_summary();
    let dir = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| std::path::PathBuf::from("target"), Into::into).join("criterion");
    let median = |group: &str, name: &str| -> Option<f64> {
        let path = dir.join("terrain").join(group).join(name).join("new/estimates.json");
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
        v["median"]["point_estimate"].as_f64()
    };
    println!(
        "\n| case | cells on terrain | cells flat at mean height | ratio | hidden | flat plan sees of the visible ROI | terrain plan sees | boundary vertices | median ms | cells moving | moving plan sees | moving median ms | fewest_cells cells | fewest_cells sees |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let (mut worst_flat, mut flat_sum) = (1.0f64, 0.0);
    let (mut medians, mut ratios) = (Vec::new(), Vec::new());
    let (mut moving_medians, mut moving_ratios, mut moving_worst) = (Vec::new(), Vec::new(), 1.0f64);
    let (mut fewest_ratios, mut fewest_worst) = (Vec::new(), 1.0f64);
    for case in &cases {
        let t = plan(&case.terrain, &limits, &budget).expect("plans");
        let f = plan(&case.flat, &limits, &budget).expect("plans");
        let facts = t.terrain.as_ref().expect("terrain facts");
        let ratio = t.coverage.cells.len() as f64 / f.coverage.cells.len() as f64;
        ratios.push(ratio);
        let m = median("plan", &case.name);
        if let Some(m) = m {
            medians.push(m / 1e6);
        }
        let camera = facts.camera;
        let flown: Vec<(Cell, [f64; 3])> = f.coverage.cells.iter().map(|&c| (c, camera)).collect();
        let (flat_sees, terrain_sees) = (seen_share(case, camera, &flown, 12.5), seen_share(case, camera, &stares(&t), 12.5));
        let mv = plan(&case.moving, &limits, &budget).expect("plans moving");
        let moving_sees = seen_share(case, camera, &stares(&mv), 12.5);
        moving_worst = moving_worst.min(moving_sees);
        moving_ratios.push(mv.coverage.cells.len() as f64 / t.coverage.cells.len() as f64);
        let fewest = stepstare::planner::Request { method: Method::FewestCells, ..case.terrain.clone() };
        let fw = plan(&fewest, &limits, &budget).expect("plans fewest_cells");
        let fewest_sees = seen_share(case, camera, &stares(&fw), 12.5);
        fewest_worst = fewest_worst.min(fewest_sees);
        fewest_ratios.push(fw.coverage.cells.len() as f64 / t.coverage.cells.len() as f64);
        let mm = median("moving", &case.name);
        if let Some(mm) = mm {
            moving_medians.push(mm / 1e6);
        }
        worst_flat = worst_flat.min(flat_sees);
        flat_sum += flat_sees;
        let vertices: usize = match t.scene.roi() {
            Roi::Polygon { vertices } => vertices.len(),
            Roi::Region(r) => r.rings().map(|ring| ring.len()).sum(),
            Roi::Circle { .. } => 0,
        };
        println!(
            "| {} | {} | {} | {ratio:.3} | {:.4} | {:.4} | {:.4} | {vertices} | {} | {} | {moving_sees:.4} | {} | {} | {fewest_sees:.4} |",
            case.name,
            t.coverage.cells.len(),
            f.coverage.cells.len(),
            facts.occluded_fraction,
            flat_sees,
            terrain_sees,
            m.map_or("–".into(), |m| format!("{:.2}", m / 1e6)),
            mv.coverage.cells.len(),
            mm.map_or("–".into(), |m| format!("{:.2}", m / 1e6)),
            fw.coverage.cells.len()
        );
    }
    medians.sort_by(f64::total_cmp);
    let mean_ratio = ratios.iter().sum::<f64>() / ratios.len() as f64;
    if let (Some(mid), Some(max)) = (medians.get(medians.len() / 2), medians.last()) {
        println!("\nmedian of the cases' medians {mid:.2} ms, largest {max:.2} ms; cells on terrain / flat: mean {mean_ratio:.3}");
    }
    println!(
        "flat plans flown over the terrain see {:.4} of the visible ROI on average, {worst_flat:.4} at worst",
        flat_sum / cases.len() as f64
    );
    moving_medians.sort_by(f64::total_cmp);
    if let (Some(mid), Some(max)) = (moving_medians.get(moving_medians.len() / 2), moving_medians.last()) {
        let r = moving_ratios.iter().sum::<f64>() / moving_ratios.len() as f64;
        println!(
            "moving at 60 m/s: median of medians {mid:.2} ms, largest {max:.2} ms; cells / at rest {r:.3}; sees {moving_worst:.4} at worst"
        );
    }
    let r = fewest_ratios.iter().sum::<f64>() / fewest_ratios.len() as f64;
    println!("fewest_cells on the terrain: {r:.3} × ahg's cells on average; sees {fewest_worst:.4} at worst");
}
