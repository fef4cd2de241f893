//! Property test of plans on a terrain: random smooth relief (hills of
//! random height, wavelength and phase, with a ridge now and then), a
//! random star-shaped ROI on it, a platform at a random height and heading.
//! Each request is a plan or a refusal of the ROI or the platform (out of
//! the gimbal's reach, too low); every plan covers every visible point of
//! the ROI, tested from outside as in `terrain_plan.rs`: heights from the
//! grid's own triangles, visibility by a 0.5 m ray march, each point
//! against each stare's frustum from geometry.md's rotation.

use crate::terrain_plan::{Grid, in_frustum};
use proptest::prelude::*;
use stepstare::budget::Budget;
use stepstare::coverage::{Method, PlanError};
use stepstare::field::Field;
use stepstare::geometry::{Camera, Platform, RoiShape, validate_roi};
use stepstare::planner::{Equipment, Ground, Limits, Request, plan};

#[derive(Debug, Clone)]
struct Relief {
    base: f64,
    amplitude: f64,
    wavelength: [f64; 2],
    phase: f64,
    ridge: Option<(f64, f64)>,
}

impl Relief {
    fn height(&self, x: f64, y: f64) -> f64 {
        let hills = self.amplitude * (x / self.wavelength[0] + self.phase).sin() * (y / self.wavelength[1]).cos();
        let ridge = self.ridge.map_or(0.0, |(at, h)| h * (-((x - at) / 90.0).powi(2)).exp());
        self.base + hills + ridge
    }
}

fn relief() -> impl Strategy<Value = Relief> {
    (
        0.0..800.0f64,
        0.0..200.0f64,
        150.0..1500.0f64,
        150.0..1500.0f64,
        0.0..6.3f64,
        prop::option::weighted(0.3, (1200.0..2600.0f64, 50.0..300.0f64)),
    )
        .prop_map(|(base, amplitude, wx, wy, phase, ridge)| Relief { base, amplitude, wavelength: [wx, wy], phase, ridge })
}

/// A star-shaped ring around a centre east of the platform.
fn star() -> impl Strategy<Value = Vec<[f64; 2]>> {
    ((1300.0..2300.0f64, -600.0..600.0f64), prop::collection::vec((0.0..std::f64::consts::TAU, 150.0..700.0f64), 3..10)).prop_map(
        |((cx, cy), mut pts)| {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            pts.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-3);
            pts.iter().map(|(t, r)| [cx + r * t.cos(), cy + r * t.sin()]).collect()
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn every_visible_point_of_a_terrain_plan_is_covered(
        relief in relief(),
        ring in star(),
        above in 600.0..5000.0f64,
        heading_deg in 0.0..360.0f64,
        fewest in any::<bool>(),
    ) {
        let grid = Grid::new([-500.0, -1500.0], [3600.0, 3000.0], 25.0, |x, y| relief.height(x, y));
        let top = grid.rows.iter().flatten().fold(f64::MIN, |a, &b| a.max(b));
        let shape = RoiShape::Polygon { vertices: ring.clone(), holes: vec![] };
        prop_assume!(validate_roi(&shape).is_ok(), "a ring that is not simple");
        let heading = heading_deg.to_radians();
        let eq = Equipment::camera(Camera::table1());
        let req = Request {
            method: if fewest { Method::FewestCells } else { Method::Ahg },
            ground: Ground::Terrain(grid.surface()),
            altitude_amsl: Some(top + above),
            ..Request::new(eq, Platform { position: [0.0, 0.0], altitude: 1.0, heading }, shape)
        };
        let planned = match plan(&req, &Limits::default(), &Budget::unlimited()) {
            Ok(p) => p,
            Err(PlanError::Invalid(errs)) => {
                prop_assert!(errs.iter().all(|i| matches!(i.field, Field::Roi(_) | Field::Platform(_))), "{errs:?}");
                eprintln!("terrain plan refused: {errs:?}");
                return Ok(());
            }
            Err(e) => return Err(TestCaseError::fail(format!("{e:?}"))),
        };
        let facts = planned.terrain.as_ref().unwrap();
        prop_assert!((0.0..=1.0).contains(&facts.occluded_fraction));
        prop_assert!(planned.coverage_rate >= 1.0 - 1e-9, "{}", planned.coverage_rate);
        // Sample the ROI on a lattice of about 400 points.
        let poly = geo::Polygon::new(ring.iter().map(|p| geo::Coord { x: p[0], y: p[1] }).collect(), vec![]);
        let (lo, hi) = ring.iter().fold(([f64::MAX; 2], [f64::MIN; 2]), |(l, h), p| ([l[0].min(p[0]), l[1].min(p[1])], [h[0].max(p[0]), h[1].max(p[1])]));
        let step = ((hi[0] - lo[0]) * (hi[1] - lo[1]) / 400.0).sqrt();
        let (mut visible, mut missed) = (0, Vec::new());
        let mut y = lo[1] + step / 2.0;
        while y < hi[1] {
            let mut x = lo[0] + step / 2.0;
            while x < hi[0] {
                if geo::Contains::contains(&poly, &geo::Point::new(x, y)) {
                    let p = [x, y, grid.height(x, y)];
                    if !grid.hidden(facts.camera, p) {
                        visible += 1;
                        let o = |c: &stepstare::coverage::Cell| (c.orientation.pitch, c.orientation.roll);
                        if !planned.coverage.cells.iter().map(o).any(|(pitch, roll)| in_frustum(&eq, heading, pitch, roll, facts.camera, p, 1e-5)) {
                            missed.push(p);
                        }
                    }
                }
                x += step;
            }
            y += step;
        }
        eprintln!("terrain plan: {} cells, {visible} visible points, occluded {:.3}", planned.coverage.cells.len(), facts.occluded_fraction);
        prop_assert!(missed.is_empty(), "{} of {visible} visible points outside every frustum, e.g. {:?}", missed.len(), &missed[..missed.len().min(3)]);
    }
}

/// The triangle a grid-coordinate point lies on, by the rule of
/// docs/geometry.md (south-west–north-east diagonals), `None` off a grid
/// of `n × n` samples.
fn triangle_at(u: f64, v: f64, n: usize) -> Option<(i64, i64, bool)> {
    let top = (n - 1) as f64;
    if !(0.0..=top).contains(&u) || !(0.0..=top).contains(&v) {
        return None;
    }
    let (i, j) = (u.floor().min(top - 1.0), v.floor().min(top - 1.0));
    Some((i as i64, j as i64, u - i >= v - j))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    /// Between two crossings a segment stays on one triangle or off the
    /// grid, wherever it runs: across it, along it, far past it, or so far
    /// off that walking its length cell by cell would never end.
    #[test]
    fn between_two_crossings_a_segment_stays_on_one_triangle(
        a in (-3000.0..3000.0f64, -3000.0..3000.0f64),
        b in prop_oneof![3 => (-3000.0..3000.0f64, -3000.0..3000.0f64), 1 => (-1e17..1e17f64, -1e17..1e17f64)],
    ) {
        let grid = Grid::new([-1000.0, -1000.0], [2000.0, 2000.0], 50.0, |x, y| x * 0.01 + y * 0.02);
        let s = grid.surface();
        let n = grid.rows.len();
        let (a, b) = ([a.0, a.1], [b.0, b.1]);
        let ts = s.crossings(a, b);
        prop_assert!(ts.len() <= 3 * 2 * n + 4, "{} crossings on a grid of {n} × {n}", ts.len());
        prop_assert_eq!(ts.first(), Some(&0.0));
        prop_assert_eq!(ts.last(), Some(&1.0));
        let grid_uv = |t: f64| ((a[0] + t * (b[0] - a[0]) + 1000.0) / 50.0, (a[1] + t * (b[1] - a[1]) + 1000.0) / 50.0);
        for w in ts.windows(2) {
            prop_assert!(w[1] > w[0], "{ts:?}");
            let at = |f: f64| {
                let (u, v) = grid_uv(w[0] + f * (w[1] - w[0]));
                triangle_at(u, v, n)
            };
            // Away from the ends by a relative hair: the ends lie on lines.
            let (p, q, r) = (at(1e-6), at(0.5), at(1.0 - 1e-6));
            prop_assert!(p == q && q == r, "{a:?} → {b:?}: {:?} … {:?} on {p:?}, {q:?}, {r:?}", w[0], w[1]);
        }
    }
}

#[test]
fn a_boundary_crossing_too_many_grid_lines_is_refused_before_it_is_walked() {
    // A 1 m grid of 10⁶ samples and a star of 2000 spikes, each edge
    // across some 450 grid cells: about 3.6 million crossings.
    let grid = Grid::new([0.0, 0.0], [999.0, 999.0], 1.0, |x, y| 0.001 * x + 0.002 * y);
    let vertices: Vec<[f64; 2]> = (0..2000)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 2000.0;
            let r = if k % 2 == 0 { 480.0 } else { 30.0 };
            [500.0 + r * a.cos(), 500.0 + r * a.sin()]
        })
        .collect();
    let platform = Platform { position: [500.0, 500.0], altitude: 1.0, heading: 0.0 };
    let req = Request {
        ground: Ground::Terrain(grid.surface()),
        altitude_amsl: Some(3000.0),
        ..Request::new(Equipment::camera(Camera::table1()), platform, RoiShape::Polygon { vertices, holes: vec![] })
    };
    let started = std::time::Instant::now();
    let err = plan(&req, &Limits::default(), &Budget::unlimited()).expect_err("too detailed");
    let PlanError::Invalid(errs) = err else { panic!("{err:?}") };
    assert_eq!(errs[0].field, Field::ROI);
    let text = format!("{:?}", errs[0].reason);
    assert!(text.contains("crosses about") && text.contains("simplify the ROI"), "{text}");
    eprintln!("refused in {:?}: {text}", started.elapsed());
}
