//! A map segment's walk over the grid: where it crosses grid lines and
//! diagonals (between two crossings it lies on one triangle), only over
//! the grid's own extent, so that a segment's cost is bounded by the grid.

use super::Surface;

impl Surface {
    /// The parameters in `[0, 1]` (sorted, with both ends) where the map
    /// segment `a → b` crosses a grid line or a cell's diagonal over the
    /// grid, and where it enters and leaves the grid: between two of them
    /// the segment lies on one triangle, or off the grid.
    pub fn crossings(&self, a: [f64; 2], b: [f64; 2]) -> Vec<f64> {
        let mut ts = Vec::new();
        self.each_crossing(a, b, |t| {
            ts.push(t);
            true
        });
        ts
    }

    /// [`Surface::crossings`] one at a time, in order, until `visit`
    /// returns `false`: the three families of lines (columns, rows,
    /// diagonals) each cross the segment at evenly spaced parameters, merged
    /// here without sorting. Only the part of the segment over the grid is
    /// walked (where it enters and leaves the grid count as crossings): a
    /// segment far longer than the grid, or far off it, costs no more than
    /// one across it.
    pub fn each_crossing(&self, a: [f64; 2], b: [f64; 2], mut visit: impl FnMut(f64) -> bool) {
        let (ga, gb) = (self.grid_coords(a), self.grid_coords(b));
        if !visit(0.0) {
            return;
        }
        let finite = ga.iter().chain(&gb).all(|v| v.is_finite());
        let Some((t_in, t_out)) = self.over_grid(ga, gb).filter(|_| finite) else {
            visit(1.0);
            return;
        };
        // Per family: the next parameter and the step between crossings,
        // from where the segment enters the grid.
        let family = |from: f64, to: f64| -> (f64, f64) {
            let d = to - from;
            if d.abs() < 1e-15 {
                return (f64::INFINITY, f64::INFINITY);
            }
            let at = from + t_in * d;
            let next = if d > 0.0 { at.floor() + 1.0 } else { at.ceil() - 1.0 };
            (t_in + (next - at) / d, 1.0 / d.abs())
        };
        let mut fam = [family(ga[0], gb[0]), family(ga[1], gb[1]), family(ga[0] - ga[1], gb[0] - gb[1])];
        let mut last = 0.0;
        if t_in > 1e-12 {
            last = t_in;
            if !visit(t_in) {
                return;
            }
        }
        loop {
            let k = (0..3).min_by(|&x, &y| fam[x].0.total_cmp(&fam[y].0)).unwrap_or(0);
            let t = fam[k].0;
            if t >= t_out {
                break;
            }
            fam[k].0 += fam[k].1;
            if t - last > 1e-12 {
                last = t;
                if !visit(t) {
                    return;
                }
            }
        }
        if t_out < 1.0 - 1e-12 && t_out - last > 1e-12 && !visit(t_out) {
            return;
        }
        visit(1.0);
    }

    /// At most how many parameters [`Surface::crossings`] gives for the
    /// map segment `a → b`: counted from its length over the grid, without
    /// walking it.
    pub fn crossings_at_most(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        let (ga, gb) = (self.grid_coords(a), self.grid_coords(b));
        let (du, dv) = (gb[0] - ga[0], gb[1] - ga[1]);
        let lines = du.abs() + dv.abs() + (du - dv).abs();
        match self.over_grid(ga, gb) {
            Some((t0, t1)) if lines.is_finite() => (t1 - t0) * lines + 7.0,
            Some(_) => f64::INFINITY,
            None => 2.0,
        }
    }

    /// The parameters `[t_in, t_out]` of the grid-coordinate segment
    /// `ga → gb` over the grid's extent, when it meets it.
    fn over_grid(&self, ga: [f64; 2], gb: [f64; 2]) -> Option<(f64, f64)> {
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let hi = [(self.grid.nx - 1) as f64, (self.grid.ny - 1) as f64];
        for k in 0..2 {
            let d = gb[k] - ga[k];
            if d.abs() < 1e-300 {
                if ga[k] < 0.0 || ga[k] > hi[k] {
                    return None;
                }
                continue;
            }
            let (u, v) = ((0.0 - ga[k]) / d, (hi[k] - ga[k]) / d);
            t0 = t0.max(u.min(v));
            t1 = t1.min(u.max(v));
        }
        (t0 <= t1 && t0.is_finite() && t1.is_finite()).then_some((t0, t1))
    }
}
