//! Property tests over random ROIs drawn as in the paper's Sec. 5.1: the
//! complete methods cover every ROI (exact clipping), and the mean cell
//! counts order as in the paper's Fig. 12.

use stepstare::coverage::{Method, PlanOptions, Scene, plan};
use stepstare::dataset::RoiSampler;
use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};
use stepstare::metrics::coverage_rate;

const N: usize = 2000;

/// AHG and its three ablations, in Fig. 12's order (the baselines have
/// their own tests in tests/baselines.rs).
const GRID: [Method; 4] = [Method::Ahg, Method::GridFill, Method::ShgFill, Method::GridDco];

fn scene(roi: &RoiShape) -> Scene {
    stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), roi)
        .expect("sampled ROIs are valid")
}

fn run(kind: &str, seed: u64, draw: fn(&mut RoiSampler) -> RoiShape) {
    let mut sampler = RoiSampler::table1(seed);
    let opts = PlanOptions::default();
    let mut totals = [0usize; 4];
    // The paper's dataset keeps samples with 6..=15 AHG cells (Sec. 5.1);
    // Fig. 12's ordering is stated for those.
    let mut paper = [0usize; 4];
    let mut paper_n = 0usize;
    let mut complete_fill = 0usize;
    let mut worst = [1.0f64; 4];
    for i in 0..N {
        let roi = draw(&mut sampler);
        let sc = scene(&roi);
        let mut counts = [0usize; 4];
        for (k, m) in GRID.iter().enumerate() {
            let cov = plan(*m, &sc, &opts).unwrap_or_else(|e| panic!("{kind} #{i} {m:?}: {e}"));
            totals[k] += cov.cells.len();
            counts[k] = cov.cells.len();
            let cr = coverage_rate(&sc, &cov);
            worst[k] = worst[k].min(cr);
            if *m == Method::GridFill {
                complete_fill += usize::from(cr >= 1.0 - 1e-9);
            } else {
                assert!(cr >= 1.0 - 1e-9, "{kind} #{i} {m:?}: coverage {cr} for {roi:?}");
            }
        }
        if (6..=15).contains(&counts[0]) {
            paper_n += 1;
            for k in 0..4 {
                paper[k] += counts[k];
            }
        }
    }
    let mean: Vec<f64> = totals.iter().map(|&t| t as f64 / N as f64).collect();
    eprintln!(
        "{kind}: mean cells ahg {:.3}, grid_fill {:.3}, shg_fill {:.3}, grid_dco {:.3}; grid_fill complete on {:.1}%; worst CR {:?}",
        mean[0],
        mean[1],
        mean[2],
        mean[3],
        100.0 * complete_fill as f64 / N as f64,
        worst
    );
    let pm: Vec<f64> = paper.iter().map(|&t| t as f64 / paper_n as f64).collect();
    eprintln!(
        "{kind}, the {paper_n} samples with 6..=15 AHG cells: mean cells ahg {:.3}, grid_fill {:.3}, shg_fill {:.3}, grid_dco {:.3}",
        pm[0], pm[1], pm[2], pm[3]
    );
    assert!(paper_n >= 200, "{kind}: too few paper-sized samples ({paper_n})");
    let [ahg, grid_fill, shg_fill, grid_dco] = [pm[0], pm[1], pm[2], pm[3]];
    assert!(ahg <= grid_dco, "{kind}: ahg {ahg} > grid_dco {grid_dco}");
    assert!(grid_dco < shg_fill, "{kind}: grid_dco {grid_dco} >= shg_fill {shg_fill}");
    assert!(shg_fill <= grid_fill, "{kind}: shg_fill {shg_fill} > grid_fill {grid_fill}");
}

#[test]
fn circles_are_covered() {
    run("circles", 20240604, RoiSampler::circle);
}

#[test]
fn polygons_are_covered() {
    run("polygons", 20240605, RoiSampler::polygon);
}
