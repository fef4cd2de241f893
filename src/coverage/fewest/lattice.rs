//! The global step of `fewest_cells`: a cover of one cell fewer over a
//! lattice of orientations on a point sample of the ROI (weighted local
//! search for unicost set cover, again with finer orientations around a
//! near-cover), then the exact repair of the slivers between the sample
//! points.

use super::reduce::{Lists, Reduced};
use super::setcover::SetCover;
use super::{Quad, Search, dist_between, mix};
use crate::coverage::{Cell, PlanError};
use crate::geometry::{Orientation, Roi, bbox, boxes_meet, signed_area};

/// Swaps of the lattice step's weighted local search.
const LATTICE_STEPS: usize = 2000;

/// Swaps of the second search, over the lattice and the finer orientations
/// around a near-cover.
const FINE_STEPS: usize = 1000;

/// A lattice search that ends with at most this many of its essential
/// points uncovered is searched again with finer orientations around its
/// sets, and goes to the exact repair.
const NEAR_ROWS: usize = 8;

/// The finer orientations around a near-cover's: ±this many steps of
/// 1/(2·FINE_RADIUS) lattice step in pitch and in roll, filling the
/// lattice cell about each.
const FINE_RADIUS: usize = 2;

/// A near-cover goes to the exact repair only when it leaves less than this
/// fraction of a footprint's mean area uncovered.
const NEAR_GAP: f64 = 0.05;

/// Most orientation × point tests of one lattice step (tens of
/// milliseconds); larger ROIs skip the step.
const LATTICE_WORK: usize = 20_000_000;

/// What one lattice step found.
pub(super) enum Attempt {
    /// A certified cover of the cells asked for.
    Cover(Vec<Cell>),
    /// No cover: the lattice search ended `open` essential points short of
    /// one (`usize::MAX` when some point had no orientation), and the
    /// second search, with finer orientations, `fine` short (0 when a
    /// search covered the points but the exact repair could not close the
    /// slivers; `open` when the first ended too far for a second).
    Miss { open: usize, fine: usize },
    /// The ROI needs more points or orientations than a step may list
    /// (another attempt would too).
    TooLarge,
}

impl Search<'_> {
    /// A cover of `m` cells: a weighted local search for `m` orientations of
    /// a lattice (spacing ⅛ field of view over the cells' range widened by
    /// half a field of view) that cover a point sample of the ROI, started
    /// from the lattice points nearest `cells` with one dropped; a search
    /// that ends within [`NEAR_ROWS`] points of a cover runs again with
    /// finer orientations around its sets; then the exact repair of the
    /// slivers between the points (or of a near-cover's small gaps), every
    /// cell movable. Each `attempt` shifts the lattice and draws other
    /// random points.
    pub(super) fn lattice_cover(&self, cells: &[Cell], m: usize, attempt: usize) -> Result<Attempt, PlanError> {
        let cam = self.scene.camera();
        let fov = [cam.fov_pitch(), cam.fov_roll()];
        let (o, k) = (self.clipper.origin(), 1.0 / self.clipper.scale());
        let local = |p: [f64; 2]| [(p[0] - o[0]) * k, (p[1] - o[1]) * k];
        // The point sample: a grid a tenth of the smallest footprint's
        // shorter side apart, and the boundary at the same spacing.
        let quads: Vec<Quad> = cells.iter().filter_map(|c| self.quad(c.orientation, &self.near)).collect();
        let side = quads
            .iter()
            .map(|q| (0..4).map(|e| dist_between(q[e], q[(e + 1) % 4])).fold(f64::INFINITY, f64::min))
            .fold(f64::INFINITY, f64::min);
        let spacing = side / 10.0;
        let roi = self.scene.roi();
        let rings: Vec<Vec<[f64; 2]>> = match roi {
            Roi::Circle { center, radius } => {
                let n = ((std::f64::consts::TAU * radius * k / spacing).ceil() as usize).clamp(64, 4096);
                vec![
                    (0..n)
                        .map(|j| std::f64::consts::TAU * j as f64 / n as f64)
                        .map(|a| local([center[0] + radius * a.cos(), center[1] + radius * a.sin()]))
                        .collect(),
                ]
            }
            Roi::Polygon { vertices } => vec![vertices.iter().map(|&p| local(p)).collect()],
            Roi::Region(r) => r.rings().map(|ring| ring.iter().map(|&p| local(p)).collect()).collect(),
        };
        let mut points: Vec<[f64; 2]> = Vec::new();
        for ring in &rings {
            for j in 0..ring.len() {
                let (a, b) = (ring[j], ring[(j + 1) % ring.len()]);
                let steps = (dist_between(a, b) / spacing).ceil().max(1.0) as usize;
                points.extend((0..steps).map(|t| {
                    let t = t as f64 / steps as f64;
                    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
                }));
            }
        }
        let (lo, hi) = bbox(rings.iter().flatten());
        let world = |p: [f64; 2]| [p[0] / k + o[0], p[1] / k + o[1]];
        let (nx, ny) = (((hi[0] - lo[0]) / spacing).ceil() as usize, ((hi[1] - lo[1]) / spacing).ceil() as usize);
        if nx * ny > 40_000 {
            return Ok(Attempt::TooLarge);
        }
        for ix in 0..=nx {
            for iy in 0..=ny {
                let p = [lo[0] + ix as f64 * spacing, lo[1] + iy as f64 * spacing];
                if crate::coverage::pso::roi_contains(roi, world(p)) {
                    points.push(p);
                }
            }
        }
        // The lattice and what each of its orientations covers.
        let step = [fov[0] / 8.0, fov[1] / 8.0];
        let wide = self.near.widened([fov[0] / 2.0, fov[1] / 2.0]);
        // Each attempt shifts the lattice by another fraction of a step
        // (the R2 low-discrepancy sequence: evenly spread for any count).
        let phase = [(attempt as f64 * 0.754_877_666_25).fract(), (attempt as f64 * 0.569_840_290_99).fract()];
        let phi = wide.hi;
        let plo = [wide.lo[0] + phase[0] * step[0], wide.lo[1] + phase[1] * step[1]];
        let (mp, mr) = (((phi[0] - plo[0]) / step[0]).ceil() as usize, ((phi[1] - plo[1]) / step[1]).ceil() as usize);
        // What it costs to list every orientation's points, bounded.
        if (mp + 1) * (mr + 1) * points.len() > LATTICE_WORK {
            return Ok(Attempt::TooLarge);
        }
        // The points in square buckets of four spacings, so that a
        // footprint looks only at the buckets its box meets.
        let size = 4.0 * spacing;
        let (bx, by) = (((hi[0] - lo[0]) / size) as usize + 1, ((hi[1] - lo[1]) / size) as usize + 1);
        let bucket = |v: f64, lo: f64, n: usize| (((v - lo) / size).floor().max(0.0) as usize).min(n - 1);
        let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); bx * by];
        for (i, p) in points.iter().enumerate() {
            buckets[bucket(p[1], lo[1], by) * bx + bucket(p[0], lo[0], bx)].push(i as u32);
        }
        // Each point's orientations, as (point, orientation) pairs in the
        // order the orientations are numbered (one buffer rather than a
        // list per point: a point lies in about 8 × 8 lattice footprints);
        // orientations that see no point are left out.
        let mut orientations: Vec<Orientation> = Vec::new();
        let mut hits: Vec<(u32, u32)> = Vec::with_capacity(64 * points.len());
        let add = |orientations: &mut Vec<Orientation>, hits: &mut Vec<(u32, u32)>, orientation: Orientation| {
            let Some(q) = self.quad(orientation, &wide) else { return };
            let (qlo, qhi) = bbox(&q);
            // The buckets clamp to the grid: a footprint off it would scan
            // the edge buckets for nothing.
            if !boxes_meet((qlo, qhi), (lo, hi)) {
                return;
            }
            let id = orientations.len() as u32;
            let mut seen = false;
            for cy in bucket(qlo[1], lo[1], by)..=bucket(qhi[1], lo[1], by) {
                for cx in bucket(qlo[0], lo[0], bx)..=bucket(qhi[0], lo[0], bx) {
                    for &i in &buckets[cy * bx + cx] {
                        let p = points[i as usize];
                        if p[0] >= qlo[0]
                            && p[0] <= qhi[0]
                            && p[1] >= qlo[1]
                            && p[1] <= qhi[1]
                            && crate::coverage::pso::convex_contains(&q, p)
                        {
                            hits.push((i, id));
                            seen = true;
                        }
                    }
                }
            }
            if seen {
                orientations.push(orientation);
            }
        };
        for ip in 0..=mp {
            for ir in 0..=mr {
                add(&mut orientations, &mut hits, Orientation { pitch: plo[0] + ip as f64 * step[0], roll: plo[1] + ir as f64 * step[1] });
            }
        }
        let of_point = Lists::from_pairs(points.len(), &hits);
        if orientations.is_empty() || of_point.iter().any(<[u32]>::is_empty) {
            return Ok(Attempt::Miss { open: usize::MAX, fine: usize::MAX });
        }
        // Start: the lattice orientation nearest each cell, the cell whose
        // points are best covered by the others dropped.
        let nearest = |o: Orientation| {
            let ip = ((o.pitch - plo[0]) / step[0]).round().clamp(0.0, mp as f64);
            let ir = ((o.roll - plo[1]) / step[1]).round().clamp(0.0, mr as f64);
            let want = Orientation { pitch: plo[0] + ip * step[0], roll: plo[1] + ir * step[1] };
            (0..orientations.len()).min_by(|&a, &b| {
                let d = |s: usize| (orientations[s].pitch - want.pitch).abs() + (orientations[s].roll - want.roll).abs();
                d(a).total_cmp(&d(b))
            })
        };
        // Points whose sets include all of another point's need no cover
        // of their own.
        let reduced = Reduced::new(&of_point, orientations.len());
        let mut cover = SetCover::new(&reduced.sets, &reduced.rows);
        for s in cells.iter().filter_map(|c| nearest(c.orientation)) {
            cover.add(reduced.replacement(s));
        }
        let mut rng = mix(self.opts.seed ^ 0x0005_DEEC_E66D, attempt);
        let next = || {
            rng = mix(rng, 1);
            rng
        };
        let mut found = cover.search(m, LATTICE_STEPS, next, self.budget)?;
        // A search that came close is worth a second one, on the lattice
        // and a finer one around its sets, started from them; then the
        // exact repair, since the cells may move off the lattice too.
        let (mut near, open) = match cover.closest() {
            _ if found => (cover.chosen().to_vec(), 0),
            Some((c, open)) if open <= NEAR_ROWS => (c.to_vec(), open),
            closest => {
                let open = closest.map_or(usize::MAX, |(_, open)| open);
                return Ok(Attempt::Miss { open, fine: open });
            }
        };
        let mut fine_open = 0;
        if !found {
            let fine = [step[0] / (2 * FINE_RADIUS) as f64, step[1] / (2 * FINE_RADIUS) as f64];
            let r = FINE_RADIUS as i32;
            for &s in &near {
                let c = orientations[s];
                for (i, j) in (-r..=r).flat_map(|i| (-r..=r).map(move |j| (i, j))).filter(|&ij| ij != (0, 0)) {
                    add(
                        &mut orientations,
                        &mut hits,
                        Orientation { pitch: c.pitch + i as f64 * fine[0], roll: c.roll + j as f64 * fine[1] },
                    );
                }
            }
            let of_point = Lists::from_pairs(points.len(), &hits);
            let reduced = Reduced::new(&of_point, orientations.len());
            let mut fine_cover = SetCover::new(&reduced.sets, &reduced.rows);
            for &s in &near {
                fine_cover.add(reduced.replacement(s));
            }
            let mut rng = mix(self.opts.seed ^ 0x000F_1AE5, attempt * 8);
            let next = || {
                rng = mix(rng, 1);
                rng
            };
            if fine_cover.search(m, FINE_STEPS, next, self.budget)? {
                found = true;
                near = fine_cover.chosen().to_vec();
            } else if let Some((c, o)) = fine_cover.closest() {
                fine_open = o;
                if o < open {
                    near = c.to_vec();
                }
            }
        }
        // The exact repair: every cell may move (within the lattice's box).
        let mut trial: Vec<Cell> = near.iter().map(|&s| Cell { orientation: orientations[s], zone: 0 }).collect();
        let Some(mut trial_quads) = trial.iter().map(|c| self.quad(c.orientation, &wide)).collect::<Option<Vec<Quad>>>() else {
            return Ok(Attempt::Miss { open, fine: fine_open });
        };
        let whole = self.cover();
        let gaps = self.remainder(whole, &trial_quads)?;
        // Near-covers that leave much open are seldom closed (measured: of
        // those closed, all but one left under 6 % of a footprint).
        let footprint = trial_quads.iter().map(|q| signed_area(q).abs()).sum::<f64>() / trial_quads.len() as f64;
        if !found && gaps.area() > NEAR_GAP * footprint {
            return Ok(Attempt::Miss { open, fine: fine_open });
        }
        let all: Vec<usize> = (0..trial.len()).collect();
        let closed =
            gaps.area() == 0.0 || self.repair(&wide, whole, &mut trial, &mut trial_quads, &all, gaps, [fov[0] / 16.0, fov[1] / 16.0])?;
        if !closed {
            return Ok(Attempt::Miss { open, fine: fine_open });
        }
        // Zones: rows of cells less than half a field of view apart in pitch.
        trial.sort_by(|a, b| a.orientation.pitch.total_cmp(&b.orientation.pitch));
        let mut zone = 0;
        for j in 1..trial.len() {
            if trial[j].orientation.pitch - trial[j - 1].orientation.pitch > fov[0] / 2.0 {
                zone += 1;
            }
            trial[j].zone = zone;
        }
        Ok(Attempt::Cover(trial))
    }
}
