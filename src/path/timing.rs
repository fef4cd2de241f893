//! Time: the gimbal's rest-to-rest moves, the slew-time path metric and the
//! scan schedule (docs/geometry.md, "Time").
//!
//! Per axis, a move of `d` radians with rate limit `w` and acceleration
//! limit `a` takes `d / w` without an acceleration limit, `2 sqrt(d / a)`
//! when `d ≤ w² / a` (triangular profile) and `d / w + w / a` beyond
//! (trapezoidal). Both axes move at once, so a step takes the longer of the
//! two. After each step the gimbal settles; each stare lasts the exposure.

use super::{PathMetric, outer_turn};
use crate::geometry::Orientation;

/// A gimbal's dynamics and the camera's exposure, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Rate limits `[pitch, outer axis]`, rad/s, > 0.
    pub rate: [f64; 2],
    /// Acceleration limits `[pitch, roll]`, rad/s², > 0; `None` for none.
    pub accel: Option<[f64; 2]>,
    /// Settling after each step, s, ≥ 0.
    pub settle: f64,
    /// One stare, s, ≥ 0.
    pub exposure: f64,
    /// Whether the outer axis turns without end (a continuous yaw): its
    /// moves then take the shorter way round.
    pub wraps: bool,
}

impl Timing {
    /// Rest-to-rest time of a move of `d ≥ 0` radians on axis `axis`
    /// (0 pitch, 1 roll).
    ///
    /// # Examples
    ///
    /// ```
    /// use stepstare::path::Timing;
    ///
    /// let t = Timing { rate: [1.0, 1.0], accel: Some([4.0, 4.0]), settle: 0.0, exposure: 0.0, wraps: false };
    /// // Triangular: 0.25 rad ≤ w²/a = 0.25 rad takes 2 sqrt(d/a) = 0.5 s.
    /// assert!((t.axis_time(0, 0.25) - 0.5).abs() < 1e-15);
    /// // Trapezoidal: 1 rad takes d/w + w/a = 1.25 s.
    /// assert!((t.axis_time(1, 1.0) - 1.25).abs() < 1e-15);
    /// ```
    pub fn axis_time(&self, axis: usize, d: f64) -> f64 {
        let w = self.rate[axis];
        match self.accel {
            None => d / w,
            Some(a) => {
                let a = a[axis];
                if d <= w * w / a { 2.0 * (d / a).sqrt() } else { d / w + w / a }
            }
        }
    }

    /// Time of one step between two orientations: both axes at once.
    pub fn step(&self, from: Orientation, to: Orientation) -> f64 {
        self.axis_time(0, (from.pitch - to.pitch).abs()).max(self.axis_time(1, outer_turn(from, to, self.wraps)))
    }
}

/// The slew-time path cost: seconds of the step between two orientations.
/// Settle and exposure are the same for every leg, so the order that
/// minimises the steps minimises the scan.
impl PathMetric for Timing {
    fn cost(&self, a: Orientation, b: Orientation) -> f64 {
        self.step(a, b)
    }
}

/// The schedule of a path: when each cell is stared at.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// Mid-exposure time of each cell, by cell index, s from the scan's start.
    pub time: Vec<f64>,
    /// End of the last stare, s.
    pub scan_time: f64,
    /// Period of a repeated closed tour (`scan_time` + the step back + settle).
    pub revisit: Option<f64>,
}

/// The schedule of visiting `cells` (orientations by index) in `order`:
/// stare `k` starts at `s_k`, `s_0 = 0`, `s_{k+1} = s_k + exposure + step +
/// settle`; a cell's time is its mid-exposure; `closed` adds the revisit
/// period.
///
/// # Examples
///
/// ```
/// use stepstare::geometry::Orientation;
/// use stepstare::path::{Timing, schedule};
///
/// let t = Timing { rate: [0.5, 0.5], accel: None, settle: 0.1, exposure: 0.02, wraps: false };
/// let o = |pitch, roll| Orientation { pitch, roll };
/// let s = schedule(&[o(0.0, 0.0), o(0.0, 0.1)], &[0, 1], &t, true);
/// assert!((s.time[1] - (0.02 + 0.2 + 0.1 + 0.01)).abs() < 1e-15);
/// assert!((s.scan_time - 0.34).abs() < 1e-15);
/// assert!((s.revisit.unwrap() - 0.64).abs() < 1e-15);
/// ```
pub fn schedule(cells: &[Orientation], order: &[usize], timing: &Timing, closed: bool) -> Schedule {
    let mut time = vec![0.0; cells.len()];
    let mut start = 0.0;
    for (k, &i) in order.iter().enumerate() {
        if k > 0 {
            start += timing.exposure + timing.step(cells[order[k - 1]], cells[i]) + timing.settle;
        }
        time[i] = start + timing.exposure / 2.0;
    }
    let scan_time = if order.is_empty() { 0.0 } else { start + timing.exposure };
    let revisit = match (closed, order.first(), order.last()) {
        (true, Some(&a), Some(&b)) => Some(scan_time + timing.step(cells[b], cells[a]) + timing.settle),
        _ => None,
    };
    Schedule { time, scan_time, revisit }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::{Chebyshev, CostMatrix, TourOptions, oracle::brute_force_tour, path_length, tour};

    fn random_cells(seed: u64, n: usize) -> Vec<crate::coverage::Cell> {
        let mut next = crate::path::oracle::uniform(seed);
        (0..n).map(|_| crate::coverage::Cell { orientation: Orientation { pitch: next() - 0.5, roll: next() - 0.5 }, zone: 0 }).collect()
    }

    #[test]
    fn equal_rates_without_acceleration_order_like_chebyshev() {
        let t = Timing { rate: [0.7, 0.7], accel: None, settle: 0.05, exposure: 0.01, wraps: false };
        let budget = crate::budget::Budget::unlimited();
        for seed in 0..20 {
            let cells = random_cells(seed, 5 + (seed as usize % 10));
            let by_time = tour(&CostMatrix::new(&cells, &t), &TourOptions::default(), &budget).unwrap();
            let by_angle = tour(&CostMatrix::new(&cells, &Chebyshev), &TourOptions::default(), &budget).unwrap();
            assert!((by_time.length * 0.7 - by_angle.length).abs() < 1e-12, "seed {seed}");
            assert_eq!(by_time.order, by_angle.order, "seed {seed}");
        }
    }

    #[test]
    fn time_optimal_tours_equal_brute_force() {
        let t = Timing { rate: [1.0, 0.4], accel: Some([3.0, 1.5]), settle: 0.0, exposure: 0.0, wraps: false };
        let budget = crate::budget::Budget::unlimited();
        for n in 2..=10 {
            for seed in 0..4 {
                let cells = random_cells(100 + seed * 13 + n as u64, n);
                let c = CostMatrix::new(&cells, &t);
                let p = tour(&c, &TourOptions::default(), &budget).unwrap();
                let best = brute_force_tour(&c);
                assert!(p.optimal && (p.length - best).abs() < 1e-12, "n {n}: {} vs {best}", p.length);
                assert!((path_length(&c, &p.order, true) - p.length).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn profiles_are_continuous_at_the_switch() {
        let t = Timing { rate: [2.0, 2.0], accel: Some([5.0, 5.0]), settle: 0.0, exposure: 0.0, wraps: false };
        let d = 4.0 / 5.0;
        assert!((t.axis_time(0, d * (1.0 - 1e-12)) - t.axis_time(0, d * (1.0 + 1e-12))).abs() < 1e-9);
        assert_eq!(t.axis_time(0, 0.0), 0.0);
    }
}
