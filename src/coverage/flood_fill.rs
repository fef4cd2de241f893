//! Flood fill (FF), the paper's first baseline (Sec. 5.4, after [51]).
//!
//! A rectangular grid of orientations with the uniform stride
//! `ξ = (θ_y, θ_x)` in pitch and roll, anchored at the line of sight through
//! the ROI's centroid, is explored by a scanline flood fill from that seed.
//! A cell is kept when its footprint meets the ROI with positive area,
//! decided by exact polygon clipping (the paper's collision test). With fixed
//! strides the footprints of neighbouring cells need not overlap off nadir,
//! so FF may leave gaps: it is not complete, and its coverage rate says so.

use super::{Cell, Coverage, PlanError, PlanOptions, Scene};
use crate::budget::Budget;
use crate::geometry::{Orientation, RoiClipper};
use std::collections::HashMap;

/// A point inside the ROI: its centre (a convex polygon's vertex mean, a
/// region's interior point of its first part).
pub(crate) fn roi_center(scene: &Scene) -> [f64; 2] {
    roi_seeds(scene)[0]
}

/// A point inside each part of the ROI.
fn roi_seeds(scene: &Scene) -> Vec<[f64; 2]> {
    match scene.roi() {
        crate::geometry::Roi::Circle { center, .. } => vec![*center],
        crate::geometry::Roi::Polygon { vertices } => {
            let n = vertices.len() as f64;
            let s = vertices.iter().fold([0.0, 0.0], |a, v| [a[0] + v[0], a[1] + v[1]]);
            vec![[s[0] / n, s[1] / n]]
        }
        crate::geometry::Roi::Region(r) => r.parts().iter().map(|p| p.interior_point()).collect(),
    }
}

pub(crate) fn plan(scene: &Scene, opts: &PlanOptions, budget: &Budget) -> Result<Coverage, PlanError> {
    let cam = scene.camera();
    let platform = scene.platform();
    let (step_pitch, step_roll) = (cam.fov_pitch(), cam.fov_roll());
    let (seed_pitch, seed_roll) = platform.local_to_sphere(platform.to_local(roi_center(scene)));
    let clipper = RoiClipper::new(scene.roi());
    let orientation = |i: i64, j: i64| Orientation { pitch: seed_pitch + step_pitch * i as f64, roll: seed_roll + step_roll * j as f64 };
    let mut known: HashMap<(i64, i64), bool> = HashMap::new();
    // Far enough that the fill can never run away: a cell beyond the
    // horizon is never kept, so rows and columns are bounded by ±90°.
    let reach = |i: i64, j: i64| (seed_pitch + step_pitch * i as f64).abs() < 1.6 && (seed_roll + step_roll * j as f64).abs() < 1.6;
    let s = scene.sphere();
    let mut meets = |i: i64, j: i64| -> bool {
        *known.entry((i, j)).or_insert_with(|| {
            let o = orientation(i, j);
            match platform.footprint(cam, o) {
                Some(quad) => reach(i, j) && clipper.overlap(&quad) > 0.0,
                // A footprint past the horizon cannot be clipped. Where the
                // ROI's angular extent reaches the cell it is needed: keep it
                // so that the horizon check refuses the plan instead of
                // leaving a silent hole.
                None => {
                    reach(i, j)
                        && o.pitch - step_pitch / 2.0 <= s.lat_max
                        && o.pitch + step_pitch / 2.0 >= s.lat_min
                        && o.roll - step_roll / 2.0 <= s.lon_max
                        && o.roll + step_roll / 2.0 >= s.lon_min
                }
            }
        })
    };
    let mut kept: Vec<(i64, i64)> = Vec::new();
    let mut filled: std::collections::HashSet<(i64, i64)> = std::collections::HashSet::new();
    // One seed per part of a region, on the first seed's lattice.
    let mut stack: Vec<(i64, i64)> = roi_seeds(scene)
        .into_iter()
        .rev()
        .map(|p| {
            let (pitch, roll) = platform.local_to_sphere(platform.to_local(p));
            (((pitch - seed_pitch) / step_pitch).round() as i64, ((roll - seed_roll) / step_roll).round() as i64)
        })
        .collect();
    while let Some((i, j)) = stack.pop() {
        // Every new cell costs a clipping: ask the budget at each run.
        budget.check()?;
        if filled.contains(&(i, j)) || !meets(i, j) {
            continue;
        }
        // Scanline: take the whole run of the row through (i, j) at once.
        // The run counts against the cap as it grows: with a narrow field of
        // view one row can hold millions of cells before the horizon.
        let room = opts.max_cells.saturating_sub(kept.len()) as i64;
        let too_many = || PlanError::TooManyCells { limit: opts.max_cells };
        let (mut l, mut r) = (j, j);
        while !filled.contains(&(i, l - 1)) && meets(i, l - 1) {
            l -= 1;
            if r - l >= room {
                return Err(too_many());
            }
        }
        while !filled.contains(&(i, r + 1)) && meets(i, r + 1) {
            r += 1;
            if r - l >= room {
                return Err(too_many());
            }
        }
        for k in l..=r {
            filled.insert((i, k));
            kept.push((i, k));
            if kept.len() > opts.max_cells {
                return Err(PlanError::TooManyCells { limit: opts.max_cells });
            }
        }
        // Seed the rows above and below, diagonal neighbours included: a
        // row's run may start one column beyond the previous row's.
        for ni in [i - 1, i + 1] {
            for k in (l - 1)..=(r + 1) {
                if !filled.contains(&(ni, k)) && meets(ni, k) {
                    stack.push((ni, k));
                }
            }
        }
    }
    kept.sort_unstable();
    let mut cells = Vec::with_capacity(kept.len());
    let mut zone = 0;
    for (n, &(i, j)) in kept.iter().enumerate() {
        if n > 0 && kept[n - 1].0 != i {
            zone += 1;
        }
        cells.push(Cell { orientation: orientation(i, j), zone });
    }
    let zones = if cells.is_empty() { 0 } else { zone + 1 };
    Ok(Coverage { cells, zones })
}
