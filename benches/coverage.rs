//! Coverage planning per ROI on the reproduction dataset (Sec. 5.1: Table 1
//! camera, h = 5000 m, heading 20°, 6..=15 AHG cells, seed 1, 20 per group
//! and type). One iteration validates the scene (including the meridional
//! caliper) and plans one ROI, cycling through the 200 ROIs of a type. PSO
//! takes tenths of a second per ROI and `fewest_cells` tens of
//! milliseconds, so they get criterion's smallest sample.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stepstare::coverage::{Method, PlanOptions, Scene, plan};
use stepstare::dataset::{RoiKind, generate};
use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};

fn scene(roi: &RoiShape) -> Result<Scene, stepstare::coverage::PlanError> {
    stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), roi)
}

fn bench(c: &mut Criterion) {
    let data = generate(1, 20).expect("the dataset fills");
    // Round-robin over the groups, so that any prefix of the cycle (all a
    // slow method's few samples reach) holds every size alike.
    let sets: Vec<(&str, Vec<RoiShape>)> = RoiKind::ALL
        .iter()
        .map(|&k| {
            let mut of_kind: Vec<_> = data.iter().filter(|s| s.kind == k).collect();
            of_kind.sort_by_key(|s| (s.id % 20, s.group));
            (k.name(), of_kind.into_iter().map(|s| s.roi.clone()).collect())
        })
        .collect();
    let opts = PlanOptions::default();
    let mut g = c.benchmark_group("coverage");
    for method in Method::ALL {
        if matches!(method, Method::Pso | Method::FewestCells) {
            g.sample_size(10);
        }
        for (kind, rois) in &sets {
            g.bench_with_input(BenchmarkId::new(method.name(), kind), rois, |b, rois| {
                let mut i = 0;
                b.iter(|| {
                    let roi = &rois[i % rois.len()];
                    i += 1;
                    let sc = scene(black_box(roi)).unwrap();
                    black_box(plan(method, &sc, &opts).unwrap())
                })
            });
        }
    }
    g.finish();
}

/// AHG on generated regions (concave, holes, several parts) of at most 30
/// cells, per family and over all of them (issue target: median ≤ 50 µs).
fn regions(c: &mut Criterion) {
    use stepstare::dataset::regions::{Family, generate};
    let opts = PlanOptions::default();
    let small: Vec<(Family, RoiShape)> = generate(3, 60)
        .into_iter()
        .filter(|(_, roi)| scene(roi).ok().and_then(|sc| plan(Method::Ahg, &sc, &opts).ok()).is_some_and(|cov| cov.cells.len() <= 30))
        .collect();
    let mut g = c.benchmark_group("regions");
    let mut sets: Vec<(String, Vec<RoiShape>)> = Family::ALL
        .iter()
        .map(|&f| (format!("{f:?}").to_lowercase(), small.iter().filter(|(g, _)| *g == f).map(|(_, r)| r.clone()).collect()))
        .collect();
    sets.push(("all".to_string(), small.iter().map(|(_, r)| r.clone()).collect()));
    for (name, rois) in &sets {
        if rois.is_empty() {
            continue;
        }
        g.bench_with_input(BenchmarkId::new("ahg", name), rois, |b, rois| {
            let mut i = 0;
            b.iter(|| {
                let roi = &rois[i % rois.len()];
                i += 1;
                let sc = scene(black_box(roi)).unwrap();
                black_box(plan(Method::Ahg, &sc, &opts).unwrap())
            })
        });
    }
    g.finish();
}

/// The exact coverage rate of AHG's complete plans on the dataset's
/// circles and polygons and on generated regions, as a plan answer pays
/// it (the clipper built, then the rate): by convex pieces, and by geo's
/// boolean operations for comparison (issue target: ≤ 10 µs).
fn coverage_rate(c: &mut Criterion) {
    use stepstare::dataset::regions::generate as regions;
    use stepstare::geometry::RoiClipper;
    use stepstare::metrics::footprints;
    let data = generate(1, 20).expect("the dataset fills");
    let opts = PlanOptions::default();
    let plans = |rois: Vec<RoiShape>| -> Vec<(stepstare::geometry::Roi, Vec<[[f64; 2]; 4]>)> {
        rois.iter()
            .map(|roi| {
                let sc = scene(roi).unwrap();
                let cov = plan(Method::Ahg, &sc, &opts).unwrap();
                (sc.roi().clone(), footprints(&sc, &cov))
            })
            .collect()
    };
    let mut sets = Vec::new();
    for k in RoiKind::ALL {
        sets.push((k.name().to_string(), plans(data.iter().filter(|s| s.kind == k).map(|s| s.roi.clone()).collect())));
    }
    sets.push(("regions".to_string(), plans(regions(3, 20).into_iter().map(|(_, r)| r).collect())));
    let mut g = c.benchmark_group("coverage_rate");
    for (name, set) in &sets {
        for (how, boolean) in [("pieces", false), ("boolean", true)] {
            g.bench_with_input(BenchmarkId::new(how, name), set, |b, set| {
                let mut i = 0;
                b.iter(|| {
                    let (roi, fps) = &set[i % set.len()];
                    i += 1;
                    let clipper = RoiClipper::new(black_box(roi));
                    black_box(if boolean { clipper.coverage_rate_boolean(fps) } else { clipper.coverage_rate(fps) })
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench, regions, coverage_rate);
criterion_main!(benches);
