//! The paper's baselines (Sec. 5.4) on the Sec. 5.1 dataset: valid
//! orientations, coverage as claimed, PSO's threshold, determinism and time
//! bound.

use std::time::{Duration, Instant};
use stepstare::coverage::{Coverage, Method, PSO_THRESHOLD, PlanOptions, PsoOptions, Scene, plan};
use stepstare::dataset::{Sample, generate, table1_scene};
use stepstare::metrics::coverage_rate;

fn dataset() -> Vec<Sample> {
    generate(5, 1).expect("the dataset fills")
}

/// Every cell is a finite orientation inside the gimbal limits whose
/// footprint stays below the horizon.
fn assert_valid(scene: &Scene, cov: &Coverage, what: &str) {
    assert!(!cov.cells.is_empty(), "{what}: no cells");
    for c in &cov.cells {
        let o = c.orientation;
        assert!(o.pitch.is_finite() && o.roll.is_finite(), "{what}: {o:?}");
        assert!(scene.gimbal().contains(o), "{what}: {o:?} beyond the limits");
        assert!(scene.platform().footprint(scene.camera(), o).is_some(), "{what}: {o:?} sees the horizon");
        assert!(c.zone < cov.zones.max(1), "{what}: zone {} of {}", c.zone, cov.zones);
    }
}

#[test]
fn flood_fill_and_sidewinder_cover_with_valid_cells() {
    let opts = PlanOptions::default();
    let mut ff_complete = 0;
    let data = dataset();
    for s in &data {
        let scene = table1_scene(&s.roi).unwrap();
        let ff = plan(Method::FloodFill, &scene, &opts).unwrap();
        assert_valid(&scene, &ff, &format!("flood_fill #{}", s.id));
        let cr = coverage_rate(&scene, &ff);
        // Fixed strides leave slivers off nadir, never whole footprints.
        assert!(cr > 0.99, "flood_fill #{}: CR {cr}", s.id);
        ff_complete += usize::from(cr >= 1.0 - 1e-9);

        let rs = plan(Method::Sidewinder, &scene, &opts).unwrap();
        assert_valid(&scene, &rs, &format!("sidewinder #{}", s.id));
        let cr = coverage_rate(&scene, &rs);
        assert!(cr >= 1.0 - 1e-9, "sidewinder #{} ({:?}): CR {cr}", s.id, s.roi);
        // Nadir-sized tiles can only need more cells than the adaptive grid's
        // footprints, which grow off nadir; allow the rare lucky layout one less.
        assert!(rs.cells.len() + 1 >= s.ahg_cells, "sidewinder #{}: {} cells vs AHG {}", s.id, rs.cells.len(), s.ahg_cells);
    }
    // FF is not complete in general (the paper's Table 3 shows 99.9 %); say
    // how often it was here rather than pretend either way.
    println!("flood_fill complete on {ff_complete} of {} samples", data.len());
}

#[test]
fn pso_meets_its_threshold_with_at_most_ahg_cells_and_is_deterministic() {
    let opts = PlanOptions { pso: PsoOptions { time_budget: Duration::from_secs(30), ..PsoOptions::default() }, ..PlanOptions::default() };
    for s in dataset().iter().step_by(3) {
        let scene = table1_scene(&s.roi).unwrap();
        let a = plan(Method::Pso, &scene, &opts).unwrap();
        assert_valid(&scene, &a, &format!("pso #{}", s.id));
        let cr = coverage_rate(&scene, &a);
        assert!(cr >= 1.0 - PSO_THRESHOLD, "pso #{}: CR {cr}", s.id);
        assert!(a.cells.len() <= s.ahg_cells, "pso #{}: {} cells vs AHG {}", s.id, a.cells.len(), s.ahg_cells);
        let b = plan(Method::Pso, &scene, &opts).unwrap();
        assert_eq!(a, b, "pso #{}: same seed, same answer", s.id);
    }
}

#[test]
fn pso_stops_at_its_time_budget_with_a_valid_answer() {
    let s = dataset().into_iter().rev().find(|s| s.ahg_cells == 15).unwrap();
    let scene = table1_scene(&s.roi).unwrap();
    let budget = Duration::from_millis(30);
    let opts =
        PlanOptions { pso: PsoOptions { time_budget: budget, iterations: 1_000_000, ..PsoOptions::default() }, ..PlanOptions::default() };
    let start = Instant::now();
    let cov = plan(Method::Pso, &scene, &opts).unwrap();
    let took = start.elapsed();
    // The budget is checked once per swarm iteration (30 particles, well
    // under a millisecond here) plus one exact clipping; the slack is for a
    // loaded machine, not for the algorithm.
    assert!(took < budget + Duration::from_millis(300), "took {took:?} with a {budget:?} budget");
    assert!(coverage_rate(&scene, &cov) >= 1.0 - PSO_THRESHOLD);
    assert!(cov.cells.len() <= s.ahg_cells);
}

#[test]
fn pso_depends_on_its_seed() {
    let s = dataset().into_iter().find(|s| s.ahg_cells == 12).unwrap();
    let scene = table1_scene(&s.roi).unwrap();
    let with = |seed| {
        let opts = PlanOptions {
            pso: PsoOptions { seed, time_budget: Duration::from_secs(30), ..PsoOptions::default() },
            ..PlanOptions::default()
        };
        plan(Method::Pso, &scene, &opts).unwrap()
    };
    assert_ne!(with(1), with(2));
}
