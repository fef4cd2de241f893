//! Grid + scanline fill planners (the ablations without dual calipers).
//!
//! Rows of equal pitch are laid over the ROI's latitude range; in each row
//! the roll lattice `j · step` (anchored at roll 0, the ground track) is
//! scanned across the ROI's roll range and every cell whose footprint meets
//! the ROI with positive area is kept. For a convex ROI the kept cells of a
//! row are one contiguous run, so this is the scanline flood fill seeded in
//! every row.

use super::ahg::stack_error;
use super::zones::{ZoneModel, seamless_stack};
use super::{Cell, Coverage, MARGIN, PlanError, PlanOptions, Scene};
use crate::budget::Budget;
use crate::geometry::Orientation;
use nalgebra::Matrix3;

/// Which grid the fill runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Grid {
    /// `shg_fill`: the seamless stack of Eq. 17 from the ROI's southern
    /// extreme (no λ refinement), roll step `g(θ_base_l)` per zone.
    Seamless,
    /// `grid_fill`: rows `θ_y` apart from the ROI's southern extreme (first
    /// row centred `θ_y/2` above it), roll step `θ_x`.
    Fixed,
}

/// Whether the fill keeps the lattice cell whose camera `r` turns (body
/// frame): when its footprint meets the ROI with positive area. A
/// footprint reaching the horizon is never a valid cell; where the ROI
/// needs one (`over_roi`: its outer angle is over the ROI) it is kept, so
/// that the horizon check refuses the plan instead of leaving a silent
/// hole.
pub(super) fn kept(scene: &Scene, r: &Matrix3<f64>, over_roi: impl FnOnce() -> bool) -> bool {
    let h = scene.platform.altitude;
    let mut quad = [[0.0; 2]; 4];
    for (q, c) in quad.iter_mut().zip(scene.camera.sensor_corners()) {
        let d = r * c;
        if !crate::geometry::meets_ground(&d) {
            return over_roi();
        }
        *q = [h * d.x / d.z, h * d.y / d.z];
    }
    scene.sphere().meets(&quad)
}

/// The cells a fill keeps, row by row: zones number the rows that kept
/// any, and no more than the cap are kept.
pub(super) struct Rows {
    cells: Vec<Cell>,
    zone: usize,
    row_start: usize,
    max_cells: usize,
}

impl Rows {
    pub(super) fn new(max_cells: usize) -> Rows {
        Rows { cells: Vec::new(), zone: 0, row_start: 0, max_cells }
    }

    /// Keep `o` in the current row.
    pub(super) fn keep(&mut self, o: Orientation) -> Result<(), PlanError> {
        if self.cells.len() >= self.max_cells {
            return Err(PlanError::TooManyCells { limit: self.max_cells });
        }
        self.cells.push(Cell { orientation: o, zone: self.zone });
        Ok(())
    }

    /// Close the current row.
    pub(super) fn end_row(&mut self) {
        if self.cells.len() > self.row_start {
            self.zone += 1;
            self.row_start = self.cells.len();
        }
    }

    pub(super) fn done(self) -> Coverage {
        Coverage { cells: self.cells, zones: self.zone }
    }
}

pub(crate) fn plan(scene: &Scene, opts: &PlanOptions, grid: Grid, budget: &Budget) -> Result<Coverage, PlanError> {
    let cam = &scene.camera;
    let s = &scene.sphere();
    let (lo, hi) = (s.lat_min - MARGIN, s.lat_max + MARGIN);
    let rows: Vec<(f64, f64)> = match grid {
        Grid::Seamless => {
            let model = ZoneModel::new(cam);
            let first = model.pitch_for_band_start(lo);
            seamless_stack(&model, first, hi, opts.max_cells)
                .map_err(|e| stack_error(e, opts))?
                .into_iter()
                .map(|t| (t, cam.zonal_step(model.base_low(t))))
                .collect()
        }
        Grid::Fixed => {
            let (fy, fx) = (cam.fov_pitch(), cam.fov_roll());
            let n = ((hi - lo) / fy).ceil().max(1.0);
            if n > opts.max_cells as f64 {
                return Err(PlanError::TooManyCells { limit: opts.max_cells });
            }
            (0..n as usize).map(|k| (lo + fy / 2.0 + fy * k as f64, fx)).collect()
        }
    };
    let mut kept_cells = Rows::new(opts.max_cells);
    for &(pitch, step) in &rows {
        budget.check()?;
        let j0 = (s.lon_min / step).floor() as i64 - 2;
        let j1 = (s.lon_max / step).ceil() as i64 + 2;
        for j in j0..=j1 {
            // A narrow field of view makes rows of millions of lattice points.
            if (j - j0) % 1024 == 1023 {
                budget.check()?;
            }
            let o = Orientation { pitch, roll: step * j as f64 };
            if kept(scene, &o.rotation(), || o.roll >= s.lon_min - step && o.roll <= s.lon_max + step) {
                kept_cells.keep(o)?;
            }
        }
        kept_cells.end_row();
    }
    Ok(kept_cells.done())
}
