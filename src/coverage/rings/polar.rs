//! The ROI as the rings see it: in the body-aligned ground frame around
//! the nadir point, its exact yaw ranges within a ring, and the polar
//! raster that steers the ring widths.

use super::stares_for;
use crate::coverage::Scene;
use crate::geometry::{Roi, circumscribed, ring, roi_polygon};
use std::f64::consts::{PI, TAU};

/// Rays of the polar raster that steers the ring widths.
const RAYS: usize = 720;
/// Sides of the polygon a circular ROI is planned as.
const RING_CIRCLE_SEGMENTS: usize = 128;

/// The ROI in the body-aligned ground frame around the nadir point.
pub(super) struct Local {
    /// Every ring of the ROI (outer rings and holes) as edges `(a, b)`.
    edges: Vec<([f64; 2], [f64; 2])>,
    /// Along each ray of the raster, the nearest and farthest ROI point
    /// (empty rays have `[∞, −∞]`): holes are ignored, the count only steers.
    raster: Vec<[f64; 2]>,
}

impl Local {
    pub(super) fn new(scene: &Scene) -> Local {
        let pf = scene.platform();
        // A circle as a circumscribed polygon (it holds the circle, so the
        // cover stays complete) of fewer sides than the coverage rate's:
        // every ring's yaw range walks its edges.
        let world = match scene.roi() {
            Roi::Circle { center, radius } => geo::MultiPolygon(vec![ring(circumscribed(*center, *radius, RING_CIRCLE_SEGMENTS))]),
            roi => roi_polygon(roi),
        };
        let mut edges = Vec::new();
        for p in &world.0 {
            for l in std::iter::once(p.exterior()).chain(p.interiors()) {
                for s in l.lines() {
                    edges.push((pf.to_local([s.start.x, s.start.y]), pf.to_local([s.end.x, s.end.y])));
                }
            }
        }
        let raster = raster(&edges)
            .into_iter()
            .map(|iv| [iv.first().map_or(f64::INFINITY, |i| i[0]), iv.last().map_or(f64::NEG_INFINITY, |i| i[1])])
            .collect();
        Local { edges, raster }
    }

    /// Whether `p` lies inside the ROI (even–odd over every ring).
    fn contains(&self, p: [f64; 2]) -> bool {
        let mut inside = false;
        for &(a, b) in &self.edges {
            if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]) {
                inside = !inside;
            }
        }
        inside
    }

    /// Nearest and farthest ROI distance from the nadir point.
    pub(super) fn radii(&self) -> (f64, f64) {
        let near = self.edges.iter().map(|&(a, b)| segment_distance(a, b)).fold(f64::INFINITY, f64::min);
        let far = self.edges.iter().map(|&(a, _)| a[0].hypot(a[1])).fold(0.0, f64::max);
        (if self.contains([0.0, 0.0]) { 0.0 } else { near }, far)
    }

    /// Stares a ring of half-width `w` would need, by the raster.
    pub(super) fn estimate(&self, r1: f64, r2: f64, w: f64) -> usize {
        let occupied: Vec<bool> = self.raster.iter().map(|i| i[0] <= r2 && i[1] >= r1).collect();
        runs(&occupied).iter().map(|&(_, len)| stares_for(len, w)).sum()
    }

    /// The ROI's yaw ranges within the ring `[r1, r2]`, exactly: the angles
    /// swept by the boundary of the ROI's part in the ring (the ROI's edges
    /// within the ring, the ring's circles within the ROI), which for a part
    /// away from the nadir point are the angles the part spans. `(start,
    /// length)` in radians, or one range of a full turn.
    pub(super) fn yaw_ranges(&self, r1: f64, r2: f64) -> Vec<(f64, f64)> {
        const FULL: (f64, f64) = (-PI, TAU);
        if r1 <= 0.0 && self.contains([0.0, 0.0]) {
            return vec![FULL];
        }
        // Widened a little either way: the ranges may only grow.
        let (lo, hi) = (r1 * (1.0 - 1e-12), r2 * (1.0 + 1e-12));
        let mut sweeps = Vec::new();
        for &(a, b) in &self.edges {
            for (t0, t1) in within_ring(a, b, lo, hi) {
                let (p, q) = (lerp(a, b, t0), lerp(a, b, t1));
                if segment_distance(p, q) <= 0.0 {
                    // Through the nadir point: every yaw is near.
                    return vec![FULL];
                }
                let a0 = p[1].atan2(p[0]);
                let d = wrap(q[1].atan2(q[0]) - a0);
                sweeps.push(if d >= 0.0 { (a0, d) } else { (a0 + d, -d) });
            }
        }
        for r in [lo, hi] {
            if r <= 0.0 {
                continue;
            }
            let mut cuts: Vec<f64> = Vec::new();
            for &(a, b) in &self.edges {
                for t in circle_crossings(a, b, r) {
                    let p = lerp(a, b, t);
                    cuts.push(p[1].atan2(p[0]));
                }
            }
            if cuts.is_empty() {
                if self.contains([r, 0.0]) {
                    return vec![FULL];
                }
                continue;
            }
            cuts.sort_by(f64::total_cmp);
            for (k, &c) in cuts.iter().enumerate() {
                let next = if k + 1 < cuts.len() { cuts[k + 1] } else { cuts[0] + TAU };
                let mid = 0.5 * (c + next);
                if next > c && self.contains([r * mid.cos(), r * mid.sin()]) {
                    sweeps.push((c, next - c));
                }
            }
        }
        join_arcs(sweeps)
    }
}

/// `a + t (b − a)`.
fn lerp(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// The roots in `[0, 1]` of `|a + t (b − a)|² = r²`.
fn circle_crossings(a: [f64; 2], b: [f64; 2], r: f64) -> Vec<f64> {
    let e = [b[0] - a[0], b[1] - a[1]];
    let (qa, qb, qc) = (e[0] * e[0] + e[1] * e[1], 2.0 * (a[0] * e[0] + a[1] * e[1]), a[0] * a[0] + a[1] * a[1] - r * r);
    let disc = qb * qb - 4.0 * qa * qc;
    if qa <= 0.0 || disc < 0.0 {
        return vec![];
    }
    let s = disc.sqrt();
    [(-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa)].into_iter().filter(|t| (0.0..=1.0).contains(t)).collect()
}

/// The parameter intervals of the segment `ab` within `lo ≤ |p| ≤ hi`.
fn within_ring(a: [f64; 2], b: [f64; 2], lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let e = [b[0] - a[0], b[1] - a[1]];
    let (qa, qb, qc) = (e[0] * e[0] + e[1] * e[1], 2.0 * (a[0] * e[0] + a[1] * e[1]), a[0] * a[0] + a[1] * a[1]);
    // |p|² = qa t² + qb t + qc is convex in t: below a level on one interval.
    let below = |r: f64| -> Option<(f64, f64)> {
        let disc = qb * qb - 4.0 * qa * (qc - r * r);
        if qa <= 0.0 {
            return (qc <= r * r).then_some((0.0, 1.0));
        }
        if disc < 0.0 {
            return None;
        }
        let s = disc.sqrt();
        Some(((-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa)))
    };
    let Some((o0, o1)) = below(hi) else { return vec![] };
    let (o0, o1) = (o0.max(0.0), o1.min(1.0));
    if o0 > o1 {
        return vec![];
    }
    match below(lo).filter(|_| lo > 0.0) {
        Some((i0, i1)) if i1 > o0 && i0 < o1 => [(o0, i0.min(o1)), (i1.max(o0), o1)].into_iter().filter(|(x, y)| y >= x).collect(),
        _ => vec![(o0, o1)],
    }
}

/// Along each ray of the raster, the radial intervals inside the ROI
/// (even–odd): every edge meets only the rays in its own sweep.
fn raster(edges: &[([f64; 2], [f64; 2])]) -> Vec<Vec<[f64; 2]>> {
    let step = TAU / RAYS as f64;
    let mut hits: Vec<Vec<f64>> = vec![Vec::new(); RAYS];
    for &(a, b) in edges {
        let a0 = a[1].atan2(a[0]);
        let d = wrap(b[1].atan2(b[0]) - a0);
        let (from, len) = if d >= 0.0 { (a0, d) } else { (a0 + d, -d) };
        // The rays whose angle lies in the sweep, one more either way.
        let first = ((from + PI) / step - 0.5).floor() as i64 - 1;
        let count = (len / step).ceil() as i64 + 3;
        for k in first..first + count {
            let k = k.rem_euclid(RAYS as i64) as usize;
            let (s, c) = ((k as f64 + 0.5) * step - PI).sin_cos();
            // Solve t u = a + j (b − a), t ≥ 0, 0 ≤ j < 1.
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let den = c * ey - s * ex;
            if den.abs() < 1e-300 {
                continue;
            }
            let t = (a[0] * ey - a[1] * ex) / den;
            let j = (a[0] * s - a[1] * c) / den;
            if t >= 0.0 && (0.0..1.0).contains(&j) {
                hits[k].push(t);
            }
        }
    }
    hits.into_iter()
        .map(|mut h| {
            h.sort_by(f64::total_cmp);
            let mut out = Vec::new();
            let mut it = h.iter().copied();
            if h.len() % 2 == 1 {
                out.push([0.0, it.next().unwrap_or(0.0)]);
            }
            while let (Some(a), Some(b)) = (it.next(), it.next()) {
                out.push([a, b]);
            }
            out
        })
        .collect()
}

/// `a ∈ [−3π, 3π)` as an angle in `[0, 2π)` (cheaper than `rem_euclid`).
#[inline]
pub(super) fn turn(a: f64) -> f64 {
    if a < 0.0 {
        if a + TAU < 0.0 { a + 2.0 * TAU } else { a + TAU }
    } else if a >= TAU {
        a - TAU
    } else {
        a
    }
}

/// `a` wrapped to `(-π, π]`.
pub(super) fn wrap(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI { w + TAU } else { w }
}

/// Distance from the origin to the segment `ab`.
fn segment_distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 { (-(a[0] * dx + a[1] * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (a[0] + t * dx).hypot(a[1] + t * dy)
}

/// Runs of occupied raster rays as `(start, length)` arcs, a full turn as
/// one arc.
fn runs(occupied: &[bool]) -> Vec<(f64, f64)> {
    let n = occupied.len();
    let step = TAU / n as f64;
    if occupied.iter().all(|&o| o) {
        return vec![(-PI, TAU)];
    }
    let Some(gap) = occupied.iter().position(|&o| !o) else { return vec![] };
    let mut out = Vec::new();
    let mut start = None;
    for k in 1..=n {
        let i = (gap + k) % n;
        match (occupied[i], start) {
            (true, None) => start = Some(k),
            (false, Some(s)) => {
                out.push((-PI + ((gap + s) % n) as f64 * step, (k - s) as f64 * step));
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// Arcs `(start, length ≥ 0)` joined into disjoint ones; a full turn when
/// they leave no gap.
fn join_arcs(mut arcs: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    if arcs.is_empty() {
        return arcs;
    }
    for a in &mut arcs {
        a.0 = a.0.rem_euclid(TAU);
    }
    arcs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, f64)> = Vec::new();
    for (s, l) in arcs {
        match merged.last_mut() {
            // Adjacent edges' sweeps meet up to rounding.
            Some(m) if s <= m.0 + m.1 + 1e-9 => m.1 = m.1.max(s + l - m.0),
            _ => merged.push((s, l)),
        }
    }
    // The last arc may run past a full turn into the first.
    while merged.len() > 1 {
        let (first, last) = (merged[0], merged[merged.len() - 1]);
        if last.0 + last.1 + 1e-9 >= first.0 + TAU {
            merged.pop();
            let end = (last.0 + last.1).max(first.0 + first.1 + TAU);
            merged[0] = (last.0, end - last.0);
        } else {
            break;
        }
    }
    if merged.iter().any(|m| m.1 >= TAU - 1e-9) {
        return vec![(-PI, TAU)];
    }
    merged
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arcs_join_across_the_turn() {
        let joined = join_arcs(vec![(3.0, 0.2), (3.2, 0.3), (-2.5, 0.4)]);
        assert_eq!(joined.len(), 2, "{joined:?}");
        // 3.0 .. 3.5 runs past π into −2.78; then −2.5 .. −2.1.
        assert!(joined.iter().any(|a| (a.1 - 0.5).abs() < 1e-12));
        let full = join_arcs((0..8).map(|k| (f64::from(k) * 0.8, 0.81)).collect());
        assert_eq!(full, vec![(-PI, TAU)]);
        assert!(join_arcs(vec![]).is_empty());
    }
}
