//! `grid_fill` for a pan–tilt gimbal: the ablation's fixed steps on the
//! rings' scanning sphere. Rows of pitch one vertical field of view apart
//! from the ROI's steepest line of sight (the first row centred half a
//! field above it), in each row yaws one horizontal field of view apart
//! anchored at yaw 0, and every cell whose footprint meets the ROI with
//! positive area kept. Like the roll–pitch grid it is not a proven cover:
//! rows that abut along their centre lines leave gaps at the corners.

use super::polar::Local;
use crate::budget::Budget;
use crate::coverage::scanline_fill::{Rows, kept};
use crate::coverage::{Coverage, MARGIN, PlanError, PlanOptions, Scene};
use crate::geometry::{GimbalKind, Orientation};
use std::f64::consts::{FRAC_PI_2, PI};

/// The `grid_fill` cells of a `yaw_pitch` scene.
pub(in crate::coverage) fn plan(scene: &Scene, opts: &PlanOptions, budget: &Budget) -> Result<Coverage, PlanError> {
    let local = Local::new(scene);
    let (near, far) = local.radii();
    let h = scene.platform().altitude;
    let elevation = |r: f64| if r <= 0.0 { -FRAC_PI_2 } else { -(h / r).atan() };
    let (lo, hi) = (elevation(near) - MARGIN, elevation(far) + MARGIN);
    let cam = scene.camera();
    let (fy, fx) = (cam.fov_pitch(), cam.fov_roll());
    let rows = ((hi - lo) / fy).ceil().max(1.0);
    let g = scene.gimbal();
    let (y0, y1) = if g.yaw_continuous() { (-PI, PI) } else { (g.yaw[0], g.yaw[1]) };
    let (j0, j1) = ((y0 / fx).ceil() as i64, (y1 / fx).floor() as i64);
    if rows > opts.max_cells as f64 || (j1 - j0) as f64 > opts.max_cells as f64 {
        return Err(PlanError::TooManyCells { limit: opts.max_cells });
    }
    // Where a footprint reaching the horizon is kept (to be refused).
    let over = local.yaw_ranges(near, far);
    let over_roi = |yaw: f64| over.iter().any(|&(s, l)| (yaw - s).rem_euclid(std::f64::consts::TAU) <= l);
    let mut kept_cells = Rows::new(opts.max_cells);
    for k in 0..rows as usize {
        budget.check()?;
        let pitch = lo + fy / 2.0 + fy * k as f64;
        for j in j0..=j1 {
            let yaw = fx * j as f64;
            // A continuous turn's lattice closes on itself: yaw π is −π.
            if g.yaw_continuous() && yaw >= PI - 1e-12 && j > j0 {
                continue;
            }
            let o = Orientation { pitch, roll: yaw };
            if kept(scene, &GimbalKind::YawPitch.rotation(o), || over_roi(yaw)) {
                kept_cells.keep(o)?;
            }
        }
        kept_cells.end_row();
    }
    Ok(kept_cells.done())
}
