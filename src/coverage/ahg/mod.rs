//! Dual-caliper planners: AHG (Sec. 4) and its fixed-stride ablation, on
//! the paper's circles and convex polygons here and on regions in
//! [`regions`].

pub(crate) mod regions;

use super::slice::SphereRoi;
use super::zones::{StackError, ZoneModel, refine_stack, seamless_stack};
use super::{Cell, Coverage, MARGIN, PlanError, PlanOptions, Scene, roi_refused};
use crate::budget::Budget;
use crate::geometry::{Camera, Orientation};

/// How the zones and the cameras inside them are spaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Strides {
    /// AHG: the seamless recursion of Eq. 17 refined by λ (Eq. 30), and each
    /// zone's own roll step `g(θ_base_l)` (Eq. 9).
    Adaptive,
    /// `grid_dco`: one pitch step and one roll step for the whole grid, the
    /// smallest seamless steps over the ROI's latitude range, so the grid is
    /// still complete; the calipers then place and compress it the same way.
    Fixed,
}

pub(crate) fn stack_error(e: StackError, opts: &PlanOptions) -> PlanError {
    match e {
        StackError::TooMany => PlanError::TooManyCells { limit: opts.max_cells },
        StackError::Stalled => {
            roi_refused("the ROI reaches so far ahead or behind that zones can no longer be stacked (too close to the horizon)")
        }
    }
}

/// AHG or `grid_dco` on a circle or convex polygon scene.
pub(crate) fn plan(scene: &Scene, opts: &PlanOptions, strides: Strides, budget: &Budget) -> Result<Coverage, PlanError> {
    plan_sphere(&scene.camera, scene.sphere(), opts, strides, budget)
}

/// The zone pitches of AHG (`Adaptive`: the seamless stack refined by λ)
/// or of `grid_dco` (`Fixed`) over the latitude range of `s`.
pub(crate) fn zone_stack(model: &ZoneModel, s: &SphereRoi, opts: &PlanOptions, strides: Strides) -> Result<Vec<f64>, PlanError> {
    // Meridional curved caliper: the extreme latitudes, slightly widened.
    let (lo, hi) = (s.lat_min - MARGIN, s.lat_max + MARGIN);
    let first = model.pitch_for_band_start(lo);
    let last = model.pitch_for_band_end(hi);
    Ok(match strides {
        Strides::Adaptive => {
            let stack = seamless_stack(model, first, hi, opts.max_cells).map_err(|e| stack_error(e, opts))?;
            refine_stack(model, first, last, stack.len())
        }
        Strides::Fixed => {
            if model.band(first).1 >= hi {
                vec![first]
            } else {
                // The seamless step shrinks away from the equator (it peaks at
                // θ = −θ_y/2), so over [first, last] it is smallest at an end.
                let step = (model.next(first) - first).min(model.next(last) - last);
                if step.is_nan() || step <= 1e-12 {
                    return Err(stack_error(StackError::Stalled, opts));
                }
                let n = 1.0 + ((last - first) / step).ceil();
                if n > opts.max_cells as f64 {
                    return Err(PlanError::TooManyCells { limit: opts.max_cells });
                }
                let n = n as usize;
                let spacing = (last - first) / (n - 1) as f64;
                (0..n).map(|k| if k + 1 == n { last.max(first + spacing * k as f64) } else { first + spacing * k as f64 }).collect()
            }
        }
    })
}

/// The roll step of each zone: its own `g(θ_base_l)` (Eq. 9) for AHG, the
/// smallest of them for the fixed grid.
pub(crate) fn roll_steps(cam: &Camera, model: &ZoneModel, zones: &[f64], strides: Strides) -> Vec<f64> {
    let own: Vec<f64> = zones.iter().map(|&t| cam.zonal_step(model.base_low(t))).collect();
    match strides {
        Strides::Adaptive => own,
        Strides::Fixed => {
            let fixed = own.iter().copied().fold(f64::INFINITY, f64::min);
            vec![fixed; zones.len()]
        }
    }
}

/// The cameras of one run: Eq. 34–36 with docs/geometry.md reading 3, one
/// camera at the midpoint of a slice narrow enough for one, else an even
/// stride from W to E.
pub(crate) fn run_rolls(west: f64, east: f64, step: f64) -> impl Iterator<Item = f64> {
    let n = run_len(west, east, step);
    let stride = if n > 1 { (east - west) / (n - 1) as f64 } else { 0.0 };
    (0..n).map(move |j| {
        if n == 1 {
            0.5 * (west + east)
        } else if j + 1 == n {
            east
        } else {
            west + stride * j as f64
        }
    })
}

/// Cameras in the run from `west` to `east` (as [`run_rolls`] places them).
pub(crate) fn run_len(west: f64, east: f64, step: f64) -> usize {
    if east <= west { 1 } else { 1 + ((east - west) / step).ceil() as usize }
}

/// AHG or `grid_dco` on a circle or convex polygon (the paper's method).
pub(crate) fn plan_sphere(
    cam: &Camera,
    s: &SphereRoi,
    opts: &PlanOptions,
    strides: Strides,
    budget: &Budget,
) -> Result<Coverage, PlanError> {
    let model = ZoneModel::new(cam);
    let zones = zone_stack(&model, s, opts, strides)?;
    let steps = roll_steps(cam, &model, &zones, strides);
    let mut cells = Vec::new();
    let mut zone_index = 0;
    for (&theta, &step) in zones.iter().zip(&steps) {
        budget.check()?;
        let (b_lo, b_hi) = model.band(theta);
        // Zonal straight caliper on this zone's slice.
        let Some((west, east)) = s.zonal_caliper(cam, b_lo, b_hi, theta) else {
            continue;
        };
        let (west, east) = (west - MARGIN, east + MARGIN);
        let n = if east <= west { 1.0 } else { 1.0 + ((east - west) / step).ceil() };
        if cells.len() as f64 + n > opts.max_cells as f64 {
            return Err(PlanError::TooManyCells { limit: opts.max_cells });
        }
        cells.extend(run_rolls(west, east, step).map(|roll| Cell { orientation: Orientation { pitch: theta, roll }, zone: zone_index }));
        zone_index += 1;
    }
    Ok(Coverage { cells, zones: zone_index })
}
