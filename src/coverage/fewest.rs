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
//! uncovered), started from the current cells; the slivers between the
//! sample points are then closed by the same exact compass repair with
//! every cell movable. A cover is kept only when the exact uncovered area
//! is zero.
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

use super::{Cell, Coverage, PlanError, PlanOptions, Scene, ahg::Strides, calipers, cell_problem, check_cells};
use crate::budget::Budget;
use crate::geometry::{ConvexCover, Orientation, Roi, RoiClipper};
use std::time::{Duration, Instant};

/// Relative shrink of the footprints the search covers with: the answer's
/// footprints overlap by about this fraction of their size (a millimetre
/// on a kilometre footprint).
pub const SHRINK: f64 = 1e-6;

/// Smallest compass step, as a fraction of the first one.
const MIN_STEP: f64 = 1.0 / 64.0;
const PAD: f64 = 1.0;

/// Swaps of the lattice step's weighted local search.
const LATTICE_STEPS: usize = 2000;

/// Most orientation × point tests of one lattice step (tens of
/// milliseconds); larger ROIs skip the step.
const LATTICE_WORK: usize = 20_000_000;

/// Tunables of [`Method::FewestCells`](super::Method::FewestCells).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FewestOptions {
    /// Breaks ties between equally good removals (the search is otherwise
    /// deterministic).
    pub seed: u64,
    /// Exact uncovered-area evaluations in all (each a few microseconds).
    pub max_evaluations: usize,
    /// Exact evaluations for the lattice step's repairs, on top.
    pub lattice_evaluations: usize,
    /// Wall-clock cap of the search.
    pub time_budget: Duration,
}

impl Default for FewestOptions {
    fn default() -> Self {
        FewestOptions { seed: 0, max_evaluations: 6000, lattice_evaluations: 4000, time_budget: Duration::from_secs(1) }
    }
}

type Quad = [[f64; 2]; 4];

fn shrunk(q: Quad) -> Quad {
    let c = [(q[0][0] + q[1][0] + q[2][0] + q[3][0]) / 4.0, (q[0][1] + q[1][1] + q[2][1] + q[3][1]) / 4.0];
    q.map(|p| [c[0] + (p[0] - c[0]) * (1.0 - SHRINK), c[1] + (p[1] - c[1]) * (1.0 - SHRINK)])
}

fn bbox(q: &Quad) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in q {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// A cheap deterministic mix of the seed and an index, for tie-breaking.
fn mix(seed: u64, i: usize) -> u64 {
    let mut z = seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

struct Search<'a> {
    scene: &'a Scene,
    clipper: RoiClipper<'a>,
    /// The ROI's convex pieces, in the clipper's local coordinates (as are
    /// the search's footprints).
    cover: ConvexCover,
    /// Each cell's pitch and roll stay within AHG's own cells' range.
    lo: [f64; 2],
    hi: [f64; 2],
    evaluations: usize,
    /// Where the current descent stops.
    limit: usize,
    opts: FewestOptions,
    deadline: Instant,
    budget: &'a Budget,
}

impl Search<'_> {
    fn spent(&self) -> bool {
        self.evaluations >= self.limit || Instant::now() >= self.deadline
    }

    /// The area of `part` (a part of the ROI's cover) left uncovered by
    /// `quads`.
    fn uncovered(&mut self, part: &ConvexCover, quads: &[Quad]) -> Result<f64, PlanError> {
        self.evaluations += 1;
        let budget = self.budget;
        Ok(part.uncovered(quads, || budget.check())?)
    }

    /// The shrunk footprint of `o` in local coordinates, if `o` may be a
    /// cell of the answer.
    fn quad(&self, o: Orientation) -> Option<Quad> {
        let inside = (self.lo[0]..=self.hi[0]).contains(&o.pitch) && (self.lo[1]..=self.hi[1]).contains(&o.roll);
        if !inside || cell_problem(self.scene, o).is_some() {
            return None;
        }
        let q = self.scene.platform().footprint(self.scene.camera(), o)?;
        Some(shrunk(self.clipper.local_quads(&[q])[0]))
    }

    /// Close the gap `gap` left in `cells`/`quads` by moving the cells
    /// `movable`: a compass search (±step in pitch and in roll, first
    /// improvement, the step halved when no move helps). True when the gap
    /// closed; `cells`/`quads` then hold the moved cells.
    fn repair(
        &mut self,
        part: &ConvexCover,
        cells: &mut [Cell],
        quads: &mut [Quad],
        movable: &[usize],
        mut gap: f64,
        step0: [f64; 2],
    ) -> Result<bool, PlanError> {
        let mut scale = 1.0;
        while scale >= MIN_STEP {
            let mut moved = false;
            for &j in movable {
                for (dp, dr) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
                    if self.spent() {
                        return Ok(false);
                    }
                    let o = cells[j].orientation;
                    let to = Orientation { pitch: o.pitch + dp * step0[0] * scale, roll: o.roll + dr * step0[1] * scale };
                    let Some(q) = self.quad(to) else { continue };
                    let before = std::mem::replace(&mut quads[j], q);
                    let u = self.uncovered(part, quads)?;
                    if u < gap {
                        gap = u;
                        cells[j].orientation = to;
                        moved = true;
                        if gap == 0.0 {
                            return Ok(true);
                        }
                    } else {
                        quads[j] = before;
                    }
                }
            }
            if !moved {
                scale /= 2.0;
            }
        }
        Ok(false)
    }
}

/// Plan `scene` with as few cells as the bounded search finds, never more
/// than AHG's and always covering completely.
pub(crate) fn plan(scene: &Scene, opts: &PlanOptions) -> Result<Coverage, PlanError> {
    let ahg = calipers(scene, opts, Strides::Adaptive)?;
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
    let mirrored = scene
        .seen_from(*scene.camera(), turned)
        .and_then(|s| calipers(&s, opts, Strides::Adaptive))
        .ok()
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
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for c in ahg.cells.iter().chain(mirrored.iter().flat_map(|m| &m.cells)) {
        lo = [lo[0].min(c.orientation.pitch), lo[1].min(c.orientation.roll)];
        hi = [hi[0].max(c.orientation.pitch), hi[1].max(c.orientation.roll)];
    }
    let clipper = RoiClipper::new(scene.roi());
    let cover = clipper.convex_cover().clone();
    let mut search = Search {
        scene,
        clipper,
        cover,
        lo,
        hi,
        evaluations: 0,
        limit: 0,
        opts: opts.fewest,
        deadline: start + opts.fewest.time_budget,
        budget: &opts.budget,
    };
    let starts: Vec<&Coverage> = std::iter::once(&ahg).chain(mirrored.as_ref()).collect();
    let mut best: Option<Vec<Cell>> = None;
    for (k, start) in starts.iter().enumerate() {
        // An even share of what is left for each start.
        let left = opts.fewest.max_evaluations.saturating_sub(search.evaluations);
        search.limit = search.evaluations + left / (starts.len() - k);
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
    if let Some(mut cells) = best.clone().or_else(|| Some(ahg.cells.clone())) {
        while cells.len() > 1 && !search.spent() {
            match search.lattice_cover(&cells, cells.len() - 1)? {
                Some(fewer) => {
                    cells = fewer;
                    best = Some(cells.clone());
                }
                None => break,
            }
        }
    }
    let Some(cells) = best else { return Ok(ahg) };
    // The certificate on the real footprints (they contain the shrunk ones),
    // by the same routine as the answer's coverage rate.
    let real: Vec<Quad> = cells.iter().filter_map(|c| scene.platform().footprint(scene.camera(), c.orientation)).collect();
    if real.len() != cells.len() || search.clipper.uncovered_within(&real, &opts.budget)? != 0.0 {
        return Ok(ahg);
    }
    Ok(zoned(cells))
}

impl Search<'_> {
    /// A cover of `m` cells: a weighted local search for `m` orientations of
    /// a lattice (spacing ⅛ field of view over the cells' range widened by
    /// half a field of view) that cover a point sample of the ROI, started
    /// from the lattice points nearest `cells` with one dropped; then the
    /// exact repair of the slivers between the points, every cell movable.
    fn lattice_cover(&mut self, cells: &[Cell], m: usize) -> Result<Option<Vec<Cell>>, PlanError> {
        let cam = self.scene.camera();
        let fov = [cam.fov_pitch(), cam.fov_roll()];
        let (o, k) = (self.clipper.origin(), 1.0 / self.clipper.scale());
        let local = |p: [f64; 2]| [(p[0] - o[0]) * k, (p[1] - o[1]) * k];
        // The point sample: a grid a twelfth of the smallest footprint's
        // shorter side apart, and the boundary at the same spacing.
        let quads: Vec<Quad> = cells.iter().filter_map(|c| self.quad(c.orientation)).collect();
        let side = quads
            .iter()
            .map(|q| (0..4).map(|e| dist_between(q[e], q[(e + 1) % 4])).fold(f64::INFINITY, f64::min))
            .fold(f64::INFINITY, f64::min);
        let spacing = side / 10.0;
        let roi = self.scene.roi();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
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
                lo = [lo[0].min(a[0]), lo[1].min(a[1])];
                hi = [hi[0].max(a[0]), hi[1].max(a[1])];
                let steps = (dist_between(a, b) / spacing).ceil().max(1.0) as usize;
                points.extend((0..steps).map(|t| {
                    let t = t as f64 / steps as f64;
                    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
                }));
            }
        }
        let world = |p: [f64; 2]| [p[0] / k + o[0], p[1] / k + o[1]];
        let (nx, ny) = (((hi[0] - lo[0]) / spacing).ceil() as usize, ((hi[1] - lo[1]) / spacing).ceil() as usize);
        if nx * ny > 40_000 {
            return Ok(None);
        }
        for ix in 0..=nx {
            for iy in 0..=ny {
                let p = [lo[0] + ix as f64 * spacing, lo[1] + iy as f64 * spacing];
                if super::pso::roi_contains(roi, world(p)) {
                    points.push(p);
                }
            }
        }
        // The lattice and what each of its orientations covers.
        let step = [fov[0] / 8.0, fov[1] / 8.0];
        let (plo, phi) = ([self.lo[0] - fov[0] / 2.0, self.lo[1] - fov[1] / 2.0], [self.hi[0] + fov[0] / 2.0, self.hi[1] + fov[1] / 2.0]);
        let (mp, mr) = (((phi[0] - plo[0]) / step[0]).ceil() as usize, ((phi[1] - plo[1]) / step[1]).ceil() as usize);
        // What it costs to list every orientation's points, bounded.
        if (mp + 1) * (mr + 1) * points.len() > LATTICE_WORK {
            return Ok(None);
        }
        let (box_lo, box_hi) = (self.lo, self.hi);
        (self.lo, self.hi) = (plo, phi);
        let mut sets: Vec<(Orientation, Vec<u32>)> = Vec::new();
        let mut of_point: Vec<Vec<u32>> = vec![Vec::new(); points.len()];
        for ip in 0..=mp {
            for ir in 0..=mr {
                let orientation = Orientation { pitch: plo[0] + ip as f64 * step[0], roll: plo[1] + ir as f64 * step[1] };
                let Some(q) = self.quad(orientation) else { continue };
                let (qlo, qhi) = bbox(&q);
                let inside: Vec<u32> = (0..points.len() as u32)
                    .filter(|&i| {
                        let p = points[i as usize];
                        p[0] >= qlo[0] && p[0] <= qhi[0] && p[1] >= qlo[1] && p[1] <= qhi[1] && super::pso::convex_contains(&q, p)
                    })
                    .collect();
                if !inside.is_empty() {
                    for &i in &inside {
                        of_point[i as usize].push(sets.len() as u32);
                    }
                    sets.push((orientation, inside));
                }
            }
        }
        if sets.is_empty() || of_point.iter().any(Vec::is_empty) {
            (self.lo, self.hi) = (box_lo, box_hi);
            return Ok(None);
        }
        // Start: the lattice orientation nearest each cell, the cell whose
        // points are best covered by the others dropped.
        let nearest = |o: Orientation| {
            let ip = ((o.pitch - plo[0]) / step[0]).round().clamp(0.0, mp as f64);
            let ir = ((o.roll - plo[1]) / step[1]).round().clamp(0.0, mr as f64);
            let want = Orientation { pitch: plo[0] + ip * step[0], roll: plo[1] + ir * step[1] };
            (0..sets.len()).min_by(|&a, &b| {
                let d = |s: usize| (sets[s].0.pitch - want.pitch).abs() + (sets[s].0.roll - want.roll).abs();
                d(a).total_cmp(&d(b))
            })
        };
        let mut chosen: Vec<usize> = cells.iter().filter_map(|c| nearest(c.orientation)).collect();
        let mut count = vec![0u32; points.len()];
        for &s in &chosen {
            for &i in &sets[s].1 {
                count[i as usize] += 1;
            }
        }
        let mut weight = vec![1u64; points.len()];
        let loss = |s: usize, count: &[u32], weight: &[u64]| {
            sets[s].1.iter().filter(|&&i| count[i as usize] == 1).map(|&i| weight[i as usize]).sum::<u64>()
        };
        let mut rng = self.opts.seed ^ 0x0005_DEEC_E66D;
        let mut next = || {
            rng = mix(rng, 1);
            rng
        };
        let mut found = false;
        for round in 0..LATTICE_STEPS {
            if round % 100 == 99 {
                self.budget.check()?;
            }
            while chosen.len() > m {
                let (j, _) = chosen.iter().enumerate().min_by_key(|&(_, &s)| loss(s, &count, &weight)).expect("chosen is not empty");
                for &i in &sets[chosen[j]].1 {
                    count[i as usize] -= 1;
                }
                chosen.swap_remove(j);
            }
            let uncovered: Vec<usize> = (0..points.len()).filter(|&i| count[i] == 0).collect();
            if uncovered.is_empty() {
                found = true;
                break;
            }
            // Swap: out goes the cheapest chosen set, in the set best
            // covering a random uncovered point by the weights.
            let (j, _) = chosen.iter().enumerate().min_by_key(|&(_, &s)| loss(s, &count, &weight)).expect("chosen is not empty");
            for &i in &sets[chosen[j]].1 {
                count[i as usize] -= 1;
            }
            let removed = chosen.swap_remove(j);
            let p = uncovered[(next() % uncovered.len() as u64) as usize];
            let gain = |s: usize| sets[s].1.iter().filter(|&&i| count[i as usize] == 0).map(|&i| weight[i as usize]).sum::<u64>();
            let add = of_point[p].iter().map(|&s| s as usize).filter(|&s| s != removed).max_by_key(|&s| gain(s)).unwrap_or(removed);
            for &i in &sets[add].1 {
                count[i as usize] += 1;
            }
            chosen.push(add);
            // What is left uncovered: of the points uncovered before the
            // swap, and of those only the removed set covered.
            for i in uncovered.iter().copied().chain(sets[removed].1.iter().map(|&i| i as usize)) {
                if count[i] == 0 {
                    weight[i] += 1;
                }
            }
        }
        (self.lo, self.hi) = (box_lo, box_hi);
        if !found {
            return Ok(None);
        }
        // The exact repair: every cell may move (within the lattice's box).
        let (saved_lo, saved_hi) = (self.lo, self.hi);
        (self.lo, self.hi) = (plo, phi);
        let mut trial: Vec<Cell> = chosen.iter().map(|&s| Cell { orientation: sets[s].0, zone: 0 }).collect();
        let Some(mut trial_quads) = trial.iter().map(|c| self.quad(c.orientation)).collect::<Option<Vec<Quad>>>() else {
            (self.lo, self.hi) = (saved_lo, saved_hi);
            return Ok(None);
        };
        let whole = self.cover.clone();
        let gap = self.uncovered(&whole, &trial_quads)?;
        let all: Vec<usize> = (0..trial.len()).collect();
        let closed = gap == 0.0 || self.repair(&whole, &mut trial, &mut trial_quads, &all, gap, [fov[0] / 16.0, fov[1] / 16.0])?;
        (self.lo, self.hi) = (saved_lo, saved_hi);
        if !closed {
            return Ok(None);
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
        Ok(Some(trial))
    }

    /// Remove cells from the cover `start` while the neighbours' moves
    /// close the gaps; `None` when `start` does not cover with shrunk
    /// footprints (there is then nothing to start from).
    fn descend(&mut self, start: &[Cell]) -> Result<Option<Vec<Cell>>, PlanError> {
        let mut cells = start.to_vec();
        let Some(mut quads) = cells.iter().map(|c| self.quad(c.orientation)).collect::<Option<Vec<Quad>>>() else {
            return Ok(None);
        };
        // AHG's cover is exact to its margin of 1e-10 rad: shrunk by
        // SHRINK it may not be complete.
        let whole = self.cover.clone();
        if self.uncovered(&whole, &quads)? != 0.0 {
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
                let part = self.cover.clipped(lo, hi);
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
                    let movable: Vec<usize> = (0..trial_quads.len())
                        .filter(|&k| {
                            let (qlo, qhi) = bbox(&trial_quads[k]);
                            qhi[0] >= rlo[0] - pad[0] && qlo[0] <= rhi[0] + pad[0] && qhi[1] >= rlo[1] - pad[1] && qlo[1] <= rhi[1] + pad[1]
                        })
                        .collect();
                    // Only where the removed and the moving cells were can the
                    // ROI come uncovered: the other cells stay put.
                    let (mut lo, mut hi) = (rlo, rhi);
                    for &k in &movable {
                        let (qlo, qhi) = bbox(&trial_quads[k]);
                        lo = [lo[0].min(qlo[0]), lo[1].min(qlo[1])];
                        hi = [hi[0].max(qhi[0]), hi[1].max(qhi[1])];
                    }
                    let part = self.cover.clipped(lo, hi);
                    let gap = self.uncovered(&part, &trial_quads)?;
                    gap == 0.0 || self.repair(&part, &mut trial_cells, &mut trial_quads, &movable, gap, step0)?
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

/// Triangles at most this many times smaller than the ROI's extent in the
/// solid-angle integral of [`cell_count_lower_bound`].
const BOUND_SUBDIVISION: f64 = 32.0;

/// Most triangles the solid-angle integral splits the ROI into.
const BOUND_TRIANGLES: usize = 1 << 18;

/// A proven lower bound on the number of stares of any plan that covers
/// the ROI of `scene` completely: the larger of [`solid_angle_bound`] and
/// [`packing_bound`]. `None` when the ROI is too large to integrate
/// cheaply (over 20 000 triangles).
pub fn cell_count_lower_bound(scene: &Scene) -> Option<usize> {
    Some(solid_angle_bound(scene)?.max(packing_bound(scene)))
}

/// Candidate points of the packing bound, at most.
const PACKING_CANDIDATES: usize = 4000;

/// Points of the ROI's boundary whose lines of sight are pairwise further
/// apart than any two rays of one stare can be (the angle between opposite
/// sensor corners, `2 atan(√(l_x² + l_y²) / 2f)`): no stare sees two of
/// them, so a complete plan needs one stare for each. Picked greedily,
/// farthest first, from points along the boundary rings.
fn packing_bound(scene: &Scene) -> usize {
    let cam = scene.camera();
    let diagonal = 2.0 * (cam.width().hypot(cam.height()) / (2.0 * cam.focal_length)).atan() * (1.0 + 1e-9);
    let h = scene.platform().altitude;
    let nadir = scene.platform().position;
    let rings: Vec<Vec<[f64; 2]>> = match scene.roi() {
        Roi::Circle { center, radius } => {
            // Points on a slightly smaller circle lie inside the disk.
            let r = radius * (1.0 - 1e-9);
            vec![
                (0..256)
                    .map(|k| std::f64::consts::TAU * k as f64 / 256.0)
                    .map(|a| [center[0] + r * a.cos(), center[1] + r * a.sin()])
                    .collect(),
            ]
        }
        Roi::Polygon { vertices } => vec![vertices.clone()],
        Roi::Region(region) => region.rings().map(<[_]>::to_vec).collect(),
    };
    let perimeter: f64 = rings.iter().flat_map(|r| (0..r.len()).map(move |k| dist_between(r[k], r[(k + 1) % r.len()]))).sum();
    // Along the boundary a quarter of the diagonal's ground length at the
    // nadir point (a lower bound on its length anywhere) apart, or coarser
    // to stay within the candidate cap.
    let step = (h * diagonal.tan() / 4.0).max(perimeter / PACKING_CANDIDATES as f64);
    let mut points = Vec::new();
    for r in &rings {
        for k in 0..r.len() {
            let (a, b) = (r[k], r[(k + 1) % r.len()]);
            let m = (dist_between(a, b) / step).floor() as usize;
            points.extend((0..=m).map(|j| {
                let t = j as f64 / (m + 1) as f64;
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            }));
        }
    }
    let ray = |p: [f64; 2]| {
        let v = [p[0] - nadir[0], p[1] - nadir[1], -h];
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / n, v[1] / n, v[2] / n]
    };
    let rays: Vec<[f64; 3]> = points.into_iter().map(ray).collect();
    let angle = |a: &[f64; 3], b: &[f64; 3]| {
        let c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
        (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt().atan2(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
    };
    let Some(first) = rays.first() else { return 1 };
    let mut nearest: Vec<f64> = rays.iter().map(|r| angle(r, first)).collect();
    let mut chosen = 1;
    loop {
        let (far, &gap) = nearest.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).expect("rays exist");
        if gap <= diagonal {
            return chosen;
        }
        chosen += 1;
        let r = rays[far];
        for (n, q) in nearest.iter_mut().zip(&rays) {
            *n = n.min(angle(q, &r));
        }
    }
}

/// The solid angle the ROI subtends at the platform, bounded from below
/// over a triangulation, over the sensor's: a stare sees at most the
/// sensor's solid angle of the ROI. `None` over 20 000 triangles.
fn solid_angle_bound(scene: &Scene) -> Option<usize> {
    let h = scene.platform().altitude;
    let nadir = scene.platform().position;
    let cam = scene.camera();
    let sensor = 4.0 * ((cam.fov_roll() / 2.0).sin() * (cam.fov_pitch() / 2.0).sin()).asin();
    // Triangles of the ROI with their signs: a circle by its inscribed
    // polygon (inside the true circle), other ROIs by their convex pieces.
    let mut triangles: Vec<([[f64; 2]; 3], f64)> = Vec::new();
    match scene.roi() {
        Roi::Circle { center, radius } => {
            // 128 sides lose 4e-4 of the circle's area to the bound.
            let n = 128;
            let p = |k: usize| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
            };
            triangles.extend((0..n).map(|k| ([*center, p(k), p(k + 1)], 1.0)));
        }
        roi => {
            let clipper = RoiClipper::new(roi);
            let (o, s) = (clipper.origin(), clipper.scale());
            for (piece, sign) in clipper.pieces() {
                let w = |p: [f64; 2]| [o[0] + p[0] * s, o[1] + p[1] * s];
                for k in 1..piece.len().saturating_sub(1) {
                    triangles.push(([w(piece[0]), w(piece[k]), w(piece[k + 1])], sign));
                }
            }
        }
    }
    if triangles.len() > 20_000 {
        return None;
    }
    // Split no deeper than keeps the work within BOUND_TRIANGLES (each
    // level quadruples a triangle), whatever the ROI's vertex count.
    let mut max_depth = 0;
    while max_depth < 6 && triangles.len() << (2 * (max_depth + 1)) <= BOUND_TRIANGLES {
        max_depth += 1;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (t, _) in &triangles {
        for p in t {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
    }
    let fine = (hi[0] - lo[0]).max(hi[1] - lo[1]) / BOUND_SUBDIVISION;
    // Solid angle per square metre at ground distance ρ from the nadir point.
    let density = |rho: f64| h / (h * h + rho * rho).powf(1.5);
    let dist = |p: [f64; 2]| (p[0] - nadir[0]).hypot(p[1] - nadir[1]);
    let mut omega = 0.0;
    let mut stack = Vec::new();
    for (t, sign) in triangles {
        stack.push((t, 0));
        while let Some((t, depth)) = stack.pop() {
            let diameter = (0..3).map(|k| dist_between(t[k], t[(k + 1) % 3])).fold(0.0, f64::max);
            if diameter > fine && depth < max_depth {
                let m = |a: [f64; 2], b: [f64; 2]| [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
                let (ab, bc, ca) = (m(t[0], t[1]), m(t[1], t[2]), m(t[2], t[0]));
                stack.extend([[t[0], ab, ca], [ab, t[1], bc], [ca, bc, t[2]], [ab, bc, ca]].map(|t| (t, depth + 1)));
                continue;
            }
            let area = ((t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[2][0] - t[0][0]) * (t[1][1] - t[0][1])).abs() / 2.0;
            // The density falls with distance: its least on a triangle is
            // at the farthest vertex; its most, for a hole's triangle, at
            // the nearest point (taken as the nadir point itself when the
            // nearest vertex is within the triangle's size of it).
            let far = t.iter().map(|&p| dist(p)).fold(0.0, f64::max);
            let near = (t.iter().map(|&p| dist(p)).fold(f64::INFINITY, f64::min) - diameter).max(0.0);
            omega += if sign > 0.0 { area * density(far) } else { -area * density(near) };
        }
    }
    let bound = (omega * (1.0 - 1e-9) / sensor).ceil();
    (bound.is_finite() && bound >= 1.0).then_some(bound as usize).or(Some(1))
}

fn dist_between(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}
