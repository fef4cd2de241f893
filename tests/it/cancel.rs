//! Every long computation stops soon after its budget is cancelled: each
//! planner, the tour search and the coverage rate, on inputs that would
//! run for seconds to minutes.

use std::time::{Duration, Instant};
use stepstare::budget::{Budget, Cancelled};
use stepstare::coverage::{Cell, Method, PlanError, PlanOptions, Scene, plan_within};
use stepstare::geometry::{Camera, GimbalLimits, Orientation, Platform, Roi, RoiShape};
use stepstare::path::{Chebyshev, PathKind, TourOptions, solve};

/// Run `work` with a budget cancelled after 100 ms; how long after the
/// cancel it returned (generous bounds: a hostility check, not a speed target).
fn after_cancel<T: Send>(work: impl FnOnce(&Budget) -> T + Send) -> (T, Duration) {
    let (budget, guard) = Budget::unlimited().guarded();
    std::thread::scope(|s| {
        let h = s.spawn(|| {
            let out = work(&budget);
            (out, Instant::now())
        });
        std::thread::sleep(Duration::from_millis(100));
        let cancelled_at = Instant::now();
        guard.cancel();
        let (out, done) = h.join().unwrap();
        (out, done.saturating_duration_since(cancelled_at))
    })
}

fn scene(radius: f64) -> Scene {
    let roi = RoiShape::Circle { center: [0.0, 0.0], radius };
    stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), None, &roi).unwrap()
}

#[test]
fn slow_planners_stop_when_cancelled() {
    // (flood_fill is not here: off nadir its cells grow with the ROI, so it
    // finishes in milliseconds on every ROI below the horizon.)
    for (method, radius) in [(Method::Sidewinder, 25_000.0), (Method::Pso, 20_000.0)] {
        let sc = scene(radius);
        let mut opts = PlanOptions::default();
        opts.pso.time_budget = Duration::from_secs(600);
        let (out, lag) = after_cancel(|b| plan_within(method, &sc, &opts, b));
        assert!(matches!(out, Err(PlanError::Cancelled(Cancelled))), "{}: {out:?}", method.name());
        assert!(lag < Duration::from_millis(500), "{} took {lag:?} to stop", method.name());
    }
}

#[test]
fn tour_and_coverage_rate_stop_when_cancelled() {
    // 3000 cells on a lattice: the heuristic tour alone takes seconds.
    let cells: Vec<Cell> = (0..3000)
        .map(|k| Cell {
            orientation: Orientation { pitch: 0.01 * (k / 60) as f64, roll: 0.01 * (k % 60) as f64 + 1e-4 * (k % 7) as f64 },
            zone: k / 60,
        })
        .collect();
    let opts = TourOptions { time_budget: Duration::from_secs(600), kicks: 1_000_000, ..TourOptions::default() };
    let (out, lag) = after_cancel(|b| solve(PathKind::Tour, &cells, &Chebyshev, &opts, b));
    assert_eq!(out.err(), Some(Cancelled));
    assert!(lag < Duration::from_millis(500), "tour took {lag:?} to stop");
    // A rate over 4000 long strips across a disk at every angle: each
    // tile's pieces become an arrangement of hundreds of lines.
    let roi = Roi::Circle { center: [0.0, 0.0], radius: 1000.0 };
    let fps: Vec<[[f64; 2]; 4]> = (0..4000)
        .map(|k| {
            let a = 2.399_963 * k as f64;
            let (c, s, off) = (a.cos(), a.sin(), ((k * 37) % 1000) as f64 - 500.0);
            [[-1000.0, off], [1000.0, off], [1000.0, off + 0.5], [-1000.0, off + 0.5]].map(|p| [c * p[0] - s * p[1], s * p[0] + c * p[1]])
        })
        .collect();
    let (out, lag) = after_cancel(|b| stepstare::metrics::coverage_rate_within(&roi, &fps, b));
    assert_eq!(out, Err(Cancelled));
    assert!(lag < Duration::from_millis(500), "coverage rate took {lag:?} to stop");
}
