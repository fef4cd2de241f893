//! AHG generalised to regions (docs/geometry.md, "Regions beyond the paper"):
//! concave polygons, holes and several parts.
//!
//! Each zone's slice of the region may fall apart into several connected
//! components; each gets its own zonal caliper and its own run of cameras,
//! and neighbouring runs are merged where one run costs fewer cells than
//! two. Several zone stacks are tried and the cheapest plan is kept:
//!
//! - the region's own latitude range, refined by λ (Eq. 30) as AHG does,
//!   and unrefined (the seamless stack of Eq. 17, whose bands overlap less
//!   at the ends);
//! - the stack of the region's convex hull: every slice of the region then
//!   lies in the hull's slice, so no zone needs more cells than AHG on the
//!   hull gives it;
//! - for several parts, every grouping of the parts (up to
//!   [`MAX_GROUPED_PARTS`] parts), each group planned on its own stacks:
//!   two far-apart parts under one stack often cost more than apart.
//!
//! AHG on the convex hull itself is the last candidate, so a region's plan
//! never has more cells than its hull's, and a multipolygon's never more
//! than its parts planned alone.

use super::{Strides, plan_sphere, roll_steps, run_len, run_rolls, stack_error, zone_stack};
use crate::budget::Budget;
use crate::coverage::slice::SphereRoi;
use crate::coverage::zones::{ZoneModel, seamless_stack};
use crate::coverage::{Cell, Coverage, MARGIN, PlanError, PlanOptions, Scene};
use crate::geometry::{Camera, Orientation, Region, Roi};

/// Parts up to which every grouping of the parts is tried (`2^k − 1`
/// groups planned, `3^k` combinations compared); beyond it the parts are
/// planned all together and each alone.
pub const MAX_GROUPED_PARTS: usize = 6;

/// One candidate plan: rows of `(pitch, rolls)`.
type Rows = Vec<(f64, Vec<f64>)>;

fn count(rows: &Rows) -> usize {
    rows.iter().map(|r| r.1.len()).sum()
}

/// AHG (or `grid_dco`, by `strides`) on a region.
pub(crate) fn plan(scene: &Scene, region: &Region, opts: &PlanOptions, strides: Strides, budget: &Budget) -> Result<Coverage, PlanError> {
    let parts = region.parts();
    let k = parts.len();
    // A group of parts on its own: its slices and its hull.
    let group = |members: &mut dyn Iterator<Item = usize>| {
        let r = Region::from_parts(members.map(|i| parts[i].clone()).collect());
        (SphereRoi::new(scene.platform(), &Roi::Region(r.clone())), hull_sphere(scene, &r))
    };
    let whole_hull = hull_sphere(scene, region);
    let whole = |opts: &PlanOptions| plan_one(scene, scene.sphere(), &whole_hull, opts, strides, budget);
    let mut candidates: Vec<Result<Rows, PlanError>> = Vec::new();
    if k == 1 {
        candidates.push(whole(opts));
    } else if k <= MAX_GROUPED_PARTS {
        let full = (1usize << k) - 1;
        let mut best: Vec<Option<Rows>> = vec![None];
        for mask in 1..full {
            let (s, hull) = group(&mut (0..k).filter(|i| mask >> i & 1 == 1));
            best.push(keep(plan_one(scene, &s, &hull, opts, strides, budget))?);
        }
        best.push(keep(whole(opts))?);
        // The cheapest partition of the parts into groups: a dynamic
        // programme over subsets, each subset split by the group that holds
        // its lowest part.
        let size = |m: usize| best[m].as_ref().map_or(usize::MAX, count);
        let mut cost = vec![usize::MAX; full + 1];
        let mut choice = vec![0usize; full + 1];
        cost[0] = 0;
        for mask in 1..=full {
            let low = mask & mask.wrapping_neg();
            let rest = mask ^ low;
            let mut s = rest;
            loop {
                let g = s | low;
                let c = size(g).saturating_add(cost[mask ^ g]);
                if c < cost[mask] {
                    cost[mask] = c;
                    choice[mask] = g;
                }
                if s == 0 {
                    break;
                }
                s = (s - 1) & rest;
            }
        }
        if cost[full] < usize::MAX {
            let mut rows = Rows::new();
            let mut mask = full;
            while mask != 0 {
                let g = choice[mask];
                rows.extend(best[g].iter().flatten().cloned());
                mask ^= g;
            }
            candidates.push(Ok(rows));
        } else {
            candidates.push(Err(PlanError::TooManyCells { limit: opts.max_cells }));
        }
    } else {
        candidates.push(whole(opts));
        let mut apart = Rows::new();
        let mut failed = None;
        for i in 0..k {
            let (s, hull) = group(&mut std::iter::once(i));
            match plan_one(scene, &s, &hull, opts, strides, budget) {
                Ok(rows) => apart.extend(rows),
                Err(PlanError::Cancelled(c)) => return Err(c.into()),
                Err(e) => {
                    failed = Some(e);
                    break;
                }
            }
        }
        candidates.push(failed.map_or(Ok(apart), Err));
    }
    if strides == Strides::Adaptive {
        // AHG on the hull covers the region too: never do worse than it.
        candidates.push(hull_rows(scene, &whole_hull, opts, budget));
    }
    to_coverage(pick(candidates)?, opts)
}

/// A candidate that failed for want of cells or reach is dropped; a
/// cancelled one ends the plan.
fn keep(r: Result<Rows, PlanError>) -> Result<Option<Rows>, PlanError> {
    match r {
        Ok(rows) => Ok(Some(rows)),
        Err(PlanError::Cancelled(c)) => Err(c.into()),
        Err(_) => Ok(None),
    }
}

/// The candidate with the fewest cells (the earliest of equals), or the
/// first failure when none succeeded.
fn pick(candidates: Vec<Result<Rows, PlanError>>) -> Result<Rows, PlanError> {
    let mut best: Option<Rows> = None;
    let mut first_err = None;
    for c in candidates {
        match c {
            Ok(rows) => {
                if best.as_ref().is_none_or(|b| count(&rows) < count(b)) {
                    best = Some(rows);
                }
            }
            Err(PlanError::Cancelled(c)) => return Err(c.into()),
            Err(e) => {
                first_err.get_or_insert(e);
            }
        }
    }
    best.ok_or_else(|| first_err.unwrap_or(PlanError::TooManyCells { limit: 0 }))
}

/// Whether every cell of `rows` is a plan's cell: within the gimbal limits
/// and seeing the ground with all four corners (what the plan's final check
/// demands), so that a stack reaching further out than the region's own is
/// dropped rather than failing the plan.
fn fits(scene: &Scene, rows: &Rows) -> bool {
    rows.iter().all(|(pitch, rolls)| rolls.iter().all(|&roll| scene.cell_problem(Orientation { pitch: *pitch, roll }).is_none()))
}

/// Rows in pitch order become zones; cells run west to east in each.
fn to_coverage(mut rows: Rows, opts: &PlanOptions) -> Result<Coverage, PlanError> {
    if count(&rows) > opts.max_cells {
        return Err(PlanError::TooManyCells { limit: opts.max_cells });
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut cells = Vec::with_capacity(count(&rows));
    for (zone, (pitch, mut rolls)) in rows.into_iter().enumerate() {
        rolls.sort_by(f64::total_cmp);
        cells.extend(rolls.into_iter().map(|roll| Cell { orientation: Orientation { pitch, roll }, zone }));
    }
    let zones = cells.last().map_or(0, |c| c.zone + 1);
    Ok(Coverage { cells, zones })
}

/// The convex hull of `region` as the calipers see it.
fn hull_sphere(scene: &Scene, region: &Region) -> SphereRoi {
    SphereRoi::new(scene.platform(), &Roi::Polygon { vertices: region.hull() })
}

/// AHG on the region's convex hull `hull`, as rows.
fn hull_rows(scene: &Scene, hull: &SphereRoi, opts: &PlanOptions, budget: &Budget) -> Result<Rows, PlanError> {
    let cov = plan_sphere(scene.camera(), hull, opts, Strides::Adaptive, budget)?;
    let mut rows: Rows = Vec::new();
    for c in cov.cells {
        match rows.last_mut() {
            Some((p, r)) if *p == c.orientation.pitch => r.push(c.orientation.roll),
            _ => rows.push((c.orientation.pitch, vec![c.orientation.roll])),
        }
    }
    Ok(rows)
}

/// The cheapest plan of one group of parts (`s`, its convex hull `hull`)
/// over its candidate stacks.
fn plan_one(
    scene: &Scene,
    s: &SphereRoi,
    hull: &SphereRoi,
    opts: &PlanOptions,
    strides: Strides,
    budget: &Budget,
) -> Result<Rows, PlanError> {
    let cam = scene.camera();
    let model = ZoneModel::new(cam);
    let mut stacks = vec![zone_stack(&model, s, opts, strides)];
    if strides == Strides::Adaptive {
        let first = model.pitch_for_band_start(s.lat_min - MARGIN);
        stacks.push(seamless_stack(&model, first, s.lat_max + MARGIN, opts.max_cells).map_err(|e| stack_error(e, opts)));
        stacks.push(zone_stack(&model, hull, opts, strides));
    }
    let mut candidates = Vec::with_capacity(stacks.len());
    let mut tried: Vec<Vec<f64>> = Vec::with_capacity(stacks.len());
    for zones in stacks {
        // The stacks often coincide (one zone; the hull's latitude range
        // equal to the region's): plan each distinct stack once.
        if let Ok(z) = &zones {
            if tried.contains(z) {
                continue;
            }
            tried.push(z.clone());
        }
        candidates.push(
            zones
                .and_then(|z| plan_zones(cam, &model, s, &z, strides, opts, budget))
                .and_then(|rows| if fits(scene, &rows) { Ok(rows) } else { Err(PlanError::TooManyCells { limit: opts.max_cells }) }),
        );
    }
    // The region's own stack decides the error when every stack fails.
    pick(candidates)
}

/// The runs of each zone of `zones` over the components of its slice.
fn plan_zones(
    cam: &Camera,
    model: &ZoneModel,
    s: &SphereRoi,
    zones: &[f64],
    strides: Strides,
    opts: &PlanOptions,
    budget: &Budget,
) -> Result<Rows, PlanError> {
    let steps = roll_steps(cam, model, zones, strides);
    let mut spans: Vec<(f64, f64)> = Vec::new();
    let mut rows = Rows::new();
    let mut total = 0usize;
    for (&theta, &step) in zones.iter().zip(&steps) {
        budget.check()?;
        let (lo, hi) = model.band(theta);
        let runs = zone_runs(cam, s, lo, hi, step, &mut spans);
        if runs.is_empty() {
            continue;
        }
        let mut rolls = Vec::new();
        for (west, east) in runs {
            total += run_len(west, east, step);
            if total > opts.max_cells {
                return Err(PlanError::TooManyCells { limit: opts.max_cells });
            }
            rolls.extend(run_rolls(west, east, step));
        }
        rows.push((theta, rolls));
    }
    Ok(rows)
}

/// The runs of one zone with roll step `step` over the components of the
/// slice between the parallels `lo` and `hi` (inside the zone's band).
fn zone_runs(cam: &Camera, s: &SphereRoi, lo: f64, hi: f64, step: f64, spans: &mut Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    spans.clear();
    let h = s.altitude();
    s.slice_components(lo, hi, |c, lat, b| {
        if spans.len() <= c {
            spans.resize(c + 1, (f64::INFINITY, f64::NEG_INFINITY));
        }
        // The Step 3 formula, half-width on the inside (reading 1).
        let lon = b.atan2(h);
        let half = cam.zonal_step(lat) / 2.0;
        spans[c].0 = spans[c].0.min(lon + half);
        spans[c].1 = spans[c].1.max(lon - half);
    });
    if spans.is_empty() {
        return Vec::new();
    }
    merge_runs(spans, step)
}

/// The cheapest grouping of the components' spans (each widened by
/// [`MARGIN`]) into runs: spans sorted by their west end, each run a
/// consecutive group, chosen by a dynamic programme on the cell count.
fn merge_runs(spans: &mut [(f64, f64)], step: f64) -> Vec<(f64, f64)> {
    for s in spans.iter_mut() {
        *s = (s.0 - MARGIN, s.1 + MARGIN);
    }
    spans.sort_by(|a, b| a.0.total_cmp(&b.0));
    let n = spans.len();
    let mut cost = vec![usize::MAX; n + 1];
    let mut from = vec![0usize; n + 1];
    cost[0] = 0;
    for j in 0..n {
        let mut east = f64::NEG_INFINITY;
        for i in (0..=j).rev() {
            east = east.max(spans[i].1);
            let c = cost[i].saturating_add(run_len(spans[i].0, east, step));
            if c < cost[j + 1] {
                cost[j + 1] = c;
                from[j + 1] = i;
            }
        }
    }
    let mut runs = Vec::new();
    let mut j = n;
    while j > 0 {
        let i = from[j];
        let east = spans[i..j].iter().map(|s| s.1).fold(f64::NEG_INFINITY, f64::max);
        runs.push((spans[i].0, east));
        j = i;
    }
    runs.reverse();
    runs
}
