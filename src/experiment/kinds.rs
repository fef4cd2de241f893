//! The reproduction's kinematics table (beyond the paper): AHG for every
//! gimbal kind over the reproduction dataset, with each kind's cells, its
//! coverage rate by exact clipping and its planning time against the
//! paper's `roll_pitch` on the same ROIs.

use super::regions::median;
use super::table1_request;
use crate::budget::Budget;
use crate::coverage::Method;
use crate::dataset::Sample;
use crate::geometry::GimbalKind;
use crate::path::PathKind;
use crate::planner::{Limits, plan};
use std::fmt::Write as _;

/// Every kind, the paper's first.
pub const KINDS: [GimbalKind; 3] = [GimbalKind::RollPitch, GimbalKind::PitchRoll, GimbalKind::YawPitch];

/// One ROI planned for every kind of [`KINDS`], in that order.
#[derive(Debug, Clone, PartialEq)]
pub struct KindsResult {
    /// The sample's id.
    pub id: usize,
    /// Cells per kind.
    pub cells: [usize; 3],
    /// Coverage rate per kind, by exact clipping.
    pub coverage_rate: [f64; 3],
    /// Planning time (validation, the estimate and the cells) per kind,
    /// microseconds.
    pub time_us: [f64; 3],
}

/// Plan every sample for every kind; a sample some kind cannot plan is
/// reported with no cells and a coverage rate of 0 (the table shows it).
pub fn run(data: &[Sample], limits: &Limits) -> Vec<KindsResult> {
    data.iter()
        .map(|s| {
            let mut r = KindsResult { id: s.id, cells: [0; 3], coverage_rate: [0.0; 3], time_us: [0.0; 3] };
            for (k, kind) in KINDS.iter().enumerate() {
                let mut req = table1_request(&s.roi, Method::Ahg, PathKind::None);
                req.equipment.kind = *kind;
                if let Ok(p) = plan(&req, limits, &Budget::unlimited()) {
                    r.cells[k] = p.coverage.cells.len();
                    r.coverage_rate[k] = p.coverage_rate;
                    r.time_us[k] = p.times.coverage.as_secs_f64() * 1e6;
                }
            }
            r
        })
        .collect()
}

/// The markdown section over `results`.
pub fn table(results: &[KindsResult], command: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "## Beyond the paper: every gimbal kind\n");
    let _ = writeln!(
        out,
        "AHG for each `gimbal.kind` on the reproduction dataset's ROIs in the Table 1 scene: `pitch_roll` planned as the roll-pitch \
problem a quarter turn on with the sensor transposed, `yaw_pitch` in rings about the nadir point (`coverage/rings/`). Cells and time \
against `roll_pitch` on the same ROI; CR by exact clipping; time is validation, the estimate and the cells, one run. Produced by `{command}`.\n"
    );
    let _ =
        writeln!(out, "| kind | ROIs | cells | mean × roll_pitch | worst × roll_pitch | min CR | median time | median time × roll_pitch |");
    let _ = writeln!(out, "| --- | --- | --- | --- | --- | --- | --- | --- |");
    for (k, kind) in KINDS.iter().enumerate() {
        let planned: Vec<&KindsResult> = results.iter().filter(|r| r.cells[k] > 0 && r.cells[0] > 0).collect();
        let n = planned.len().max(1) as f64;
        let ratio = |r: &&KindsResult| r.cells[k] as f64 / r.cells[0] as f64;
        let _ = writeln!(
            out,
            "| {} | {} of {} | {} | {:.3} | {:.3} | {:.10} | {:.1} µs | {:.2} |",
            kind.name(),
            planned.len(),
            results.len(),
            planned.iter().map(|r| r.cells[k]).sum::<usize>(),
            planned.iter().map(ratio).sum::<f64>() / n,
            planned.iter().map(ratio).fold(0.0, f64::max),
            results.iter().map(|r| r.coverage_rate[k]).fold(1.0, f64::min),
            median(planned.iter().map(|r| r.time_us[k]).collect()),
            median(planned.iter().map(|r| r.time_us[k] / r.time_us[0].max(1e-3)).collect()),
        );
    }
    out
}
