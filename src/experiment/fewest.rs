//! The reproduction's `fewest_cells` table (beyond the paper): its cells
//! against AHG, PSO (ours and the paper's Table 4) and the proven lower
//! bound, per type and group.

use super::{COMPLETE, SampleResult};
use crate::coverage::Method;
use crate::dataset::{GROUPS, RoiKind};
use std::fmt::Write as _;

/// The paper's PSO cell counts (Table 4), circles then polygons, per group.
const PAPER_PSO: [[f64; GROUPS]; 2] =
    [[6.0, 6.6, 7.3, 7.2, 9.9, 11.0, 11.4, 11.7, 12.6, 14.2], [5.8, 6.3, 6.5, 8.0, 8.2, 8.8, 9.8, 10.7, 11.6, 12.9]];

/// Beyond the paper: `fewest_cells` against AHG, PSO (ours and the
/// paper's) and the proven lower bound, per group.
pub fn table(results: &[SampleResult]) -> String {
    let mut out = String::from(
        "## Beyond the paper: fewest cells\n\n\
         `fewest_cells` (complete coverage, remove-and-repair from AHG's plan) against AHG, PSO (ours, CR ≥ 98 %;\n\
         the paper's Table 4 in brackets) and the proven lower bound LB on any complete plan (solid angle and\n\
         boundary packing). Mean NC per group; `× AHG` is the mean of the per-sample ratios; `= LB` counts the\n\
         samples where the plan meets the bound (proven optimal); times are one run per sample (ms).\n\n\
         | type | group | AHG | PSO (paper) | fewest | × AHG | LB | LB × AHG | = LB | CR = 1 | median ms | max ms |\n\
         | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    for (k, kind) in RoiKind::ALL.into_iter().enumerate() {
        for g in (1..=GROUPS).map(Some).chain([None]) {
            let rows: Vec<&SampleResult> = results.iter().filter(|r| r.kind == kind && g.is_none_or(|g| r.group == g)).collect();
            if rows.is_empty() {
                continue;
            }
            let mean = |f: &dyn Fn(&SampleResult) -> f64| rows.iter().map(|r| f(r)).sum::<f64>() / rows.len() as f64;
            let cells = |r: &SampleResult, m: Method| r.of(m).cells as f64;
            let bound = |r: &SampleResult| r.lower_bound.map_or(f64::NAN, |b| b as f64);
            let mut ms: Vec<f64> = rows.iter().map(|r| r.of(Method::FewestCells).coverage_ms).collect();
            ms.sort_by(f64::total_cmp);
            let paper = g.map_or_else(|| PAPER_PSO[k].iter().sum::<f64>() / GROUPS as f64, |g| PAPER_PSO[k][g - 1]);
            let _ = writeln!(
                out,
                "| {} | {} | {:.2} | {:.2} ({paper:.1}) | {:.2} | {:.3} | {:.2} | {:.3} | {}/{} | {}/{} | {:.1} | {:.1} |",
                kind.name(),
                g.map_or("all".to_string(), |g| g.to_string()),
                mean(&|r| cells(r, Method::Ahg)),
                mean(&|r| cells(r, Method::Pso)),
                mean(&|r| cells(r, Method::FewestCells)),
                mean(&|r| cells(r, Method::FewestCells) / cells(r, Method::Ahg)),
                mean(&bound),
                mean(&|r| bound(r) / cells(r, Method::Ahg)),
                rows.iter().filter(|r| r.lower_bound == Some(r.of(Method::FewestCells).cells)).count(),
                rows.len(),
                rows.iter().filter(|r| r.of(Method::FewestCells).coverage_rate >= COMPLETE).count(),
                rows.len(),
                ms[ms.len() / 2],
                ms[ms.len() - 1]
            );
        }
    }
    out
}
