//! Every kind of bad input is refused with a typed error naming the field,
//! never a panic; the names are the API's (the table of `api::fields`,
//! as a profile body spells the camera's).

use stepstare::api::Names;
use stepstare::coverage::{Method, PlanError, PlanOptions, plan};
use stepstare::geometry::{Camera, GimbalLimits, Platform, PolygonShape, RoiShape};

fn circle(x: f64, y: f64, r: f64) -> RoiShape {
    RoiShape::Circle { center: [x, y], radius: r }
}

fn scene_err(camera: Camera, platform: Platform, gimbal: GimbalLimits, threshold: Option<f64>, roi: &RoiShape) -> Vec<(String, String)> {
    match stepstare::planner::scene(camera, platform, gimbal, threshold, roi) {
        Ok(_) => panic!("expected a validation error for {roi:?}"),
        Err(PlanError::Invalid(e)) => e
            .iter()
            .map(|e| {
                let wire = Names::profile().error(e);
                (wire.field, wire.message)
            })
            .collect(),
        Err(other) => panic!("expected Invalid, got {other:?}"),
    }
}

fn roi_err(roi: &RoiShape) -> Vec<(String, String)> {
    scene_err(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), roi)
}

/// The plan's refusal as the API names it.
fn plan_err(scene: &stepstare::coverage::Scene, m: Method) -> Result<(String, String), String> {
    match plan(m, scene, &PlanOptions::default()) {
        Err(PlanError::Invalid(e)) => Ok({
            let wire = Names::profile().error(&e[0]);
            (wire.field, wire.message)
        }),
        other => Err(format!("{other:?}")),
    }
}

fn has(errs: &[(String, String)], field: &str, needle: &str) -> bool {
    errs.iter().any(|(f, m)| f == field && m.contains(needle))
}

#[test]
fn non_finite_numbers() {
    assert!(has(&roi_err(&circle(f64::NAN, 0.0, 100.0)), "roi.center_m", "finite"));
    assert!(has(&roi_err(&circle(0.0, 0.0, f64::INFINITY)), "roi.radius_m", "finite"));
    let poly = RoiShape::Polygon { vertices: vec![[0.0, 0.0], [100.0, 0.0], [f64::NEG_INFINITY, 100.0]], holes: vec![] };
    assert!(has(&roi_err(&poly), "roi.vertices_m[2]", "finite"));
    let pf = Platform { altitude: f64::NAN, ..Platform::table1() };
    let e = scene_err(Camera::table1(), pf, GimbalLimits::default(), None, &circle(0.0, 0.0, 100.0));
    assert!(has(&e, "platform.altitude_m", "finite"));
    let pf = Platform { heading: f64::INFINITY, ..Platform::table1() };
    assert!(has(&scene_err(Camera::table1(), pf, GimbalLimits::default(), None, &circle(0.0, 0.0, 1.0)), "platform.heading_deg", "finite"));
    let cam = Camera { focal_length: f64::NAN, ..Camera::table1() };
    assert!(has(
        &scene_err(cam, Platform::table1(), GimbalLimits::default(), None, &circle(0.0, 0.0, 1.0)),
        "camera.focal_length_mm",
        "finite"
    ));
    let g = GimbalLimits { pitch: [f64::NAN, 1.0], ..GimbalLimits::default() };
    assert!(has(&scene_err(Camera::table1(), Platform::table1(), g, None, &circle(0.0, 0.0, 1.0)), "gimbal.pitch_limits_deg", "finite"));
}

#[test]
fn non_positive_sizes() {
    assert!(has(&roi_err(&circle(0.0, 0.0, 0.0)), "roi.radius_m", "> 0"));
    assert!(has(&roi_err(&circle(0.0, 0.0, -5.0)), "roi.radius_m", "> 0"));
    let pf = Platform { altitude: 0.0, ..Platform::table1() };
    assert!(has(&scene_err(Camera::table1(), pf, GimbalLimits::default(), None, &circle(0.0, 0.0, 1.0)), "platform.altitude_m", "> 0"));
    let cam = Camera { pixel_size: -1e-6, ..Camera::table1() };
    assert!(has(&scene_err(cam, Platform::table1(), GimbalLimits::default(), None, &circle(0.0, 0.0, 1.0)), "camera.pixel_size_um", "> 0"));
    let cam = Camera { pixels_x: 0, ..Camera::table1() };
    assert!(has(
        &scene_err(cam, Platform::table1(), GimbalLimits::default(), None, &circle(0.0, 0.0, 1.0)),
        "camera.pixels_x",
        "at least 1"
    ));
    let e = scene_err(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(0.0), &circle(0.0, 0.0, 1.0));
    assert!(has(&e, "resolution_threshold_m", "> 0"));
}

#[test]
fn degenerate_polygons() {
    let p = |v: &[[f64; 2]]| roi_err(&RoiShape::Polygon { vertices: v.to_vec(), holes: vec![] });
    assert!(has(&p(&[[0.0, 0.0], [100.0, 0.0]]), "roi.vertices_m", "at least 3 distinct"));
    assert!(has(&p(&[[5.0, 5.0], [5.0, 5.0], [5.0, 5.0], [5.0, 5.0]]), "roi.vertices_m", "at least 3 distinct"));
    assert!(has(&p(&[[0.0, 0.0], [100.0, 100.0], [200.0, 200.0]]), "roi.vertices_m", "zero area"));
    // A concave polygon is a region now, not a defect.
    let dart = RoiShape::Polygon { vertices: vec![[0.0, 0.0], [400.0, 0.0], [200.0, 100.0], [200.0, 400.0]], holes: vec![] };
    assert!(stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), &dart).is_ok());
    let bow_tie = p(&[[0.0, 0.0], [300.0, 300.0], [300.0, 0.0], [0.0, 300.0]]);
    assert!(
        bow_tie.iter().any(|(f, m)| f.starts_with("roi.vertices_m") && (m.contains("convex") || m.contains("intersects itself"))),
        "{bow_tie:?}"
    );
    let star: Vec<[f64; 2]> = (0..5)
        .map(|k| {
            let a = f64::from(k) * 4.0 * std::f64::consts::PI / 5.0;
            [500.0 * a.cos(), 500.0 * a.sin()]
        })
        .collect();
    assert!(p(&star).iter().any(|(f, m)| f.starts_with("roi.vertices_m[") && m.contains("intersects itself")));
    // Small but proper polygons are fine: a 1 cm triangle.
    let tiny = RoiShape::Polygon { vertices: vec![[100.0, 100.0], [100.01, 100.0], [100.0, 100.01]], holes: vec![] };
    let sc = stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), &tiny).unwrap();
    let cov = plan(Method::Ahg, &sc, &PlanOptions::default()).unwrap();
    assert_eq!(cov.cells.len(), 1);
}

#[test]
fn outside_the_resolution_disk() {
    let e = roi_err(&circle(6000.0, 0.0, 1000.0));
    assert!(has(&e, "roi", "resolution disk"), "{e:?}");
    let e = scene_err(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(1.0), &circle(0.0, 0.0, 10.0));
    assert!(has(&e, "resolution_threshold_m", "exceeds"), "{e:?}");
}

#[test]
fn beyond_the_gimbal_limits() {
    let deg = |d: f64| d.to_radians();
    let g = GimbalLimits { pitch: [deg(-10.0), deg(10.0)], roll: [deg(-80.0), deg(80.0)], ..GimbalLimits::default() };
    // 3 km ahead at 5 km altitude needs about 31° of pitch.
    let (s, c) = Platform::table1().heading.sin_cos();
    let ahead = circle(3000.0 * s, 3000.0 * c, 200.0);
    let e = scene_err(Camera::table1(), Platform::table1(), g, None, &ahead);
    assert!(has(&e, "roi", "pitch limits"), "{e:?}");
    let g = GimbalLimits { pitch: [deg(-80.0), deg(80.0)], roll: [deg(-5.0), deg(5.0)], ..GimbalLimits::default() };
    let right = circle(3000.0 * c, -3000.0 * s, 200.0);
    assert!(has(&scene_err(Camera::table1(), Platform::table1(), g, None, &right), "roi", "roll limits"));
    // The ROI itself is inside the limits, but covering it needs cameras
    // half a field of view further out.
    let g = GimbalLimits { pitch: [deg(-80.0), deg(31.5)], roll: [deg(-80.0), deg(80.0)], ..GimbalLimits::default() };
    let sc = stepstare::planner::scene(Camera::table1(), Platform::table1(), g, None, &circle(3000.0 * s, 3000.0 * c, 10.0)).unwrap();
    match plan_err(&sc, Method::Ahg) {
        Ok((f, m)) => assert!(f == "roi" && m.contains("gimbal limits"), "{f}: {m}"),
        Err(other) => panic!("{other}"),
    }
    let invalid = GimbalLimits { pitch: [deg(10.0), deg(-10.0)], roll: [deg(-100.0), deg(10.0)], ..GimbalLimits::default() };
    let e = scene_err(Camera::table1(), Platform::table1(), invalid, None, &circle(0.0, 0.0, 1.0));
    assert!(has(&e, "gimbal.pitch_limits_deg", "below the maximum") && has(&e, "gimbal.roll_limits_deg", "[-90, 90]"), "{e:?}");
}

#[test]
fn footprints_reaching_the_horizon() {
    // 60 km ahead of a 5 km platform the line of sight is 85° from nadir: the
    // cameras needed would see past the horizon.
    let (s, c) = Platform::table1().heading.sin_cos();
    let far = circle(60_000.0 * s, 60_000.0 * c, 100.0);
    let sc = stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), None, &far).unwrap();
    for m in Method::ALL {
        match plan(m, &sc, &PlanOptions::default()) {
            Err(PlanError::Invalid(_)) => {
                let (f, msg) = plan_err(&sc, m).unwrap();
                assert!(f == "roi" && msg.contains("horizon"), "{m:?}: {f}: {msg}")
            }
            // Flood fill's and the sidewinder's grids are centred on the
            // ROI, so their one row can stay just below the horizon where
            // the bands of the others cannot; every footprint must then be
            // bounded.
            Ok(cov) if matches!(m, Method::FloodFill | Method::Sidewinder) => {
                assert!(cov.cells.iter().all(|c| sc.platform().footprint(sc.camera(), c.orientation).is_some()), "{cov:?}")
            }
            other => panic!("{m:?}: {other:?}"),
        }
    }
}

#[test]
fn the_cell_cap() {
    let sc = stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), &circle(0.0, 0.0, 5000.0))
        .unwrap();
    for m in Method::ALL {
        let full = plan(m, &sc, &PlanOptions::default()).unwrap().cells.len();
        assert!(full > 20);
        assert_eq!(plan(m, &sc, &PlanOptions { max_cells: full, ..PlanOptions::default() }).unwrap().cells.len(), full);
        assert_eq!(
            plan(m, &sc, &PlanOptions { max_cells: 20, ..PlanOptions::default() }),
            Err(PlanError::TooManyCells { limit: 20 }),
            "{m:?}"
        );
    }
}

fn ring(pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    pts.to_vec()
}

fn part(outer: &[[f64; 2]], holes: &[&[[f64; 2]]]) -> PolygonShape {
    PolygonShape { vertices: ring(outer), holes: holes.iter().map(|h| ring(h)).collect() }
}

const OUTER: [[f64; 2]; 4] = [[0.0, 0.0], [2000.0, 0.0], [2000.0, 2000.0], [0.0, 2000.0]];

#[test]
fn region_refusals_name_the_ring_and_vertex() {
    let holed =
        |holes: &[&[[f64; 2]]]| roi_err(&RoiShape::Polygon { vertices: ring(&OUTER), holes: holes.iter().map(|h| ring(h)).collect() });
    let multi = |parts: Vec<PolygonShape>| roi_err(&RoiShape::MultiPolygon { polygons: parts });
    let hole = [[500.0, 500.0], [900.0, 500.0], [900.0, 900.0], [500.0, 900.0]];
    // Fewer than 3 distinct vertices, non-finite numbers, in a hole.
    assert!(has(&holed(&[&hole, &[[1.0, 1.0], [2.0, 2.0], [1.0, 1.0]]]), "roi.holes_m[1]", "at least 3 distinct"));
    assert!(has(&holed(&[&[[500.0, 500.0], [f64::NAN, 500.0], [900.0, 900.0]]]), "roi.holes_m[0][1]", "finite"));
    assert!(has(&holed(&[&[[500.0, 500.0], [2e9, 500.0], [900.0, 900.0]]]), "roi.holes_m[0][1]", "within"));
    // A self-intersecting hole: the message says which edges cross.
    let e = holed(&[&[[500.0, 500.0], [900.0, 900.0], [900.0, 500.0], [500.0, 900.0]]]);
    assert!(has(&e, "roi.holes_m[0][0]", "the edge from vertex 0 to 1 crosses the edge from vertex 2 to 3"), "{e:?}");
    // A hole outside its outer ring, one crossing it, two overlapping.
    assert!(has(&holed(&[&[[3000.0, 0.0], [3500.0, 0.0], [3500.0, 500.0]]]), "roi.holes_m[0]", "not inside"));
    let e = holed(&[&[[1500.0, 500.0], [2500.0, 500.0], [2500.0, 900.0], [1500.0, 900.0]]]);
    assert!(has(&e, "roi.holes_m[0][0]", "crosses the edge from vertex 1 to 2 of roi.vertices_m"), "{e:?}");
    assert!(has(&holed(&[&hole, &[[600.0, 600.0], [700.0, 600.0], [700.0, 700.0]]]), "roi.holes_m[1]", "overlaps the hole roi.holes_m[0]"));
    let e = holed(&[&hole, &[[800.0, 800.0], [1200.0, 800.0], [1200.0, 1200.0]]]);
    assert!(has(&e, "roi.holes_m[1][0]", "crosses the edge from vertex 1 to 2 of roi.holes_m[0]"), "{e:?}");
    // Parts that overlap, by containment or by crossing; an empty list.
    let inner = [[100.0, 100.0], [300.0, 100.0], [300.0, 300.0]];
    assert!(has(
        &multi(vec![part(&OUTER, &[]), part(&inner, &[])]),
        "roi.polygons[1].vertices_m",
        "overlaps the polygon roi.polygons[0].vertices_m"
    ));
    let e = multi(vec![part(&OUTER, &[]), part(&[[1900.0, 100.0], [2500.0, 100.0], [2500.0, 300.0]], &[])]);
    assert!(has(&e, "roi.polygons[1].vertices_m[0]", "crosses"), "{e:?}");
    assert!(has(&multi(vec![]), "roi.polygons", "at least one"));
    assert!(has(&multi(vec![part(&OUTER, &[&[[5.0, 5.0], [f64::INFINITY, 5.0], [9.0, 9.0]]])]), "roi.polygons[0].holes_m[0][1]", "finite"));
    // An island in a lake is not an overlap; a hole touching the outer ring in a point is fine.
    let lake = [[200.0, 200.0], [1800.0, 200.0], [1800.0, 1800.0], [200.0, 1800.0]];
    let island = [[900.0, 900.0], [1100.0, 900.0], [1100.0, 1100.0], [900.0, 1100.0]];
    let ok = |roi: RoiShape| {
        stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), &roi).map(|_| ())
    };
    assert_eq!(ok(RoiShape::MultiPolygon { polygons: vec![part(&OUTER, &[&lake]), part(&island, &[])] }), Ok(()));
    assert_eq!(
        ok(RoiShape::Polygon { vertices: ring(&OUTER), holes: vec![ring(&[[0.0, 1000.0], [500.0, 900.0], [500.0, 1100.0]])] }),
        Ok(())
    );
    // Too many vertices is refused before any quadratic work.
    let many: Vec<[f64; 2]> = (0..20_000).map(|k| [f64::from(k).cos() * 1000.0, f64::from(k).sin() * 1000.0]).collect();
    assert!(has(&roi_err(&RoiShape::Polygon { vertices: many, holes: vec![] }), "roi", "more than the 10000"));
}
