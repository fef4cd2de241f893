//! Rotation paths on AHG plans: paper sizes (6–15 cells, grouped by cell
//! count) and larger plans (about 50 and 200 cells).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Instant;
use stepstare::budget::Budget;
use stepstare::coverage::{Cell, Method, PlanOptions, Scene, plan};
use stepstare::dataset::RoiSampler;
use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};
use stepstare::path::{Chebyshev, CostMatrix, PathKind, TourOptions, boustrophedon, solve};

fn cells_of(roi: &RoiShape) -> Vec<Cell> {
    let sc = Scene::new(Camera::table1(), Platform::table1(), GimbalLimits::default(), None, roi).unwrap();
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

criterion_group!(benches, bench);
criterion_main!(benches);
