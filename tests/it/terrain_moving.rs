//! Plans on a terrain for a moving platform, checked from outside the
//! planner: each stare's frustum is built from its angles (the rotation
//! of docs/geometry.md) at the camera where the platform is at its stare,
//! and every ROI sample on the grid's own triangles, at a third of its
//! spacing, must lie in one of them; hidden samples too (the plan covers
//! the ROI's surface, whatever hides it).

use crate::terrain_plan::{Grid, in_frustum, ridge, square};
use nalgebra::Vector3;
use serde_json::json;
use stepstare::budget::Budget;
use stepstare::geometry::{Camera, GimbalKind, Platform};
use stepstare::planner::{Equipment, Ground, Limits, Planned, Request, plan};

fn request(grid: &Grid, velocity: [f64; 2]) -> Request {
    let platform = Platform { position: [0.0, 0.0], altitude: 1.0, heading: 20f64.to_radians() };
    let equipment = Equipment {
        max_rate: Some([60f64.to_radians(), 90f64.to_radians()]),
        max_accel: Some([200f64.to_radians(), 300f64.to_radians()]),
        settle: Some(0.05),
        exposure: Some(0.02),
        ..Equipment::camera(Camera::table1())
    };
    Request {
        ground: Ground::Terrain(grid.surface()),
        altitude_amsl: Some(3000.0),
        velocity,
        ..Request::new(equipment, platform, square())
    }
}

/// The ROI's surface points every `step`.
fn points(grid: &Grid, step: f64) -> Vec<[f64; 3]> {
    let (lo, hi) = ([1200.0, -600.0], [2800.0, 900.0]);
    let (nx, ny) = (((hi[0] - lo[0]) / step) as usize, ((hi[1] - lo[1]) / step) as usize);
    (0..=ny)
        .flat_map(|j| (0..=nx).map(move |i| (lo[0] + i as f64 * step, lo[1] + j as f64 * step)))
        .map(|(x, y)| [x, y, grid.height(x, y)])
        .collect()
}

/// The points outside every stare's frustum, each stare seen from
/// `camera(i)`.
fn missed(planned: &Planned, req: &Request, pts: &[[f64; 3]], camera: impl Fn(usize) -> [f64; 3]) -> Vec<[f64; 3]> {
    let cells = &planned.coverage.cells;
    pts.iter()
        .filter(|p| {
            !cells.iter().enumerate().any(|(i, c)| {
                let o = c.orientation;
                in_frustum(&req.equipment, req.platform.heading, o.pitch, o.roll, camera(i), **p, 1e-5)
            })
        })
        .copied()
        .collect()
}

#[test]
fn a_moving_platform_over_a_ridge_covers_the_roi_from_every_stare() {
    let grid = Grid::new([-500.0, -1500.0], [4000.0, 3000.0], 25.0, ridge);
    let pts = points(&grid, 25.0 / 3.0);
    let still = plan(&request(&grid, [0.0, 0.0]), &Limits::default(), &Budget::unlimited()).unwrap();
    for v in [[40.0, 0.0], [-30.0, 50.0], [0.0, -70.0]] {
        let req = request(&grid, v);
        let planned = plan(&req, &Limits::default(), &Budget::unlimited()).unwrap_or_else(|e| panic!("{v:?}: {e}"));
        let facts = planned.terrain.as_ref().expect("terrain facts");
        let schedule = planned.schedule.as_ref().expect("a schedule");
        let at = |i: usize| {
            let p = planned.platform_at(i).position;
            [p[0], p[1], 3000.0]
        };
        for i in 0..planned.coverage.cells.len() {
            let p = planned.platform_at(i).position;
            let t = schedule.time[i];
            assert!((p[0] - v[0] * t).abs() < 1e-9 && (p[1] - v[1] * t).abs() < 1e-9, "stare {i} at {p:?}, t {t}");
        }
        let gaps = missed(&planned, &req, &pts, at);
        assert_none_missed(v, &gaps, &pts);
        assert!(planned.coverage_rate >= 1.0 - 1e-9, "{v:?}: CR {}", planned.coverage_rate);
        // Aims lie on the surface, on each stare's boresight from its own camera.
        for (i, aim) in facts.aims.iter().enumerate() {
            let aim = aim.expect("every boresight meets this grid");
            assert!((aim[2] - grid.height(aim[0], aim[1])).abs() < 1e-3, "{aim:?}");
            let tiny = Equipment { camera: Camera { pixels_x: 1, pixels_y: 1, ..req.equipment.camera }, ..req.equipment };
            let o = planned.coverage.cells[i].orientation;
            assert!(in_frustum(&tiny, req.platform.heading, o.pitch, o.roll, at(i), aim, 1e-7), "stare {i}: {aim:?} off its boresight");
        }
        // The plan made at rest, flown at this speed, leaves gaps: the
        // motion is what this plan answers.
        let still_schedule = still.schedule.as_ref().unwrap();
        let flown = missed(&still, &req, &pts, |i| {
            let t = still_schedule.time[i];
            [v[0] * t, v[1] * t, 3000.0]
        });
        assert!(!flown.is_empty(), "{v:?}: the plan at rest flown while moving still covers");
        eprintln!(
            "{v:?}: {} cells ({} at rest; flown moving it misses {} of {} points), occluded {:.4}",
            planned.coverage.cells.len(),
            still.coverage.cells.len(),
            flown.len(),
            pts.len(),
            facts.occluded_fraction
        );
    }
}

/// The frusta of a `yaw_pitch` plan's stares, from the rotation of
/// docs/geometry.md (the kinds tests' own).
fn pan_tilt_stares(planned: &Planned) -> Vec<[Vector3<f64>; 3]> {
    let angles =
        |c: &stepstare::coverage::Cell| json!({"pitch_deg": c.orientation.pitch.to_degrees(), "yaw_deg": c.orientation.roll.to_degrees()});
    planned.coverage.cells.iter().map(|c| crate::kinds::camera_of("yaw_pitch", &angles(c))).collect()
}

/// The points outside every one of `stares`, each seen from `camera(i)`
/// (heading 20°, the body frame of [`request`]).
fn pan_tilt_missed(stares: &[[Vector3<f64>; 3]], pts: &[[f64; 3]], camera: impl Fn(usize) -> [f64; 3]) -> Vec<[f64; 3]> {
    let (sh, ch) = 20f64.to_radians().sin_cos();
    let cameras: Vec<[f64; 3]> = (0..stares.len()).map(camera).collect();
    let sees = |i: usize, p: &[f64; 3]| {
        let (dx, dy, dz) = (p[0] - cameras[i][0], p[1] - cameras[i][1], p[2] - cameras[i][2]);
        crate::kinds::in_frustum(&stares[i], &Vector3::new(dx * sh + dy * ch, dx * ch - dy * sh, -dz))
    };
    pts.iter().filter(|p| !(0..stares.len()).any(|i| sees(i, p))).copied().collect()
}

/// That no point of `pts` is in `gaps`, or which are.
fn assert_none_missed(v: [f64; 2], gaps: &[[f64; 3]], pts: &[[f64; 3]]) {
    assert!(gaps.is_empty(), "{v:?}: {} of {} points outside every frustum, e.g. {:?}", gaps.len(), pts.len(), &gaps[..gaps.len().min(5)]);
}

#[test]
fn a_moving_pan_tilt_platform_over_a_ridge_covers_the_roi_from_every_stare() {
    let grid = Grid::new([-500.0, -1500.0], [4000.0, 3000.0], 25.0, ridge);
    let pts = points(&grid, 25.0 / 3.0);
    let pan_tilt = |v: [f64; 2]| {
        let mut req = request(&grid, v);
        req.equipment.kind = GimbalKind::YawPitch;
        plan(&req, &Limits::default(), &Budget::unlimited()).unwrap_or_else(|e| panic!("{v:?}: {e}"))
    };
    let still = pan_tilt([0.0, 0.0]);
    for v in [[40.0, 10.0], [0.0, -60.0]] {
        let planned = pan_tilt(v);
        assert!(planned.coverage_rate >= 1.0 - 1e-9, "{v:?}: CR {}", planned.coverage_rate);
        let schedule = planned.schedule.as_ref().expect("a schedule");
        let gaps = pan_tilt_missed(&pan_tilt_stares(&planned), &pts, |i| {
            let p = planned.platform_at(i).position;
            let t = schedule.time[i];
            assert!((p[0] - v[0] * t).abs() < 1e-9 && (p[1] - v[1] * t).abs() < 1e-9, "stare {i} at {p:?}, t {t}");
            [p[0], p[1], 3000.0]
        });
        assert_none_missed(v, &gaps, &pts);
        // The plan made at rest, flown at this speed, leaves gaps.
        let still_schedule = still.schedule.as_ref().unwrap();
        let flown = pan_tilt_missed(&pan_tilt_stares(&still), &pts, |i| {
            let t = still_schedule.time[i];
            [v[0] * t, v[1] * t, 3000.0]
        });
        assert!(!flown.is_empty(), "{v:?}: the plan at rest flown while moving still covers");
        let n = planned.coverage.cells.len();
        eprintln!("{v:?}: {n} yaw_pitch cells cover {} surface points; the plan at rest flown so misses {}", pts.len(), flown.len());
    }
}

#[test]
fn a_moving_plan_over_more_triangles_than_it_keeps_is_refused_up_front() {
    // A 1 m grid of 10⁶ samples under an 800 m square: 1.28 million triangles.
    let grid = Grid::new([0.0, 0.0], [999.0, 999.0], 1.0, |x, y| 0.01 * x + 0.02 * y);
    let roi = stepstare::geometry::RoiShape::Polygon {
        vertices: vec![[100.0, 100.0], [900.0, 100.0], [900.0, 900.0], [100.0, 900.0]],
        holes: vec![],
    };
    let req = Request {
        roi,
        platform: Platform { position: [500.0, -2000.0], ..request(&grid, [0.0, 0.0]).platform },
        ..request(&grid, [30.0, 0.0])
    };
    let started = std::time::Instant::now();
    let Err(stepstare::coverage::PlanError::Invalid(errs)) = stepstare::planner::prepare(&req, &Limits::default()) else {
        panic!("not refused")
    };
    assert_eq!(errs[0].field, stepstare::field::Field::Platform(stepstare::field::PlatformField::Velocity));
    let text = format!("{:?}", errs[0].reason);
    assert!(text.contains("about 1283202") && text.contains("hold still"), "{text}");
    // The same ROI holding still plans.
    let still = Request { velocity: [0.0, 0.0], ..req };
    assert!(stepstare::planner::prepare(&still, &Limits::default()).is_ok());
    eprintln!("refused in {:?}", started.elapsed());
}
