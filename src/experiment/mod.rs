//! The paper's experiments (Sec. 5): every method on every dataset sample,
//! and the markdown report of Tables 2–7, Fig. 13 and the headline claims.
//!
//! Pure computation apart from the wall clock: the caller generates the
//! dataset, shows progress and writes the files. Every plan goes through
//! the planner ([`crate::planner::plan`]), exactly as the service makes
//! it; its stage times are the tables' times.

pub mod fewest;
pub mod kinds;
pub mod motion;
pub mod regions;
mod report;
pub mod terrain;

pub use report::{RunInfo, report};

use crate::budget::Budget;
use crate::coverage::Method;
use crate::dataset::{RoiKind, Sample};
use crate::geometry::{Platform, RoiShape};
use crate::path::PathKind;
use crate::planner::{Equipment, Limits, Planned, Request, plan};

/// Methods of Tables 3–7 (the paper's comparison), in its column order.
pub const COMPARED: [Method; 4] = [Method::Ahg, Method::FloodFill, Method::Pso, Method::Sidewinder];

/// Table 2's SHG/DCO combinations: (SHG, DCO, method).
pub const ABLATIONS: [(bool, bool, Method); 4] =
    [(false, false, Method::GridFill), (true, false, Method::ShgFill), (false, true, Method::GridDco), (true, true, Method::Ahg)];

/// A plan counts as complete when its clipped coverage rate is this close to 1.
pub const COMPLETE: f64 = 1.0 - 1e-9;

/// Timing repetitions for the fast methods (the median is kept); PSO runs once.
pub(crate) const REPEATS: usize = 5;

/// One method on one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The method.
    pub method: Method,
    /// Number of cells (NC).
    pub cells: usize,
    /// Coverage rate by clipping (CR), 0..=1.
    pub coverage_rate: f64,
    /// Coverage computation time (CCT), validation included, milliseconds.
    pub coverage_ms: f64,
    /// Boustrophedon path: length (degrees) and path time (ms); `None` for PSO.
    pub boustrophedon: Option<(f64, f64)>,
    /// Branch-and-bound tour: length (degrees) and path time (ms); `None`
    /// for the ablations, which Table 2 compares by coverage only.
    pub tour: Option<(f64, f64)>,
}

/// Every method on one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleResult {
    /// The sample's id.
    pub id: usize,
    /// ROI type.
    pub kind: RoiKind,
    /// Group 1..=10.
    pub group: usize,
    /// One outcome per method of [`COMPARED`], then the ablations not in
    /// it, then [`Method::FewestCells`].
    pub outcomes: Vec<Outcome>,
    /// The proven lower bound on any complete plan's cells.
    pub lower_bound: Option<usize>,
}

impl SampleResult {
    /// The outcome of `m`.
    pub fn of(&self, m: Method) -> &Outcome {
        self.outcomes.iter().find(|o| o.method == m).expect("every method ran")
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The Table 1 request of `roi` with `method` and `path`.
pub fn table1_request(roi: &RoiShape, method: Method, path: PathKind) -> Request {
    Request { method, path, ..Request::new(Equipment::table1(), Platform::table1(), roi.clone()) }
}

/// `req` planned `repeats` times: the last plan, and the median coverage
/// and path times in milliseconds.
fn planned(req: &Request, limits: &Limits, repeats: usize) -> Result<(Planned, f64, f64), crate::planner::PlanError> {
    let (mut coverage, mut path, mut last) = (Vec::new(), Vec::new(), None);
    for _ in 0..repeats.max(1) {
        let p = plan(req, limits, &Budget::unlimited())?;
        coverage.push(p.times.coverage.as_secs_f64() * 1e3);
        path.push(p.times.path.as_secs_f64() * 1e3);
        last = Some(p);
    }
    Ok((last.expect("planned at least once"), median(coverage), median(path)))
}

/// Run every method on `sample`. Panics only if a method fails on a Table 1
/// sample, which would be a bug worth stopping the run for.
pub fn run_sample(sample: &Sample, limits: &Limits) -> SampleResult {
    let mut methods: Vec<Method> = COMPARED.to_vec();
    methods.extend(ABLATIONS.iter().map(|a| a.2).filter(|m| !COMPARED.contains(m)));
    methods.push(Method::FewestCells);
    let mut outcomes = Vec::new();
    let mut lower_bound = None;
    for method in methods {
        let repeats = if matches!(method, Method::Pso | Method::FewestCells) { 1 } else { REPEATS };
        let compared = COMPARED.contains(&method);
        let run = |path: PathKind| {
            planned(&table1_request(&sample.roi, method, path), limits, repeats)
                .unwrap_or_else(|e| panic!("{} on sample {}: {e}", method.name(), sample.id))
        };
        // The compared methods' coverage is timed in their tour runs.
        let (p, coverage_ms, tour_ms) = run(if compared { PathKind::Tour } else { PathKind::None });
        let length_deg = |p: &Planned| p.path_length.map_or(0.0, |l| l.angle.to_degrees());
        let tour = compared.then(|| (length_deg(&p), tour_ms));
        let boustrophedon = (compared && method != Method::Pso).then(|| {
            let (b, _, ms) = run(PathKind::Boustrophedon);
            (length_deg(&b), ms)
        });
        if method == Method::FewestCells {
            lower_bound = p.cell_count_lower_bound;
        }
        outcomes.push(Outcome { method, cells: p.coverage.cells.len(), coverage_rate: p.coverage_rate, coverage_ms, boustrophedon, tour });
    }
    SampleResult { id: sample.id, kind: sample.kind, group: sample.group, outcomes, lower_bound }
}
