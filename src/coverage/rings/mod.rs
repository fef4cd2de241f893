//! AHG for a pan–tilt gimbal (`yaw_pitch`): the paper's zones and calipers
//! on the scanning sphere whose poles lie on the body's down axis.
//!
//! Constant pitch is a circle around the nadir point on the ground and
//! constant yaw a ray from it, so the zones are rings, the polar cap is a
//! disk at nadir, and a yaw turns a footprint about the nadir point
//! without changing its shape. For a ring `r1 ≤ ρ ≤ r2` and a pitch `θ`
//! the inscribed band of the paper becomes the widest sector
//! `|α| ≤ w` of the ring inside the footprint at yaw 0 (`sector.rs`:
//! both bounding arcs inside the convex footprint, which then holds their
//! hull and so the sector). The zonal caliper is the ROI's yaw range in
//! the ring, exactly (the angles its boundary there sweeps); the stares of a ring step by at most `2w`
//! across it. The meridional caliper chooses each ring's outer radius and
//! pitch to cover the most radius per stare, estimated on a polar raster of
//! the ROI: the estimate only steers, the cover is exact either way.

pub(super) mod grid;
mod polar;
mod raster;
mod sector;

use super::{Cell, Coverage, MARGIN, PlanError, PlanOptions, Scene, roi_refused};
use crate::budget::Budget;
use crate::field::{Axis, Field, Invalid, Reason};
use crate::geometry::Orientation;
use polar::{Local, wrap};
use sector::{Optics, Samples};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Outer radii tried for each ring.
const CANDIDATES: usize = 7;
/// Finer outer radii tried either side of the best coarse one.
const FINE_CANDIDATES: usize = 2;

/// Stares of half-width `w` covering an arc of `len`.
fn stares_for(len: f64, w: f64) -> usize {
    if w >= PI {
        1
    } else if len >= TAU {
        (TAU / (2.0 * w)).ceil().max(1.0) as usize
    } else {
        ((len + 2.0 * MARGIN) / (2.0 * w)).ceil().max(1.0) as usize
    }
}

/// AHG's cells for a `yaw_pitch` scene: rings from the ROI's nearest
/// point out to its farthest, each with its own pitch and yaw step.
pub(super) fn plan(scene: &Scene, opts: &PlanOptions, budget: &Budget) -> Result<Coverage, PlanError> {
    let local = Local::new(scene);
    let (near, far) = local.radii();
    let g = scene.gimbal();
    let (lo, hi) = (g.pitch[0].max(-FRAC_PI_2), g.pitch[1].min(0.0));
    if lo >= hi {
        return Err(Invalid::new(Field::ROI, Reason::BeyondReach { axis: Axis::Pitch, need: [-FRAC_PI_2, 0.0], limits: g.pitch }).into());
    }
    let optics = Optics::new(scene, lo, hi);
    let mut cells = Vec::new();
    let mut r1 = if near <= MARGIN { 0.0 } else { near * (1.0 - 1e-12) };
    let mut zone = 0;
    let mut boundary = None;
    while r1 < far {
        budget.check()?;
        // The farthest outer radius some pitch reaches from this inner one.
        let top = optics.reach(r1).min(far * (1.0 + 1e-9) + MARGIN);
        if top <= r1 * (1.0 + 1e-9) + 1e-6 {
            return Err(roi_refused(
                "the ROI reaches so far from the nadir point that no pitch within the limits covers its next ring (too close to the horizon)",
            ));
        }
        // The outer radius covering the most radius per stare, each
        // candidate scored at its best sampled pitch: coarse steps over
        // (r1, top], then finer ones about the best.
        let mut choice = (f64::INFINITY, top, 0.0, 0.0);
        let samples = Samples::new(&optics, r1);
        let from = local.raster.reaching(r1);
        let try_r2 = |r2: f64, choice: &mut (f64, f64, f64, f64)| {
            // A ring needs a stare at least: one too narrow to win even so
            // is not scored.
            if 1.0 / (r2.min(far) - r1).max(1e-9) > choice.0 {
                return;
            }
            let (theta, w) = samples.best(&optics, r2);
            if w > 0.0 {
                let score = local.raster.estimate(&from, r2, w).max(1) as f64 / (r2.min(far) - r1).max(1e-9);
                if score < choice.0 || (score == choice.0 && r2 > choice.1) {
                    *choice = (score, r2, theta, w);
                }
            }
        };
        // Widest first, so that the narrow ones can be skipped: the choice
        // (the lowest score, the widest of equals) is the same either way.
        let coarse = (top - r1) / CANDIDATES as f64;
        for k in (1..=CANDIDATES).rev() {
            try_r2(r1 + coarse * k as f64, &mut choice);
        }
        let centre = choice.1;
        for k in 1..=FINE_CANDIDATES {
            let off = coarse * k as f64 / (FINE_CANDIDATES + 1) as f64;
            for r2 in [centre - off, centre + off] {
                if r2 > r1 && r2 <= top {
                    try_r2(r2, &mut choice);
                }
            }
        }
        let (_, r2, sampled, w) = choice;
        if w <= 0.0 {
            return Err(roi_refused("no pitch within the limits covers the ROI's ring (too close to the horizon)"));
        }
        // The chosen ring's pitch refined (never narrower than sampled).
        let (theta, w) = samples.refine(&optics, r2, sampled);
        let ranges = local.ring_ranges(r1, r2, &mut boundary);
        if w >= PI && !ranges.is_empty() {
            // The whole ring in one stare, at any yaw.
            cells.push(Cell { orientation: Orientation { pitch: theta, roll: 0f64.clamp(g.yaw[0], g.yaw[1]) }, zone });
        } else {
            for (start, len) in ranges {
                let n = stares_for(len, w);
                if cells.len() + n > opts.max_cells {
                    return Err(PlanError::TooManyCells { limit: opts.max_cells });
                }
                let (start, len) = if len >= TAU { (-PI, TAU) } else { (start - MARGIN, len + 2.0 * MARGIN) };
                let yaw0 = yaw_in_limits(g, start, len)?;
                for k in 0..n {
                    let yaw = yaw0 + len * (2 * k + 1) as f64 / (2 * n) as f64;
                    cells.push(Cell {
                        orientation: Orientation { pitch: theta, roll: if g.yaw_continuous() { wrap(yaw) } else { yaw } },
                        zone,
                    });
                }
            }
        }
        if cells.len() > opts.max_cells {
            return Err(PlanError::TooManyCells { limit: opts.max_cells });
        }
        zone += 1;
        r1 = r2;
    }
    Ok(Coverage { cells, zones: zone })
}

/// The start of the yaw range `(start, len)` as the gimbal's yaw limits
/// hold it (any turn of it, when they are continuous).
fn yaw_in_limits(g: &crate::geometry::GimbalLimits, start: f64, len: f64) -> Result<f64, PlanError> {
    if g.yaw_continuous() {
        return Ok(start);
    }
    for k in [0.0, 1.0, -1.0, 2.0, -2.0] {
        let s = start + k * TAU;
        if s >= g.yaw[0] && s + len <= g.yaw[1] {
            return Ok(s);
        }
    }
    Err(Invalid::new(Field::ROI, Reason::BeyondReach { axis: Axis::Yaw, need: [start, start + len], limits: g.yaw }).into())
}
