//! Rotation paths on real plans: exact tours against brute force and
//! Held–Karp, boustrophedon permutations, and answers whose path length can
//! be recomputed from the angles they carry.

use stepstare::api::{self, PlanRequest, PlanResponse};
use stepstare::budget::Budget;
use stepstare::coverage::{Cell, Method, PlanOptions, plan};
use stepstare::dataset::RoiSampler;
use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};
use stepstare::path::is_permutation;
use stepstare::path::oracle::brute_force_tour as brute_force;
use stepstare::path::{Chebyshev, CostMatrix, PathKind, TourOptions, held_karp, path_length, solve};

fn cells_of(roi: &RoiShape, method: Method) -> Vec<Cell> {
    let sc = stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), roi).unwrap();
    plan(method, &sc, &PlanOptions::default()).unwrap().cells
}

#[test]
fn tours_of_real_plans_are_optimal() {
    let mut s = RoiSampler::table1(99);
    let (mut small, mut medium) = (0, 0);
    let methods = [Method::Ahg, Method::GridFill, Method::ShgFill, Method::GridDco];
    for k in 0..4000 {
        if small >= 60 && medium >= 30 {
            break;
        }
        let roi = if k % 2 == 0 { s.circle() } else { s.polygon() };
        let cells = cells_of(&roi, methods[k % 4]);
        let n = cells.len();
        if !(2..=13).contains(&n) || (n <= 9 && small >= 60) || (n > 9 && medium >= 30) {
            continue;
        }
        let costs = CostMatrix::new(&cells, &Chebyshev);
        let p = solve(PathKind::Tour, &cells, &Chebyshev, &TourOptions::default(), &Budget::unlimited()).unwrap().unwrap();
        assert!(is_permutation(&p.order, n) && p.closed && p.optimal);
        assert!((p.length - path_length(&costs, &p.order, true)).abs() < 1e-12);
        let want = if n <= 9 {
            small += 1;
            brute_force(&costs)
        } else {
            medium += 1;
            held_karp(&costs).1
        };
        assert!((p.length - want).abs() < 1e-12, "n = {n}: {} vs {want}", p.length);
        let b = solve(PathKind::Boustrophedon, &cells, &Chebyshev, &TourOptions::default(), &Budget::unlimited()).unwrap().unwrap();
        assert!(is_permutation(&b.order, n) && !b.closed);
        // Closing the open path gives a tour, which cannot beat the optimum.
        assert!(b.length + costs.get(b.order[n - 1], b.order[0]) >= want - 1e-12);
    }
    assert!(small >= 60 && medium >= 30, "found {small} small and {medium} medium plans");
}

fn request(roi: &str, path: &str) -> PlanRequest {
    let text = format!(
        r#"{{"profile": {{"camera": {}}}, "platform": {{"altitude_m": 5000, "heading_deg": 20}}, "roi": {roi}, "path": "{path}"}}"#,
        crate::common::camera()
    );
    api::parse_plan_request(&text).unwrap()
}

/// The JSON answer of a request with its profile inline.
fn answer(req: &PlanRequest) -> PlanResponse {
    let (planned, output) = api::plan(req, req.profile.as_ref().unwrap(), None, &Default::default(), &Budget::unlimited()).unwrap();
    api::render::json::response(&planned, &output).unwrap()
}

#[test]
fn answers_carry_recomputable_paths() {
    let roi = r#"{"type": "polygon", "vertices_m": [[-1500, -1000], [2500, -800], [2000, 1800], [-1200, 1500]]}"#;
    for kind in ["tour", "boustrophedon"] {
        let ans = answer(&request(roi, kind));
        let path = ans.path.as_ref().expect("a path was asked for");
        assert!(is_permutation(&path.order, ans.cells.len()));
        let angle = |i: usize| (ans.cells[i].pitch_deg, ans.cells[i].roll_deg.unwrap());
        let leg = |a: usize, b: usize| (angle(a).0 - angle(b).0).abs().max((angle(a).1 - angle(b).1).abs());
        let mut len: f64 = path.order.windows(2).map(|w| leg(w[0], w[1])).sum();
        if path.closed {
            len += leg(path.order[path.order.len() - 1], path.order[0]);
        }
        assert!((len - path.length_deg).abs() < 1e-9, "{kind}: {len} vs {}", path.length_deg);
        assert_eq!(ans.metrics.path_length_deg, Some(path.length_deg));
        let m = &ans.metrics;
        let stages = m.coverage_time_us + m.path_time_us.unwrap() + m.coverage_rate_time_us;
        assert!(m.coverage_rate_time_us > 0.0 && stages <= m.total_time_us + 1e-9 && m.total_time_us - stages < 20.0, "{m:?}");
        assert_eq!(path.closed, kind == "tour");
    }
    let none = answer(&request(roi, "none"));
    assert!(none.path.is_none() && none.metrics.path_length_deg.is_none() && none.metrics.path_time_us.is_none());
}

#[test]
fn single_cell_plans_have_trivial_paths() {
    let roi = r#"{"type": "circle", "center_m": [100, 100], "radius_m": 5}"#;
    for kind in ["tour", "boustrophedon"] {
        let ans = answer(&request(roi, kind));
        assert_eq!(ans.cells.len(), 1);
        let path = ans.path.unwrap();
        assert_eq!(path.order, vec![0]);
        assert_eq!(path.length_deg, 0.0);
    }
}
