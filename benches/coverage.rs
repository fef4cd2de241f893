//! Coverage planning per ROI on paper-sized ROIs (Sec. 5.1: Table 1 camera,
//! h = 5000 m, heading 20°, 6..=15 AHG cells). One iteration validates the
//! scene (including the meridional caliper) and plans one ROI.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use stepstare::coverage::{Method, PlanOptions, Scene, plan};
use stepstare::dataset::RoiSampler;
use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};

fn scene(roi: &RoiShape) -> Result<Scene, stepstare::coverage::PlanError> {
    Scene::new(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), roi)
}

fn paper_sized(seed: u64, draw: fn(&mut RoiSampler) -> RoiShape, n: usize) -> Vec<RoiShape> {
    let mut s = RoiSampler::table1(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let roi = draw(&mut s);
        let cells = plan(Method::Ahg, &scene(&roi).unwrap(), &PlanOptions::default()).unwrap().cells.len();
        if (6..=15).contains(&cells) {
            out.push(roi);
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let sets = [("circle", paper_sized(1, RoiSampler::circle, 200)), ("polygon", paper_sized(2, RoiSampler::polygon, 200))];
    let opts = PlanOptions::default();
    let mut g = c.benchmark_group("coverage");
    for method in Method::ALL {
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

criterion_group!(benches, bench);
criterion_main!(benches);
