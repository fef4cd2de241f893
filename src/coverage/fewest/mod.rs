//! `fewest_cells`: complete coverage with fewer cells than AHG, by
//! remove-and-repair from AHG's plan, and a proven lower bound on the cell
//! count of any complete plan.
//!
//! The search starts from AHG's cells (a proven cover), and again from
//! AHG's cells for the body turned half a turn (the zone stack anchored at
//! the ROI's other end), and never leaves complete coverage: it removes one
//! cell, and if that opens a gap it moves
//! the removed cell's neighbours by a compass search on their pitch and
//! roll, minimising the exact uncovered area ([`RoiClipper::uncovered_within`],
//! half-plane clipping of the ROI's convex pieces). A removal is kept only
//! when the gap closes completely, so every intermediate plan is a
//! certified cover. The search runs on footprints shrunk by [`SHRINK`]
//! about their centre, so the answer's real footprints overlap by that
//! margin instead of meeting edge to edge (an outside check with another
//! clipper does not see rounding gaps); the answer is checked once more on
//! its real footprints.
//!
//! Then a global step, while it succeeds: a cover of one cell fewer is
//! sought over a lattice of orientations (⅛ field of view apart) on a
//! point sample of the ROI (a tenth of a footprint's shorter side apart,
//! the boundary included) by a weighted local search for unicost set cover
//! (drop the chosen orientation whose points are least missed, add the one
//! best covering a random uncovered point, raise the weights of what stays
//! uncovered), started from the current cells, over the sample's essential
//! points only (a point whose orientations include all of another's is
//! covered with it) and the orientations worth choosing (none whose
//! essential points are all another's); a search that came within a few
//! points of a cover is searched again over the lattice and finer
//! orientations around its own.
//! The slivers between the sample points — or the small gaps a near-cover
//! left — are then closed by the same exact compass repair with every cell
//! movable. A cover is kept only when the exact uncovered area is zero. A
//! step that fails is tried again on a shifted lattice, up to
//! [`LATTICE_ATTEMPTS`] failures in all, or [`FAR_MISSES`] in a row that
//! ended far from a cover.
//!
//! Bounded by [`FewestOptions::max_evaluations`] (deterministic) and
//! [`FewestOptions::time_budget`] (a safety net): when either ends, the best
//! certified plan so far is the answer, at worst AHG's own.
//!
//! The lower bound ([`cell_count_lower_bound`]) is the larger of two. Solid
//! angle: seen from the platform a ground point at distance `ρ` from the
//! nadir point subtends `h / (h² + ρ²)^{3/2}` steradians per square metre,
//! so a stare sees at most the sensor's solid angle
//! `Ω = 4 asin(sin(θ_x/2) sin(θ_y/2))` of the ROI, whatever its
//! orientation, and a complete plan needs at least `Ω(ROI) / Ω` stares.
//! Packing: boundary points whose lines of sight are pairwise further apart
//! than the sensor's diagonal angle need one stare each.

use super::{Cell, Coverage, PlanError, PlanOptions, Scene, ahg::Strides, calipers, check_cells};
use crate::budget::Budget;
use crate::geometry::{ConvexCover, GimbalKind, Orientation, RoiClipper, bbox, boxes_meet};
use std::time::{Duration, Instant};

mod bound;
mod lattice;
mod reduce;
mod repair;
mod setcover;

use lattice::Attempt;

pub use bound::cell_count_lower_bound;

/// Relative shrink of the footprints the search covers with: the answer's
/// footprints overlap by about this fraction of their size (a millimetre
/// on a kilometre footprint).
pub const SHRINK: f64 = 1e-6;

/// Most lattice steps that fail, each on a shifted lattice, before the
/// search gives up on one cell fewer.
const LATTICE_ATTEMPTS: usize = 12;

/// The lattice steps also end after this many failures in a row whose set
/// cover ended more than [`FAR_ROWS`] essential points short of a cover:
/// such runs seldom end in a cover later (on 200 circles with six
/// attempts, no step succeeded after two misses of more than five
/// points), and the steps they save pay for more attempts on the ROIs
/// where the search comes close. Both values were chosen on the
/// reproduction's circles (docs/results.md).
const FAR_MISSES: usize = 4;

/// See [`FAR_MISSES`].
const FAR_ROWS: usize = 3;

/// The lattice steps also end after this many failures in a row whose
/// second search, with the finer orientations, still ended more than
/// [`FAR_FINE_ROWS`] essential points short: on the reproduction's 400
/// circles with seeds 0, 1 and 2, one plan in the 1200 lost a cell by
/// this end, and the median planning time fell by a tenth; three in a
/// row saved a fifth but lost three cells (docs/results.md).
const FAR_FINE_MISSES: usize = 4;

/// See [`FAR_FINE_MISSES`].
const FAR_FINE_ROWS: usize = 2;

/// A removed cell's neighbours: footprint boxes meeting its box widened by
/// this fraction of its size.
const PAD: f64 = 1.0;

/// Tunables of [`Method::FewestCells`](super::Method::FewestCells).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FewestOptions {
    /// Breaks ties between equally good removals (the search is otherwise
    /// deterministic).
    pub seed: u64,
    /// Exact uncovered-area evaluations of the descents, in all: one per
    /// removal weighed or tried, and in a repair one per move kept (the gap
    /// anew) and one per sweep and cell whose moves reach the gap (what the
    /// other cells leave of the box those moves span; the cell's eight
    /// moves are then each one footprint subtracted from those few pieces,
    /// not counted).
    pub max_evaluations: usize,
    /// Exact evaluations for the lattice step's repairs, on top.
    pub lattice_evaluations: usize,
    /// Wall-clock cap of the search.
    pub time_budget: Duration,
}

impl Default for FewestOptions {
    fn default() -> Self {
        FewestOptions { seed: 0, max_evaluations: 1500, lattice_evaluations: 8000, time_budget: Duration::from_secs(1) }
    }
}

type Quad = [[f64; 2]; 4];

fn shrunk(q: Quad) -> Quad {
    let c = [(q[0][0] + q[1][0] + q[2][0] + q[3][0]) / 4.0, (q[0][1] + q[1][1] + q[2][1] + q[3][1]) / 4.0];
    q.map(|p| [c[0] + (p[0] - c[0]) * (1.0 - SHRINK), c[1] + (p[1] - c[1]) * (1.0 - SHRINK)])
}

/// A cheap deterministic mix of the seed and an index, for tie-breaking.
fn mix(seed: u64, i: usize) -> u64 {
    let mut z = seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A box of pitch and roll that cells may take.
#[derive(Debug, Clone, Copy)]
struct Range {
    lo: [f64; 2],
    hi: [f64; 2],
}

impl Range {
    /// The pitch and roll range of `cells`.
    fn of<'a>(cells: impl Iterator<Item = &'a Cell>) -> Range {
        let mut r = Range { lo: [f64::INFINITY; 2], hi: [f64::NEG_INFINITY; 2] };
        for c in cells {
            r.lo = [r.lo[0].min(c.orientation.pitch), r.lo[1].min(c.orientation.roll)];
            r.hi = [r.hi[0].max(c.orientation.pitch), r.hi[1].max(c.orientation.roll)];
        }
        r
    }

    /// Wider by `by` (pitch, roll) on every side.
    fn widened(self, by: [f64; 2]) -> Range {
        Range { lo: [self.lo[0] - by[0], self.lo[1] - by[1]], hi: [self.hi[0] + by[0], self.hi[1] + by[1]] }
    }

    fn contains(&self, o: Orientation) -> bool {
        (self.lo[0]..=self.hi[0]).contains(&o.pitch) && (self.lo[1]..=self.hi[1]).contains(&o.roll)
    }
}

struct Search<'a> {
    scene: &'a Scene,
    /// The ROI's convex pieces ([`RoiClipper::convex_cover`]); the
    /// search's footprints are in its local coordinates.
    clipper: RoiClipper<'a>,
    /// The descents keep each cell's pitch and roll within the range of
    /// the AHG plans they start from.
    near: Range,
    evaluations: std::cell::Cell<usize>,
    /// Where the current descent stops.
    limit: usize,
    opts: FewestOptions,
    deadline: Instant,
    budget: &'a Budget,
}

impl Search<'_> {
    fn spent(&self) -> bool {
        self.evaluations.get() >= self.limit || Instant::now() >= self.deadline
    }

    /// The ROI's convex pieces.
    fn cover(&self) -> &ConvexCover {
        self.clipper.convex_cover()
    }

    /// The area of `part` (a part of the ROI's cover) left uncovered by
    /// `quads`.
    fn uncovered(&self, part: &ConvexCover, quads: &[Quad]) -> Result<f64, PlanError> {
        self.evaluations.set(self.evaluations.get() + 1);
        Ok(part.uncovered(quads, || self.budget.check())?)
    }

    /// What `quads` leave uncovered of `part`, as pieces (one evaluation).
    fn remainder(&self, part: &ConvexCover, quads: &[Quad]) -> Result<ConvexCover, PlanError> {
        self.evaluations.set(self.evaluations.get() + 1);
        Ok(part.remainder(quads, || self.budget.check())?)
    }

    /// The shrunk footprint of `o` in local coordinates, if `o` is inside
    /// `range` and may be a cell of the answer.
    fn quad(&self, o: Orientation, range: &Range) -> Option<Quad> {
        if !range.contains(o) || self.scene.cell_problem(o).is_some() {
            return None;
        }
        let q = self.scene.footprint(o)?;
        Some(shrunk(self.clipper.local_quads(&[q])[0]))
    }
}

/// Plan `scene` with as few cells as the bounded search finds, never more
/// than AHG's and always covering completely.
pub(crate) fn plan(scene: &Scene, opts: &PlanOptions, budget: &Budget) -> Result<Coverage, PlanError> {
    let yaw_pitch = scene.kind() == GimbalKind::YawPitch;
    let ahg = if yaw_pitch { super::rings::plan(scene, opts, budget)? } else { calipers(scene, opts, Strides::Adaptive, budget)? };
    let n = ahg.cells.len();
    if n <= 1 {
        return Ok(ahg);
    }
    // A second start: AHG seen with the body turned half a turn, its zone
    // stack anchored at the other end of the ROI. Turning the frame by π
    // about the vertical maps orientation (p, r) to (−p, −r) and the
    // sensor's corners onto themselves, so its cells are a cover here too.
    let mut turned = *scene.platform();
    turned.heading += std::f64::consts::PI;
    // (A pan–tilt gimbal's rings turn with the body: no other start.)
    let mirrored = (!yaw_pitch)
        .then(|| scene.seen_from(*scene.camera(), turned))
        .and_then(Result::ok)
        .and_then(|s| calipers(&s, opts, Strides::Adaptive, budget).ok())
        .map(|c| Coverage {
            cells: c
                .cells
                .iter()
                .map(|k| Cell {
                    orientation: Orientation { pitch: -k.orientation.pitch, roll: -k.orientation.roll },
                    zone: c.zones - 1 - k.zone,
                })
                .collect(),
            zones: c.zones,
        })
        .filter(|m| m.cells.len() <= n && check_cells(scene, m).is_ok());
    let start = Instant::now();
    let mut search = Search {
        scene,
        clipper: RoiClipper::new(scene.roi()),
        near: Range::of(ahg.cells.iter().chain(mirrored.iter().flat_map(|m| &m.cells))),
        evaluations: std::cell::Cell::new(0),
        limit: 0,
        opts: opts.fewest,
        deadline: start + opts.fewest.time_budget,
        budget,
    };
    let starts: Vec<&Coverage> = std::iter::once(&ahg).chain(mirrored.as_ref()).collect();
    let mut best: Option<Vec<Cell>> = None;
    for (k, start) in starts.iter().enumerate() {
        // An even share of what is left for each start.
        let done = search.evaluations.get();
        search.limit = done + opts.fewest.max_evaluations.saturating_sub(done) / (starts.len() - k);
        if let Some(cells) = search.descend(&start.cells)?
            && cells.len() < best.as_ref().map_or(n, Vec::len)
        {
            best = Some(cells);
        }
    }
    // The global step: a cover of one cell fewer over a lattice of
    // orientations on a point sample, then the exact repair; again while it
    // succeeds and evaluations are left.
    search.limit = opts.fewest.max_evaluations + opts.fewest.lattice_evaluations;
    let (mut attempt, mut far, mut far_fine) = (0, 0, 0);
    while !search.spent() {
        let cells = best.as_ref().unwrap_or(&ahg.cells);
        if cells.len() <= 1 {
            break;
        }
        match search.lattice_cover(cells, cells.len() - 1, attempt)? {
            Attempt::Cover(fewer) => {
                best = Some(fewer);
                (far, far_fine) = (0, 0);
            }
            Attempt::TooLarge => break,
            Attempt::Miss { open, fine } => {
                far = if open > FAR_ROWS { far + 1 } else { 0 };
                far_fine = if fine > FAR_FINE_ROWS { far_fine + 1 } else { 0 };
                attempt += 1;
                if attempt >= LATTICE_ATTEMPTS || far >= FAR_MISSES || far_fine >= FAR_FINE_MISSES {
                    break;
                }
            }
        }
    }
    let Some(cells) = best else { return Ok(ahg) };
    // The certificate on the real footprints (they contain the shrunk ones),
    // by the same routine as the answer's coverage rate.
    let real: Vec<Quad> = cells.iter().filter_map(|c| scene.footprint(c.orientation)).collect();
    if real.len() != cells.len() || search.clipper.uncovered_within(&real, budget)? != 0.0 {
        return Ok(ahg);
    }
    Ok(zoned(cells))
}

impl Search<'_> {
    /// Remove cells from the cover `start` while the neighbours' moves
    /// close the gaps; `None` when `start` does not cover with shrunk
    /// footprints (there is then nothing to start from).
    fn descend(&self, start: &[Cell]) -> Result<Option<Vec<Cell>>, PlanError> {
        let mut cells = start.to_vec();
        let Some(mut quads) = cells.iter().map(|c| self.quad(c.orientation, &self.near)).collect::<Option<Vec<Quad>>>() else {
            return Ok(None);
        };
        // AHG's cover is exact to its margin of 1e-10 rad: shrunk by
        // SHRINK it may not be complete.
        if self.uncovered(self.cover(), &quads)? != 0.0 {
            return Ok(None);
        }
        // The first compass step: a quarter of the field of view.
        let cam = self.scene.camera();
        let step0 = [cam.fov_pitch() / 4.0, cam.fov_roll() / 4.0];
        'outer: while cells.len() > 1 && !self.spent() {
            // Try first the removals that open the smallest gaps. A gap can
            // only open inside the removed footprint.
            let mut order = Vec::with_capacity(cells.len());
            for i in 0..cells.len() {
                let (lo, hi) = bbox(&quads[i]);
                let part = self.cover().clipped(lo, hi);
                let rest: Vec<Quad> = quads.iter().enumerate().filter(|&(k, _)| k != i).map(|(_, q)| *q).collect();
                order.push((self.uncovered(&part, &rest)?, mix(self.opts.seed, i), i));
            }
            order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(gap, _, i) in &order {
                if self.spent() {
                    break 'outer;
                }
                let mut trial_cells = cells.clone();
                let mut trial_quads = quads.clone();
                let removed = trial_quads.remove(i);
                trial_cells.remove(i);
                let closed = gap == 0.0 || {
                    // The removed footprint's neighbours (boxes meeting its box
                    // widened by PAD of its size) are the cells that may move.
                    let (rlo, rhi) = bbox(&removed);
                    let pad = [(rhi[0] - rlo[0]) * PAD, (rhi[1] - rlo[1]) * PAD];
                    let widened = ([rlo[0] - pad[0], rlo[1] - pad[1]], [rhi[0] + pad[0], rhi[1] + pad[1]]);
                    let movable: Vec<usize> = (0..trial_quads.len()).filter(|&k| boxes_meet(bbox(&trial_quads[k]), widened)).collect();
                    // Only where the removed and the moving cells were can the
                    // ROI come uncovered: the other cells stay put.
                    let (lo, hi) = bbox(removed.iter().chain(movable.iter().flat_map(|&k| &trial_quads[k])));
                    let part = self.cover().clipped(lo, hi);
                    let gaps = self.remainder(&part, &trial_quads)?;
                    gaps.area() == 0.0 || self.repair(&self.near, &part, &mut trial_cells, &mut trial_quads, &movable, gaps, step0)?
                };
                if closed {
                    cells = trial_cells;
                    quads = trial_quads;
                    continue 'outer;
                }
            }
            break;
        }
        Ok(Some(cells))
    }
}

/// Cells in zone order (zones renumbered without gaps), west to east.
fn zoned(mut cells: Vec<Cell>) -> Coverage {
    cells.sort_by(|a, b| a.zone.cmp(&b.zone).then(a.orientation.roll.total_cmp(&b.orientation.roll)));
    let mut zones = 0;
    let mut last = None;
    for c in &mut cells {
        if last != Some(c.zone) {
            last = Some(c.zone);
            zones += 1;
        }
        c.zone = zones - 1;
    }
    Coverage { cells, zones }
}

fn dist_between(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}
