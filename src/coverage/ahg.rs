//! Dual-caliper planners: AHG (Sec. 4) and its fixed-stride ablation.

use super::zones::{StackError, ZoneModel, refine_stack, seamless_stack};
use super::{Cell, Coverage, MARGIN, PlanError, PlanOptions, Scene};
use crate::geometry::{FieldError, Orientation};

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
        StackError::Stalled => PlanError::Invalid(vec![FieldError::new(
            "roi",
            "the ROI reaches so far ahead or behind that zones can no longer be stacked (too close to the horizon)",
        )]),
    }
}

pub(crate) fn plan(scene: &Scene, opts: &PlanOptions, strides: Strides) -> Result<Coverage, PlanError> {
    let cam = &scene.camera;
    let s = &scene.sphere;
    let model = ZoneModel::new(cam);
    // Meridional curved caliper: the extreme latitudes, slightly widened.
    let (lo, hi) = (s.lat_min - MARGIN, s.lat_max + MARGIN);
    let first = model.pitch_for_band_start(lo);
    let last = model.pitch_for_band_end(hi);
    let zones = match strides {
        Strides::Adaptive => {
            let stack = seamless_stack(&model, first, hi, opts.max_cells).map_err(|e| stack_error(e, opts))?;
            refine_stack(&model, first, last, stack.len())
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
    };
    let fixed_roll_step = zones.iter().map(|&t| cam.zonal_step(model.base_low(t))).fold(f64::INFINITY, f64::min);
    let mut cells = Vec::new();
    let mut zone_index = 0;
    for &theta in &zones {
        opts.budget.check()?;
        let (b_lo, b_hi) = model.band(theta);
        // Zonal straight caliper on this zone's slice.
        let Some((west, east)) = s.zonal_caliper(cam, b_lo, b_hi, theta) else {
            continue;
        };
        let (west, east) = (west - MARGIN, east + MARGIN);
        let step = match strides {
            Strides::Adaptive => cam.zonal_step(model.base_low(theta)),
            Strides::Fixed => fixed_roll_step,
        };
        // Eq. 34–36 with geometry.md reading 3: one camera at the midpoint of
        // a slice narrow enough for one, else an even stride from W to E.
        let n = if east <= west { 1.0 } else { 1.0 + ((east - west) / step).ceil() };
        if cells.len() as f64 + n > opts.max_cells as f64 {
            return Err(PlanError::TooManyCells { limit: opts.max_cells });
        }
        let n = n as usize;
        if n == 1 {
            cells.push(Cell { orientation: Orientation { pitch: theta, roll: 0.5 * (west + east) }, zone: zone_index });
        } else {
            let stride = (east - west) / (n - 1) as f64;
            cells.extend((0..n).map(|j| Cell {
                orientation: Orientation { pitch: theta, roll: if j + 1 == n { east } else { west + stride * j as f64 } },
                zone: zone_index,
            }));
        }
        zone_index += 1;
    }
    Ok(Coverage { cells, zones: zone_index })
}
