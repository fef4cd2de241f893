//! The coverage rate by convex pieces against geo's boolean operations
//! (the oracle): on every sample of the reproduction dataset and on the
//! generated regions, for complete plans, plans with cells taken out and
//! the gappy fill baselines.
//!
//! geo's operations run on a fixed-point grid (i_overlay snaps to 32-bit
//! integers over the inputs' extent), so they are themselves exact only to
//! about 1e-9 of a region's area, and plans with many cells taken out
//! leave long gap boundaries where they drift further (up to 2e-7 seen).
//! Where the two differ by more than 1e-9 the uncovered area is computed
//! once more in exact rational arithmetic (the footprints' and ROI's f64
//! coordinates taken exactly), and the convex pieces must agree with that
//! to 1e-12.

use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use stepstare::api::dto::RoiDto;
use stepstare::coverage::{Method, PlanOptions, Scene, plan};
use stepstare::dataset::table1_scene;
use stepstare::geometry::{RoiClipper, RoiShape};
use stepstare::metrics::footprints;

fn dataset() -> Vec<RoiShape> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/reproduction/dataset.json")).unwrap();
    let entries: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap();
    entries
        .iter()
        .map(|e| stepstare::api::convert::roi(&serde_json::from_value::<RoiDto>(e["roi"].clone()).unwrap(), None).unwrap())
        .collect()
}

/// Footprint sets of a scene: AHG's, AHG's with every third cell out,
/// AHG's without its first cell, and grid_fill's (gappy off nadir).
fn variants(scene: &Scene) -> Vec<Vec<[[f64; 2]; 4]>> {
    let ahg = footprints(scene, &plan(Method::Ahg, scene, &PlanOptions::default()).unwrap());
    let thinned: Vec<_> = ahg.iter().enumerate().filter(|(i, _)| i % 3 != 1).map(|(_, f)| *f).collect();
    let first_out = ahg[1..].to_vec();
    let fill = footprints(scene, &plan(Method::GridFill, scene, &PlanOptions::default()).unwrap());
    vec![ahg, thinned, first_out, fill]
}

type Q = BigRational;

fn q(v: f64) -> Q {
    Q::from_float(v).expect("finite")
}

fn q_area(v: &[[Q; 2]]) -> Q {
    let n = v.len();
    let mut s = Q::zero();
    for i in 0..n {
        let (a, b) = (&v[i], &v[(i + 1) % n]);
        s += &a[0] * &b[1] - &b[0] * &a[1];
    }
    s / Q::from_integer(2.into())
}

/// The coverage rate in exact rational arithmetic: the ROI's convex pieces
/// (a circle's circumscribed polygon, a polygon, a region's triangles from
/// the same ear cut) minus each footprint by half-plane splits, nothing
/// dropped as a sliver.
fn exact_rate(scene: &Scene, fps: &[[[f64; 2]; 4]]) -> f64 {
    let clipper = RoiClipper::new(scene.roi());
    let origin = clipper.origin();
    let scale = q(clipper.scale());
    let mut pieces: Vec<(Vec<[Q; 2]>, bool)> =
        clipper.pieces().iter().map(|(p, sign)| (p.iter().map(|v| [q(v[0]), q(v[1])]).collect(), *sign > 0.0)).collect();
    for (p, _) in &mut pieces {
        if q_area(p) < Q::zero() {
            p.reverse();
        }
    }
    let signed =
        |pieces: &[(Vec<[Q; 2]>, bool)]| -> Q { pieces.iter().map(|(p, outer)| if *outer { q_area(p) } else { -q_area(p) }).sum() };
    let total = signed(&pieces);
    for fp in fps {
        let mut quad: Vec<[Q; 2]> = fp.iter().map(|v| [(q(v[0]) - q(origin[0])) / &scale, (q(v[1]) - q(origin[1])) / &scale]).collect();
        if q_area(&quad) < Q::zero() {
            quad.reverse();
        }
        let mut next = Vec::new();
        for (piece, outer) in pieces {
            let mut rest = piece;
            for e in 0..4 {
                let (a, b) = (&quad[e], &quad[(e + 1) % 4]);
                let d = [&b[0] - &a[0], &b[1] - &a[1]];
                let side = |p: &[Q; 2]| &d[0] * (&p[1] - &a[1]) - &d[1] * (&p[0] - &a[0]);
                let (mut inside, mut outside) = (Vec::new(), Vec::new());
                let n = rest.len();
                for i in 0..n {
                    let (p, r) = (&rest[i], &rest[(i + 1) % n]);
                    let (sp, sr) = (side(p), side(r));
                    if !sp.is_negative() {
                        inside.push(p.clone());
                    }
                    if !sp.is_positive() {
                        outside.push(p.clone());
                    }
                    if (sp.is_positive() && sr.is_negative()) || (sp.is_negative() && sr.is_positive()) {
                        let t = &sp / (&sp - &sr);
                        let x = [&p[0] + &t * (&r[0] - &p[0]), &p[1] + &t * (&r[1] - &p[1])];
                        inside.push(x.clone());
                        outside.push(x);
                    }
                }
                if outside.len() >= 3 && q_area(&outside).is_positive() {
                    next.push((outside, outer));
                }
                if inside.len() < 3 || !q_area(&inside).is_positive() {
                    break;
                }
                rest = inside;
            }
        }
        pieces = next;
    }
    let uncovered = signed(&pieces);
    (Q::one() - uncovered / total).to_f64().expect("a rate")
}

fn agree(rois: &[RoiShape]) -> (usize, f64) {
    let mut worst = 0.0f64;
    let mut partial = 0;
    let mut beyond = 0;
    for (i, roi) in rois.iter().enumerate() {
        let scene = table1_scene(roi).unwrap();
        let clipper = RoiClipper::new(scene.roi());
        for (k, fps) in variants(&scene).iter().enumerate() {
            let fast = clipper.coverage_rate(fps);
            let exact = clipper.coverage_rate_boolean(fps);
            let d = (fast - exact).abs();
            assert!(d <= 1e-6, "ROI #{i} variant {k}: pieces {fast}, boolean operations {exact}");
            if d > 1e-9 {
                let rational = exact_rate(&scene, fps);
                assert!(
                    (fast - rational).abs() <= 1e-12,
                    "ROI #{i} variant {k}: pieces {fast}, exact {rational}, boolean operations {exact}"
                );
                beyond += 1;
            }
            worst = worst.max(d);
            partial += usize::from(exact < 1.0 - 1e-6);
            if k == 0 {
                assert_eq!(fast, 1.0, "ROI #{i}: a complete AHG plan is exactly 1");
            }
        }
    }
    eprintln!("{beyond} footprint sets differ from the boolean operations by more than 1e-9 (checked exactly)");
    (partial, worst)
}

#[test]
fn agrees_with_boolean_operations_on_the_reproduction_dataset() {
    let rois = dataset();
    assert_eq!(rois.len(), 800);
    let (partial, worst) = agree(&rois);
    // The thinned plans leave real gaps: the comparison is not all ones.
    assert!(partial > 1000, "{partial} partial plans");
    eprintln!("800 ROIs × 4 footprint sets: {partial} incomplete, worst difference {worst:e}");
}

#[test]
fn agrees_with_boolean_operations_on_regions() {
    let rois: Vec<RoiShape> = stepstare::dataset::regions::generate(5, 20).into_iter().map(|(_, r)| r).collect();
    let (partial, worst) = agree(&rois);
    assert!(partial > 100, "{partial} partial plans");
    eprintln!("{} regions × 4 footprint sets: {partial} incomplete, worst difference {worst:e}", rois.len());
}

/// Plans of hundreds to thousands of cells (the sensor narrowed to a few
/// pixels across, long thin footprints; a long lens, small ones), where
/// the footprints are first sorted into a grid of tiles: complete plans
/// are exactly 1 and thinned ones agree with the boolean operations.
#[test]
fn big_plans_agree_with_boolean_operations() {
    use stepstare::geometry::{Camera, GimbalLimits, Platform};
    let circle = RoiShape::Circle { center: [1200.0, -300.0], radius: 900.0 };
    let ring = |c: [f64; 2], r: f64, n: usize| -> Vec<[f64; 2]> {
        (0..n).map(|k| std::f64::consts::TAU * k as f64 / n as f64).map(|a| [c[0] + r * a.cos(), c[1] + r * a.sin()]).collect()
    };
    let holed = RoiShape::Polygon { vertices: ring([900.0, 200.0], 1000.0, 40), holes: vec![ring([700.0, 300.0], 300.0, 12)] };
    let narrow = |pixels_x| Camera { pixels_x, ..Camera::table1() };
    let long_lens = Camera { focal_length: 0.4, ..Camera::table1() };
    let mut checked = 0;
    for (camera, roi) in [(narrow(8), &circle), (narrow(4), &circle), (narrow(16), &holed), (long_lens, &holed)] {
        let scene = stepstare::planner::scene(camera, Platform::table1(), GimbalLimits::default(), None, roi).unwrap();
        let fps = footprints(&scene, &plan(Method::Ahg, &scene, &PlanOptions::default()).unwrap());
        assert!(fps.len() >= 300, "{} cells", fps.len());
        let clipper = RoiClipper::new(scene.roi());
        assert_eq!(clipper.coverage_rate(&fps), 1.0, "{} cells: a complete plan is exactly 1", fps.len());
        for keep in [3, 7] {
            let thinned: Vec<_> = fps.iter().enumerate().filter(|(i, _)| i % keep != 1).map(|(_, f)| *f).collect();
            let fast = clipper.coverage_rate(&thinned);
            let boolean = clipper.coverage_rate_boolean(&thinned);
            assert!(fast < 1.0 - 1e-4, "thinning leaves gaps");
            // The boolean operations' own error grows with the gaps'
            // boundary (see the top), and exact arithmetic is out of reach
            // at this size (pieces of growing rationals): the grid must
            // agree with them to their error, and to rounding with the
            // same subtraction made without a grid (footprints in chunks
            // below the grid's threshold), which the tests above check
            // exactly. Both drop pieces below 1e-13 of the area as rounding,
            // the grid a few more (its tiles' cuts), so they agree to 1e-10.
            assert!((fast - boolean).abs() <= 1e-6, "{} cells, every {keep}th out: pieces {fast}, boolean {boolean}", fps.len());
            let mut rest = clipper.convex_cover().clone();
            for chunk in clipper.local_quads(&thinned).chunks(40) {
                rest = rest.remainder(chunk, || Ok::<(), ()>(())).unwrap();
            }
            let flat = 1.0 - rest.area() / clipper.convex_cover().area();
            assert!((fast - flat).abs() <= 1e-10, "{} cells, every {keep}th out: grid {fast}, without {flat}", fps.len());
            checked += 1;
        }
    }
    assert_eq!(checked, 8);
}
