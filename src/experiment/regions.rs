//! The reproduction's region table (beyond the paper): AHG on concave
//! regions, regions with holes and several parts, against AHG on the
//! region's convex hull and against the parts planned alone; and
//! `fewest_cells` on the same regions against AHG and the lower bound.

use super::table1_request;
use crate::budget::Budget;
use crate::coverage::Method;
use crate::dataset::regions::{Family, generate};
use crate::geometry::{Roi, RoiShape};
use crate::path::PathKind;
use crate::planner::{Limits, Planned, plan};
use std::fmt::Write as _;

/// One region's measurements.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionResult {
    /// Its family.
    pub family: Family,
    /// AHG's cells on the region.
    pub cells: usize,
    /// AHG's cells on its convex hull.
    pub hull_cells: usize,
    /// The sum of AHG's cells on each part alone (the region's own for one part).
    pub parts_cells: usize,
    /// Coverage rate by exact clipping.
    pub coverage_rate: f64,
    /// Planning time, microseconds.
    pub time_us: f64,
    /// `fewest_cells`' cells.
    pub fewest_cells: usize,
    /// `fewest_cells`' coverage rate by exact clipping.
    pub fewest_coverage_rate: f64,
    /// `fewest_cells`' planning time, milliseconds.
    pub fewest_ms: f64,
    /// The proven lower bound on any complete plan's cells.
    pub lower_bound: Option<usize>,
}

fn planned(shape: &RoiShape, method: Method, limits: &Limits) -> Option<Planned> {
    plan(&table1_request(shape, method, PathKind::None), limits, &Budget::unlimited()).ok()
}

fn cells_of(shape: &RoiShape, limits: &Limits) -> Option<usize> {
    planned(shape, Method::Ahg, limits).map(|p| p.coverage.cells.len())
}

/// Plan `shape` and its comparisons; `None` when it cannot be planned.
pub fn measure(family: Family, shape: &RoiShape, limits: &Limits) -> Option<RegionResult> {
    let ahg = planned(shape, Method::Ahg, limits)?;
    let (hull_cells, parts_cells) = match ahg.scene.roi() {
        Roi::Region(r) => {
            let hull = cells_of(&RoiShape::Polygon { vertices: r.hull(), holes: vec![] }, limits)?;
            let parts = r
                .parts()
                .iter()
                .map(|p| cells_of(&RoiShape::Polygon { vertices: p.outer.clone(), holes: p.holes.clone() }, limits))
                .sum::<Option<usize>>()?;
            (hull, parts)
        }
        _ => (ahg.coverage.cells.len(), ahg.coverage.cells.len()),
    };
    let fewest = planned(shape, Method::FewestCells, limits)?;
    Some(RegionResult {
        family,
        cells: ahg.coverage.cells.len(),
        hull_cells,
        parts_cells,
        coverage_rate: ahg.coverage_rate,
        time_us: ahg.times.coverage.as_secs_f64() * 1e6,
        fewest_cells: fewest.coverage.cells.len(),
        fewest_coverage_rate: fewest.coverage_rate,
        fewest_ms: fewest.times.coverage.as_secs_f64() * 1e3,
        lower_bound: fewest.cell_count_lower_bound,
    })
}

/// Every family's regions from `seed`, measured.
pub fn run(seed: u64, per_family: usize, limits: &Limits) -> Vec<RegionResult> {
    generate(seed, per_family).iter().filter_map(|(f, s)| measure(*f, s, limits)).collect()
}

/// The median of `v` (the upper one of an even count; 0 for none).
pub(super) fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { 0.0 } else { v[v.len() / 2] }
}

/// The markdown section over `results`.
pub fn table(results: &[RegionResult], command: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "## Regions: concave, holes, several parts (beyond the paper)\n");
    let _ = writeln!(
        out,
        "AHG generalised to regions (`coverage/ahg/regions.rs`) on generated regions in the Table 1 scene (`dataset::regions`), \
against AHG on each region's convex hull and the parts planned alone, and `fewest_cells` against AHG and the proven lower bound LB. \
CR by exact clipping. Produced by `{command}`.\n"
    );
    let _ = writeln!(
        out,
        "| family | regions | mean cells | mean hull cells | mean × hull | worst × hull | × parts alone | min CR | median time | fewest × AHG | fewest min CR | LB × AHG | fewest median |"
    );
    let _ = writeln!(out, "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    let mut row = |name: &str, rs: &[&RegionResult]| {
        let n = rs.len().max(1) as f64;
        let ratio = |r: &&RegionResult| r.cells as f64 / r.hull_cells as f64;
        let _ = writeln!(
            out,
            "| {name} | {} | {:.2} | {:.2} | {:.3} | {:.3} | {:.3} | {:.10} | {:.1} µs | {:.3} | {:.10} | {:.3} | {:.1} ms |",
            rs.len(),
            rs.iter().map(|r| r.cells as f64).sum::<f64>() / n,
            rs.iter().map(|r| r.hull_cells as f64).sum::<f64>() / n,
            rs.iter().map(ratio).sum::<f64>() / n,
            rs.iter().map(ratio).fold(0.0, f64::max),
            rs.iter().map(|r| r.cells as f64).sum::<f64>() / rs.iter().map(|r| r.parts_cells as f64).sum::<f64>().max(1.0),
            rs.iter().map(|r| r.coverage_rate).fold(1.0, f64::min),
            median(rs.iter().map(|r| r.time_us).collect()),
            rs.iter().map(|r| r.fewest_cells as f64 / r.cells as f64).sum::<f64>() / n,
            rs.iter().map(|r| r.fewest_coverage_rate).fold(1.0, f64::min),
            rs.iter().map(|r| r.lower_bound.map_or(f64::NAN, |b| b as f64) / r.cells as f64).sum::<f64>() / n,
            median(rs.iter().map(|r| r.fewest_ms).collect()),
        );
    };
    for f in Family::ALL {
        let rs: Vec<&RegionResult> = results.iter().filter(|r| r.family == f).collect();
        row(f.name(), &rs);
    }
    let all: Vec<&RegionResult> = results.iter().collect();
    row("all", &all);
    out
}
