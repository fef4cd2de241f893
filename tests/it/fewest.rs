//! `fewest_cells`: complete coverage (exact clipping, and geo's boolean
//! operations as the oracle) with no more cells than AHG, every cell a
//! valid stare, a margin left between footprints, and a lower bound that
//! no complete plan of any method beats.

use crate::common::{camera, spawn_app};
use serde_json::{Value, json};
use stepstare::coverage::{FewestOptions, Method, PlanOptions, SHRINK, Scene, cell_count_lower_bound, plan};
use stepstare::dataset::{generate, regions, table1_scene};
use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiClipper, RoiShape};
use stepstare::metrics::footprints;

/// Checks one answer; returns its cell count.
fn check(what: &str, scene: &Scene, opts: &PlanOptions) -> usize {
    let cov = plan(Method::FewestCells, scene, opts).unwrap_or_else(|e| panic!("{what}: {e}"));
    let ahg = plan(Method::Ahg, scene, opts).unwrap();
    assert!(cov.cells.len() <= ahg.cells.len(), "{what}: {} cells, AHG {}", cov.cells.len(), ahg.cells.len());
    let fps = footprints(scene, &cov);
    assert_eq!(fps.len(), cov.cells.len(), "{what}: every cell has a bounded footprint");
    for c in &cov.cells {
        assert!(scene.gimbal().contains(c.orientation), "{what}: {:?} beyond the gimbal", c.orientation);
    }
    let clipper = RoiClipper::new(scene.roi());
    assert_eq!(clipper.coverage_rate(&fps), 1.0, "{what}: complete by the convex pieces");
    let oracle = clipper.coverage_rate_boolean(&fps);
    assert!(oracle >= 1.0 - 1e-9, "{what}: geo says {oracle}");
    // The search covered with footprints shrunk by SHRINK: half of that
    // shrink still covers.
    let shrunk: Vec<_> = fps
        .iter()
        .map(|q| {
            let c = [(q[0][0] + q[2][0]) / 2.0, (q[0][1] + q[2][1]) / 2.0];
            q.map(|p| [c[0] + (p[0] - c[0]) * (1.0 - SHRINK / 2.0), c[1] + (p[1] - c[1]) * (1.0 - SHRINK / 2.0)])
        })
        .collect();
    if cov.cells.len() < ahg.cells.len() {
        assert_eq!(clipper.coverage_rate(&shrunk), 1.0, "{what}: footprints overlap by a margin");
    }
    // Zones numbered from 0 without gaps, cells in zone order.
    assert!(cov.cells.windows(2).all(|w| w[0].zone <= w[1].zone), "{what}: zone order");
    assert_eq!(cov.zones, cov.cells.last().map_or(0, |c| c.zone + 1), "{what}: zone count");
    // The bound holds against every complete plan we can make.
    let bound = cell_count_lower_bound(scene).expect("small ROIs have a bound");
    for m in [Method::Ahg, Method::GridDco, Method::ShgFill, Method::Sidewinder] {
        let n = plan(m, scene, opts).unwrap().cells.len();
        assert!(bound <= n, "{what}: bound {bound} above {}'s {n}", m.name());
    }
    assert!(bound <= cov.cells.len(), "{what}: bound {bound} above {}", cov.cells.len());
    cov.cells.len()
}

#[test]
fn dataset_samples_are_covered_with_fewer_cells() {
    let samples = generate(5, 1).unwrap();
    let opts = PlanOptions::default();
    let (mut fewest, mut ahg) = (0, 0);
    for s in &samples {
        let sc = table1_scene(&s.roi).unwrap();
        fewest += check(&format!("sample {} ({:?})", s.id, s.kind), &sc, &opts);
        ahg += s.ahg_cells;
    }
    // Not a target (benchmarks and `reproduce` report those), but the
    // search must find something on twenty samples of 6–15 cells.
    assert!(fewest < ahg, "{fewest} cells against AHG's {ahg}");
}

#[test]
fn the_same_seed_gives_the_same_plan() {
    let s = &generate(6, 1).unwrap()[7];
    let sc = table1_scene(&s.roi).unwrap();
    let opts = PlanOptions { fewest: FewestOptions { seed: 3, ..FewestOptions::default() }, ..PlanOptions::default() };
    let a = plan(Method::FewestCells, &sc, &opts).unwrap();
    let b = plan(Method::FewestCells, &sc, &opts).unwrap();
    assert_eq!(a, b);
}

#[test]
fn an_evaluation_budget_of_nothing_answers_ahg() {
    let s = &generate(6, 1).unwrap()[3];
    let sc = table1_scene(&s.roi).unwrap();
    let none = FewestOptions { max_evaluations: 0, lattice_evaluations: 0, ..FewestOptions::default() };
    let opts = PlanOptions { fewest: none, ..PlanOptions::default() };
    assert_eq!(plan(Method::FewestCells, &sc, &opts).unwrap(), plan(Method::Ahg, &sc, &opts).unwrap());
}

#[test]
fn regions_with_holes_and_parts_are_covered() {
    let opts = PlanOptions::default();
    for (i, (family, shape)) in regions::generate(12, 3).iter().enumerate() {
        let sc = stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), shape).unwrap();
        check(&format!("region {i} ({family:?})"), &sc, &opts);
    }
}

fn nadir_square(half: f64) -> Scene {
    let roi = RoiShape::Polygon { vertices: vec![[-half, -half], [half, -half], [half, half], [-half, half]], holes: vec![] };
    let pf = Platform { position: [0.0, 0.0], altitude: 5000.0, heading: 0.0 };
    stepstare::planner::scene(Camera::table1(), pf, GimbalLimits::default(), None, &roi).unwrap()
}

#[test]
fn the_bound_is_met_where_one_stare_suffices_and_grows_past_it() {
    // A 400 m square at the nadir point fits in one 768 × 576 m footprint.
    let one = nadir_square(200.0);
    let cov = plan(Method::FewestCells, &one, &PlanOptions::default()).unwrap();
    assert_eq!((cov.cells.len(), cell_count_lower_bound(&one)), (1, Some(1)));
    // An 800 m square's diagonal (1131 m) is longer than any footprint's
    // near the nadir point (960 m): no single stare sees two opposite
    // corners.
    let two = nadir_square(400.0);
    let bound = cell_count_lower_bound(&two).unwrap();
    assert!(bound >= 2, "{bound}");
    assert!(check("800 m square", &two, &PlanOptions::default()) >= bound);
}

#[tokio::test]
async fn http_answers_carry_the_bound() {
    let app = spawn_app().await;
    let body = |method: &str, path: &str| {
        json!({"profile": {"camera": camera()}, "platform": {"altitude_m": 5000.0, "heading_deg": 20.0},
               "roi": {"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0}, "method": method, "path": path})
    };
    let r = app.post("/v1/plans", &body("fewest_cells", "tour")).await;
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    let m = &v["metrics"];
    assert_eq!(v["method"], "fewest_cells");
    assert_eq!(m["coverage_rate"], 1.0);
    let (n, bound) = (m["cell_count"].as_u64().unwrap(), m["cell_count_lower_bound"].as_u64().unwrap());
    assert!(bound >= 1 && bound <= n, "{m}");
    assert_eq!(m["cell_count_optimal"], bound == n);
    assert_eq!(v["path"]["order"].as_array().unwrap().len() as u64, n);
    let ahg: Value = app.post("/v1/plans", &body("ahg", "tour")).await.json().await.unwrap();
    assert!(n <= ahg["metrics"]["cell_count"].as_u64().unwrap());
    assert!(ahg["metrics"].get("cell_count_lower_bound").is_none() && ahg["metrics"].get("cell_count_optimal").is_none());
    // Its cells keep AHG's rows, so the boustrophedon path works too.
    let r = app.post("/v1/plans", &body("fewest_cells", "boustrophedon")).await;
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["path"]["kind"], "boustrophedon");
}
