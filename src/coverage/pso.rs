//! Particle swarm optimisation (PSO), the paper's second baseline (Sec. 5.4,
//! after Mansouri et al. [33]).
//!
//! `n` free orientations are optimised together; a particle is the vector of
//! their `2n` angles, confined to the ROI's angular extent widened by half a
//! field of view. The cost is `1 − CR`. The number of cells is found by
//! binary search between 1 and AHG's count (the upper bound, as in the
//! paper), accepting an `n` when the swarm reaches `CR ≥ 1 − 2 %`.
//!
//! Inside the swarm, `CR` is estimated on a fixed Halton point set of the
//! ROI (a few microseconds per particle instead of a clipping); a swarm's
//! answer is accepted only when the exact clipped `CR` of
//! [`RoiClipper::coverage_rate`] meets the threshold, so the answer
//! never claims more than it covers. Runs are deterministic for a seed; the
//! time budget is a safety net that ends the search with the best accepted
//! answer so far (at worst AHG's own cells, which cover completely).

use super::{Cell, Coverage, PlanError, PlanOptions, Scene};
use crate::budget::Budget;
use crate::geometry::{Orientation, Roi, RoiClipper, bbox};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use std::time::{Duration, Instant};

/// Largest accepted uncovered fraction (the paper's 2 % threshold).
pub const PSO_THRESHOLD: f64 = 0.02;

/// Points of the Halton set that estimates `CR` inside the swarm.
const SAMPLES: usize = 1024;

/// Inertia and acceleration weights (Clerc–Kennedy constriction values).
const INERTIA: f64 = 0.7298;
const PULL: f64 = 1.49618;

/// Tunables of the PSO baseline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PsoOptions {
    /// Seed of the swarm's random numbers.
    pub seed: u64,
    /// Particles per swarm.
    pub particles: usize,
    /// Iterations per swarm (one swarm per tried cell count).
    pub iterations: usize,
    /// Wall-clock cap of the whole search.
    pub time_budget: Duration,
}

impl Default for PsoOptions {
    fn default() -> Self {
        PsoOptions { seed: 0, particles: 30, iterations: 200, time_budget: Duration::from_secs(2) }
    }
}

fn halton(mut i: usize, base: usize) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= base as f64;
        r += f * (i % base) as f64;
        i /= base;
    }
    r
}

/// Whether `p` is inside (or on) the counter-clockwise convex polygon `ring`.
pub(crate) fn convex_contains(ring: &[[f64; 2]], p: [f64; 2]) -> bool {
    (0..ring.len()).all(|k| {
        let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0.0
    })
}

pub(crate) fn roi_contains(roi: &Roi, p: [f64; 2]) -> bool {
    match roi {
        Roi::Circle { center, radius } => (p[0] - center[0]).hypot(p[1] - center[1]) <= *radius,
        Roi::Polygon { vertices } => convex_contains(vertices, p),
        Roi::Region(r) => r.contains(p),
    }
}

struct Swarm<'a> {
    scene: &'a Scene,
    samples: Vec<[f64; 2]>,
    clipper: RoiClipper<'a>,
    /// Per-dimension bounds of one cell: pitch, then roll.
    lo: [f64; 2],
    hi: [f64; 2],
    opts: PsoOptions,
    deadline: Instant,
    budget: &'a Budget,
}

impl Swarm<'_> {
    fn footprints(&self, x: &[f64]) -> Vec<[[f64; 2]; 4]> {
        x.chunks_exact(2)
            .filter_map(|c| self.scene.platform().footprint(self.scene.camera(), Orientation { pitch: c[0], roll: c[1] }))
            .collect()
    }

    fn sampled_rate(&self, x: &[f64]) -> f64 {
        let quads = self.footprints(x);
        let hit = self.samples.iter().filter(|&&p| quads.iter().any(|q| convex_contains(q, p))).count();
        hit as f64 / self.samples.len() as f64
    }

    fn exact_rate(&self, x: &[f64]) -> f64 {
        self.clipper.coverage_rate(&self.footprints(x))
    }

    /// One swarm of `n` cells; the accepted positions and their exact `CR`.
    fn run(&self, n: usize, seed_cells: &[Cell]) -> Option<(Vec<f64>, f64)> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.opts.seed ^ (n as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let dims = 2 * n;
        let range = [self.hi[0] - self.lo[0], self.hi[1] - self.lo[1]];
        let vmax = [0.2 * range[0], 0.2 * range[1]];
        let clamp = |x: &mut [f64]| {
            for (k, v) in x.iter_mut().enumerate() {
                *v = v.clamp(self.lo[k % 2], self.hi[k % 2]);
            }
        };
        let mut pos: Vec<Vec<f64>> = Vec::with_capacity(self.opts.particles);
        // Particle 0 starts from AHG's cells thinned evenly to n; the others
        // aim each cell at a random sample point of the ROI.
        let m = seed_cells.len();
        pos.push(
            (0..n)
                .flat_map(|k| {
                    let o = seed_cells[(k * m + m / 2) / n.max(1) % m.max(1)].orientation;
                    [o.pitch, o.roll]
                })
                .collect(),
        );
        while pos.len() < self.opts.particles.max(1) {
            let x: Vec<f64> = (0..n)
                .flat_map(|_| {
                    let p = self.samples[rng.random_range(0..self.samples.len())];
                    let (pitch, roll) = self.scene.platform().local_to_sphere(self.scene.platform().to_local(p));
                    [pitch, roll]
                })
                .collect();
            pos.push(x);
        }
        for x in &mut pos {
            clamp(x);
        }
        let mut vel: Vec<Vec<f64>> =
            (0..pos.len()).map(|_| (0..dims).map(|k| rng.random_range(-0.5..=0.5) * vmax[k % 2]).collect()).collect();
        let mut best: Vec<(Vec<f64>, f64)> = pos.iter().map(|x| (x.clone(), self.sampled_rate(x))).collect();
        let g = best.iter().enumerate().max_by(|a, b| a.1.1.total_cmp(&b.1.1)).map(|(i, _)| i).unwrap_or(0);
        let mut global = best[g].clone();
        let mut checked = f64::NEG_INFINITY;
        let target = 1.0 - PSO_THRESHOLD;
        for _ in 0..self.opts.iterations {
            // The sampled rate errs by about a percent: try the exact rate
            // once the estimate is comfortably past the threshold.
            if global.1 >= target + 0.005 && global.1 > checked {
                checked = global.1;
                let exact = self.exact_rate(&global.0);
                if exact >= target {
                    return Some((global.0, exact));
                }
            }
            if Instant::now() >= self.deadline || self.budget.is_spent() {
                return None;
            }
            for (p, x) in pos.iter_mut().enumerate() {
                let v = &mut vel[p];
                for k in 0..dims {
                    let (r1, r2): (f64, f64) = (rng.random(), rng.random());
                    let nv = INERTIA * v[k] + PULL * r1 * (best[p].0[k] - x[k]) + PULL * r2 * (global.0[k] - x[k]);
                    v[k] = nv.clamp(-vmax[k % 2], vmax[k % 2]);
                    x[k] += v[k];
                }
                clamp(x);
                let rate = self.sampled_rate(x);
                if rate > best[p].1 {
                    best[p] = (x.clone(), rate);
                    if rate > global.1 {
                        global = (x.clone(), rate);
                    }
                }
            }
        }
        let exact = self.exact_rate(&global.0);
        (exact >= target).then_some((global.0, exact))
    }
}

pub(crate) fn plan(scene: &Scene, opts: &PlanOptions, budget: &Budget) -> Result<Coverage, PlanError> {
    let start = Instant::now();
    let upper = super::calipers(scene, opts, super::ahg::Strides::Adaptive, budget)?;
    let cam = scene.camera();
    let s = scene.sphere();
    let g = scene.gimbal();
    let lo = [(s.lat_min - cam.fov_pitch() / 2.0).max(g.pitch[0]), (s.lon_min - cam.fov_roll() / 2.0).max(g.roll[0])];
    let hi = [(s.lat_max + cam.fov_pitch() / 2.0).min(g.pitch[1]), (s.lon_max + cam.fov_roll() / 2.0).min(g.roll[1])];
    let samples = halton_points(scene.roi());
    let swarm = Swarm {
        scene,
        samples,
        clipper: RoiClipper::new(scene.roi()),
        lo,
        hi,
        opts: opts.pso,
        deadline: start + opts.pso.time_budget,
        budget,
    };
    let mut best: Vec<Orientation> = upper.cells.iter().map(|c| c.orientation).collect();
    let (mut lo_n, mut hi_n) = (1usize, best.len());
    while lo_n < hi_n && Instant::now() < swarm.deadline {
        budget.check()?;
        let mid = (lo_n + hi_n) / 2;
        match swarm.run(mid, &upper.cells) {
            Some((x, _)) => {
                best = x.chunks_exact(2).map(|c| Orientation { pitch: c[0], roll: c[1] }).collect();
                hi_n = mid;
            }
            None => lo_n = mid + 1,
        }
    }
    // A swarm stopped by the budget returns no answer; the caller's request
    // is gone, so say so rather than answer with a shorter search.
    budget.check()?;
    best.sort_by(|a, b| a.pitch.total_cmp(&b.pitch).then(a.roll.total_cmp(&b.roll)));
    let cells: Vec<Cell> = best.into_iter().map(|orientation| Cell { orientation, zone: 0 }).collect();
    Ok(Coverage { zones: usize::from(!cells.is_empty()), cells })
}

/// The first [`SAMPLES`] points of the 2-D Halton sequence (bases 2, 3) over
/// the ROI's bounding box that fall inside the ROI.
fn halton_points(roi: &Roi) -> Vec<[f64; 2]> {
    let (min, max) = match roi {
        Roi::Circle { center, radius } => ([center[0] - radius, center[1] - radius], [center[0] + radius, center[1] + radius]),
        Roi::Polygon { vertices } => bbox(vertices),
        Roi::Region(r) => bbox(r.parts().iter().flat_map(|p| &p.outer)),
    };
    let mut out = Vec::with_capacity(SAMPLES);
    let mut i = 1;
    // A validated ROI has positive area, so points keep arriving; the cap
    // only guards a sliver so thin that its box is nearly empty of it.
    while out.len() < SAMPLES && i < 1000 * SAMPLES {
        let p = [min[0] + (max[0] - min[0]) * halton(i, 2), min[1] + (max[1] - min[1]) * halton(i, 3)];
        if roi_contains(roi, p) {
            out.push(p);
        }
        i += 1;
    }
    if out.is_empty() {
        out.push([(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0]);
    }
    out
}
