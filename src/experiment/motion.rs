//! The reproduction's table beyond the paper: AHG flown from a moving
//! platform (docs/geometry.md, "Time"), by speed along the heading.

use super::table1_request;
use crate::budget::Budget;
use crate::coverage::Method;
use crate::dataset::Sample;
use crate::geometry::Orientation;
use crate::metrics::coverage_rate_of;
use crate::path::{PathKind, Timing};
use crate::planner::{Equipment, Limits, plan};
use std::fmt::Write as _;

/// Speeds of the table, m/s.
pub const SPEEDS: [f64; 5] = [0.0, 20.0, 40.0, 60.0, 80.0];

/// The gimbal of the table: 60 deg/s, 200 deg/s², settling 20 ms; 10 ms stares.
pub fn table_timing() -> Timing {
    let r = 60f64.to_radians();
    Timing { rate: [r, r], accel: Some([200f64.to_radians(); 2]), settle: 0.02, exposure: 0.01, wraps: false }
}

/// The Table 1 equipment with the table's gimbal.
fn table_equipment() -> Equipment {
    let t = table_timing();
    Equipment { max_rate: Some(t.rate), max_accel: t.accel, settle: Some(t.settle), exposure: Some(t.exposure), ..Equipment::table1() }
}

#[derive(Default)]
struct Row {
    plans: usize,
    refused: usize,
    cells: f64,
    static_cells: f64,
    worst_ratio: f64,
    scan: f64,
    revisit: f64,
    min_cr: f64,
    static_cr: f64,
    static_min_cr: f64,
    static_gaps: usize,
}

/// The markdown section: per speed, over `data`, the moving plans' mean
/// cells (and their ratio to the static plans'), scan time, revisit period
/// and worst CR, and the CR of the static plan flown at that speed.
pub fn speed_table(data: &[Sample], limits: &Limits) -> String {
    let budget = Budget::unlimited();
    let mut rows: Vec<Row> = SPEEDS.iter().map(|_| Row { min_cr: 1.0, static_min_cr: 1.0, ..Row::default() }).collect();
    for s in data {
        let request = |velocity| {
            let base = table1_request(&s.roi, Method::Ahg, PathKind::Tour);
            plan(&crate::planner::Request { equipment: table_equipment(), velocity, ..base }, limits, &budget)
        };
        let Ok(still) = request([0.0, 0.0]) else { continue };
        let Some(still_schedule) = &still.schedule else { continue };
        let angles: Vec<Orientation> = still.coverage.cells.iter().map(|c| c.orientation).collect();
        let scene = &still.scene;
        let pf = *scene.platform();
        let (sh, ch) = pf.heading.sin_cos();
        for (row, &speed) in rows.iter_mut().zip(&SPEEDS) {
            let v = [speed * sh, speed * ch];
            // The static plan flown: same angles and schedule, the platform moving.
            let flown: Vec<[[f64; 2]; 4]> =
                angles.iter().zip(&still_schedule.time).filter_map(|(o, t)| pf.moved(v, *t).footprint(scene.camera(), *o)).collect();
            let static_cr = coverage_rate_of(scene.roi(), &flown);
            let (cells, scan, revisit, cr) = if speed == 0.0 {
                (still.coverage.cells.len(), still_schedule.scan_time, still_schedule.revisit.unwrap_or(0.0), static_cr)
            } else {
                match request(v) {
                    Ok(m) => {
                        let sched = m.schedule.as_ref().expect("a moving plan has a schedule");
                        (
                            m.coverage.cells.len(),
                            sched.scan_time,
                            sched.revisit.unwrap_or(0.0),
                            coverage_rate_of(scene.roi(), &m.footprints),
                        )
                    }
                    Err(_) => {
                        row.refused += 1;
                        continue;
                    }
                }
            };
            row.plans += 1;
            row.cells += cells as f64;
            row.static_cells += still.coverage.cells.len() as f64;
            row.worst_ratio = row.worst_ratio.max(cells as f64 / still.coverage.cells.len() as f64);
            row.scan += scan;
            row.revisit += revisit;
            row.min_cr = row.min_cr.min(cr);
            row.static_cr += static_cr;
            row.static_min_cr = row.static_min_cr.min(static_cr);
            row.static_gaps += usize::from(static_cr < 1.0 - 1e-9);
        }
    }
    let mut out = String::new();
    let _ = writeln!(out, "## A moving platform (beyond the paper)\n");
    let _ = writeln!(
        out,
        "AHG + tour on every sample, flown along the heading with a 60 deg/s, 200 deg/s² gimbal settling 20 ms and 10 ms stares \
(`stepstare::planner::moving`: shrunk virtual sensor at mid-scan, cells re-aimed at their ground targets, accepted only when complete by exact clipping). \
\"Static flown\" is the static plan's stares, angles and schedule unchanged, with the platform moving.\n"
    );
    let _ = writeln!(
        out,
        "| speed | plans | refused | mean cells | × static | worst × | mean scan | mean revisit | min CR | static flown: mean CR | min CR | with gaps |"
    );
    let _ = writeln!(out, "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for (row, speed) in rows.iter().zip(SPEEDS) {
        let n = row.plans.max(1) as f64;
        let _ = writeln!(
            out,
            "| {speed:.0} m/s | {} | {} | {:.2} | {:.3} | {:.2} | {:.3} s | {:.3} s | {:.10} | {:.4} % | {:.4} % | {} |",
            row.plans,
            row.refused,
            row.cells / n,
            row.cells / row.static_cells.max(1.0),
            row.worst_ratio,
            row.scan / n,
            row.revisit / n,
            row.min_cr,
            100.0 * row.static_cr / n,
            100.0 * row.static_min_cr,
            row.static_gaps
        );
    }
    out
}
