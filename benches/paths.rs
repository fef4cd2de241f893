//! Rotation paths on AHG plans: paper sizes (6–15 cells, grouped by cell
//! count), larger plans (about 50 and 200 cells), and the heuristic tour's
//! kicks (`serve --tour-kicks`) on the load test's regions.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Instant;
use stepstare::budget::Budget;
use stepstare::coverage::{Cell, Method, PlanOptions, plan};
use stepstare::dataset::RoiSampler;
use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};
use stepstare::path::{Chebyshev, CostMatrix, PathKind, TourOptions, boustrophedon, solve};

fn cells_of(roi: &RoiShape) -> Vec<Cell> {
    let sc = stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), None, roi).unwrap();
    plan(Method::Ahg, &sc, &PlanOptions::default()).unwrap().cells
}

/// Up to `per` AHG plans with exactly `n` cells, circles and polygons alternately.
fn plans_with(n: usize, per: usize) -> Vec<Vec<Cell>> {
    let mut s = RoiSampler::table1(n as u64);
    let mut out = Vec::new();
    for k in 0..20_000 {
        let roi = if k % 2 == 0 { s.circle() } else { s.polygon() };
        let cells = cells_of(&roi);
        if cells.len() == n {
            out.push(cells);
            if out.len() == per {
                break;
            }
        }
    }
    out
}

/// An AHG plan of a circle around the nadir point with about `target` cells.
fn plan_near(target: usize) -> Vec<Cell> {
    let mut r = 500.0;
    loop {
        let cells = cells_of(&RoiShape::Circle { center: [0.0, 0.0], radius: r });
        if cells.len() >= target {
            return cells;
        }
        r *= 1.05;
    }
}

fn bench(c: &mut Criterion) {
    let opts = TourOptions::default();
    let mut g = c.benchmark_group("tour_exact");
    for n in 6..=15 {
        let plans = plans_with(n, 40);
        // Per-instance times (best of 20 runs each): the median and the worst
        // instance, which criterion's averages over the set do not show.
        let mut per: Vec<f64> = plans
            .iter()
            .map(|p| {
                (0..20)
                    .map(|_| {
                        let t = Instant::now();
                        let _ = black_box(solve(PathKind::Tour, p, &Chebyshev, &opts, &Budget::unlimited()));
                        t.elapsed().as_secs_f64() * 1e6
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        per.sort_by(f64::total_cmp);
        eprintln!("tour n = {n}: {} plans, per-plan median {:.1} us, worst {:.1} us", per.len(), per[per.len() / 2], per[per.len() - 1]);
        g.bench_with_input(BenchmarkId::from_parameter(n), &plans, |b, plans| {
            let mut i = 0;
            b.iter(|| {
                i += 1;
                black_box(solve(PathKind::Tour, &plans[i % plans.len()], &Chebyshev, &opts, &Budget::unlimited()))
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("large");
    for target in [50, 200] {
        let cells = plan_near(target);
        let p = solve(PathKind::Tour, &cells, &Chebyshev, &opts, &Budget::unlimited()).unwrap().unwrap();
        let lb = p.lower_bound.unwrap();
        eprintln!(
            "{} cells: heuristic tour {:.4} rad, lower bound {:.4} rad, gap {:.2} %",
            cells.len(),
            p.length,
            lb,
            100.0 * (p.length - lb) / lb
        );
        g.bench_function(BenchmarkId::new("tour", cells.len()), |b| {
            b.iter(|| black_box(solve(PathKind::Tour, black_box(&cells), &Chebyshev, &opts, &Budget::unlimited())))
        });
        g.bench_function(BenchmarkId::new("boustrophedon", cells.len()), |b| {
            b.iter(|| black_box(boustrophedon(black_box(&cells), &CostMatrix::new(&cells, &Chebyshev))))
        });
    }
    g.finish();
}

/// The load test's region plans (`load/`: L/U/comb, holed and star
/// regions of 6..=30 AHG cells, seed 20261215) beyond the exact range.
fn load_test_regions() -> Vec<Vec<Cell>> {
    use stepstare::dataset::regions::{Family, with_ahg_cells};
    let sample = with_ahg_cells(20261215, &[Family::Lucomb, Family::Holes, Family::Star], 60, 6..=30);
    sample.into_iter().map(|(_, cov)| cov.cells).filter(|cells| cells.len() > TourOptions::default().exact_max).collect()
}

/// Tour length against time for the heuristic's kicks: the total length
/// over the load test's big regions (and its excess over 100 kicks), the
/// mean gap to the Held–Karp bound, and criterion's time per tour.
fn kicks(c: &mut Criterion) {
    let regions = load_test_regions();
    let total = |kicks: usize| {
        let opts = TourOptions { kicks, ..TourOptions::default() };
        let paths: Vec<_> =
            regions.iter().map(|r| solve(PathKind::Tour, r, &Chebyshev, &opts, &Budget::unlimited()).unwrap().unwrap()).collect();
        let length: f64 = paths.iter().map(|p| p.length).sum();
        let gap = paths.iter().map(|p| p.length / p.lower_bound.unwrap() - 1.0).sum::<f64>() / paths.len() as f64;
        (length, gap)
    };
    let (reference, _) = total(TourOptions::default().kicks);
    let mut g = c.benchmark_group("kicks");
    for kicks in [100, 50, 20, 0] {
        let (length, gap) = total(kicks);
        eprintln!(
            "kicks {kicks}: {} regions over 16 cells, total tour {length:.4} rad ({:+.3} % against 100 kicks), mean gap to the bound {:.2} %",
            regions.len(),
            100.0 * (length / reference - 1.0),
            100.0 * gap
        );
        let opts = TourOptions { kicks, ..TourOptions::default() };
        let mut i = 0;
        g.bench_function(BenchmarkId::from_parameter(kicks), |b| {
            b.iter(|| {
                i += 1;
                black_box(solve(PathKind::Tour, &regions[i % regions.len()], &Chebyshev, &opts, &Budget::unlimited()))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench, kicks);
criterion_main!(benches);
