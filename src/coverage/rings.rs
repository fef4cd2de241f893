//! AHG for a pan–tilt gimbal (`yaw_pitch`): the paper's zones and calipers
//! on the scanning sphere whose poles lie on the body's down axis.
//!
//! Constant pitch is a circle around the nadir point on the ground and
//! constant yaw a ray from it, so the zones are rings, the polar cap is a
//! disk at nadir, and a yaw turns a footprint about the nadir point
//! without changing its shape. For a ring `r1 ≤ ρ ≤ r2` and a pitch `θ`
//! the inscribed band of the paper becomes the widest sector
//! `|α| ≤ w` of the ring inside the footprint at yaw 0 ([`half_width`]:
//! both bounding arcs inside the convex footprint, which then holds their
//! hull and so the sector). The zonal caliper is the ROI's yaw range in
//! the ring, exactly (the angles its boundary there sweeps); the stares of a ring step by at most `2w`
//! across it. The meridional caliper chooses each ring's outer radius and
//! pitch to cover the most radius per stare, estimated on a polar raster of
//! the ROI: the estimate only steers, the cover is exact either way.

use super::{Cell, Coverage, MARGIN, PlanError, PlanOptions, Scene, roi_refused};
use crate::budget::Budget;
use crate::field::{Axis, Field, Invalid, Reason};
use crate::geometry::{GimbalKind, HORIZON_TOLERANCE, Orientation, Roi, circumscribed, ring, roi_polygon};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Rays of the polar raster that steers the ring widths.
const RAYS: usize = 720;
/// Sides of the polygon a circular ROI is planned as.
const RING_CIRCLE_SEGMENTS: usize = 128;
/// Outer radii tried for each ring.
const CANDIDATES: usize = 8;
/// Finer outer radii tried either side of the best coarse one.
const FINE_CANDIDATES: usize = 3;
/// Pitches sampled before the golden-section refinement.
const PITCH_SAMPLES: usize = 6;
/// Golden-section steps after the samples (the bracket shrinks 0.618× each).
const GOLDEN_STEPS: usize = 14;

/// The ROI in the body-aligned ground frame around the nadir point.
struct Local {
    /// Every ring of the ROI (outer rings and holes) as edges `(a, b)`.
    edges: Vec<([f64; 2], [f64; 2])>,
    /// Along each ray of the raster, the nearest and farthest ROI point
    /// (empty rays have `[∞, −∞]`): holes are ignored, the count only steers.
    raster: Vec<[f64; 2]>,
}

impl Local {
    fn new(scene: &Scene) -> Local {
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
    fn radii(&self) -> (f64, f64) {
        let near = self.edges.iter().map(|&(a, b)| segment_distance(a, b)).fold(f64::INFINITY, f64::min);
        let far = self.edges.iter().map(|&(a, _)| a[0].hypot(a[1])).fold(0.0, f64::max);
        (if self.contains([0.0, 0.0]) { 0.0 } else { near }, far)
    }

    /// Stares a ring of half-width `w` would need, by the raster.
    fn estimate(&self, r1: f64, r2: f64, w: f64) -> usize {
        let occupied: Vec<bool> = self.raster.iter().map(|i| i[0] <= r2 && i[1] >= r1).collect();
        runs(&occupied).iter().map(|&(_, len)| stares_for(len, w)).sum()
    }

    /// The ROI's yaw ranges within the ring `[r1, r2]`, exactly: the angles
    /// swept by the boundary of the ROI's part in the ring (the ROI's edges
    /// within the ring, the ring's circles within the ROI), which for a part
    /// away from the nadir point are the angles the part spans. `(start,
    /// length)` in radians, or one range of a full turn.
    fn yaw_ranges(&self, r1: f64, r2: f64) -> Vec<(f64, f64)> {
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
fn turn(a: f64) -> f64 {
    if a < 0.0 {
        if a + TAU < 0.0 { a + 2.0 * TAU } else { a + TAU }
    } else if a >= TAU {
        a - TAU
    } else {
        a
    }
}

/// `a` wrapped to `(-π, π]`.
fn wrap(a: f64) -> f64 {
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

/// Stares of half-width `w` covering an arc of `len`.
fn stares_for(len: f64, w: f64) -> usize {
    if w >= PI {
        1
    } else if len >= TAU {
        (TAU / (2.0 * w)).ceil().max(1.0) as usize
    } else {
        ((len + 2.0 * MARGIN) / (2.0 * w)).ceil().max(1.0) as usize
    }
}

/// One edge of a footprint as a half-plane `n · p ≤ c`, with `|n|` and the
/// direction of `n` kept for the circle tests.
#[derive(Debug, Clone, Copy, Default)]
struct Edge {
    n: [f64; 2],
    c: f64,
    norm: f64,
    phi: f64,
}

/// The footprint at pitch `theta` and yaw 0 in the body-aligned ground
/// frame, as the half-planes of its counter-clockwise edges; `None` when a
/// corner does not meet the ground.
fn footprint(scene: &Scene, theta: f64) -> Option<[Edge; 4]> {
    let r = GimbalKind::YawPitch.rotation(Orientation { pitch: theta, roll: 0.0 });
    let h = scene.platform().altitude;
    let mut q = [[0.0; 2]; 4];
    for (slot, c) in q.iter_mut().zip(scene.camera().sensor_corners()) {
        let d = r * c;
        if d.z <= HORIZON_TOLERANCE * d.norm() {
            return None;
        }
        *slot = [h * d.x / d.z, h * d.y / d.z];
    }
    let area: f64 = (0..4).map(|k| q[k][0] * q[(k + 1) % 4][1] - q[(k + 1) % 4][0] * q[k][1]).sum();
    if area < 0.0 {
        q.reverse();
    }
    let mut out = [Edge::default(); 4];
    for k in 0..4 {
        let (a, b) = (q[k], q[(k + 1) % 4]);
        let n = [b[1] - a[1], a[0] - b[0]];
        out[k] = Edge { n, c: n[0] * a[0] + n[1] * a[1], norm: n[0].hypot(n[1]), phi: n[1].atan2(n[0]) };
    }
    Some(out)
}

/// How far the circle of radius `r` stays inside the half-planes from
/// yaw 0 either way: `π` for all of it, `None` when `(r, 0)` is outside.
fn arc_inside(planes: &[Edge; 4], r: f64) -> Option<f64> {
    let mut w = PI;
    for e in planes {
        if e.n[0] * r > e.c {
            return None;
        }
        let a = r * e.norm;
        if a <= e.c {
            continue;
        }
        let beta = (e.c / a).clamp(-1.0, 1.0).acos();
        // The circle leaves the half-plane on (φ − β, φ + β).
        w = w.min(turn(e.phi - beta)).min(turn(-(e.phi + beta)));
    }
    Some(w)
}

/// The half-width of the ring `[r1, r2]`'s widest sector inside the
/// footprint at pitch `theta` (0 when there is none).
fn half_width(scene: &Scene, theta: f64, r1: f64, r2: f64) -> f64 {
    let Some(planes) = footprint(scene, theta) else { return 0.0 };
    match (arc_inside(&planes, r1), arc_inside(&planes, r2)) {
        (Some(a), Some(b)) => (a.min(b) - MARGIN).max(0.0),
        _ => 0.0,
    }
}

/// The pitches whose footprint spans the ring `[r1, r2]` along its own
/// yaw: the near edge (elevation `θ − δ`, `δ = atan(l_y / 2f)`) at most
/// `r1` out, the far edge (`θ + δ`) at least `r2`, within `[lo, hi]`.
fn pitch_window(scene: &Scene, lo: f64, hi: f64, r1: f64, r2: f64) -> Option<(f64, f64)> {
    let h = scene.platform().altitude;
    let cam = scene.camera();
    let delta = (cam.height() / (2.0 * cam.focal_length)).atan();
    let elevation = |r: f64| if r <= 0.0 { -FRAC_PI_2 } else { -(h / r).atan() };
    let a = (elevation(r2) - delta).max(lo);
    let b = (elevation(r1) + delta).min(hi);
    (a < b).then_some((a, b))
}

/// The farthest outer radius a ring from `r1` can reach: where the
/// pitch window closes (the pitch limit and the horizon bound it too).
fn ring_reach(scene: &Scene, hi: f64, r1: f64) -> f64 {
    let h = scene.platform().altitude;
    let cam = scene.camera();
    let delta = (cam.height() / (2.0 * cam.focal_length)).atan();
    let inner = if r1 <= 0.0 { FRAC_PI_2 } else { (h / r1).atan() };
    // The far edge's depression: at least the window's, at most the limit's.
    let depression = (inner - 2.0 * delta).max(-(hi + delta));
    if depression <= 0.0 { f64::INFINITY } else { h / depression.tan() }
}

/// The pitch giving the ring its widest sector within `[lo, hi]`, and
/// that half-width: sampled over the pitch window, then refined by
/// golden sections.
fn best_pitch(scene: &Scene, lo: f64, hi: f64, r1: f64, r2: f64) -> (f64, f64) {
    let Some((lo, hi)) = pitch_window(scene, lo, hi, r1, r2) else { return (lo, 0.0) };
    let f = |t: f64| half_width(scene, t, r1, r2);
    let step = (hi - lo) / PITCH_SAMPLES as f64;
    let (mut best, mut bw) = (lo, f(lo));
    for k in 1..=PITCH_SAMPLES {
        let t = lo + step * k as f64;
        let w = f(t);
        if w > bw {
            (best, bw) = (t, w);
        }
    }
    if bw <= 0.0 {
        return (best, 0.0);
    }
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = ((best - step).max(lo), (best + step).min(hi));
    let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..GOLDEN_STEPS {
        if f1 >= f2 {
            (b, x2, f2) = (x2, x1, f1);
            x1 = b - g * (b - a);
            f1 = f(x1);
        } else {
            (a, x1, f1) = (x1, x2, f2);
            x2 = a + g * (b - a);
            f2 = f(x2);
        }
    }
    let (t, w) = if f1 >= f2 { (x1, f1) } else { (x2, f2) };
    if w > bw { (t, w) } else { (best, bw) }
}

/// AHG's cells for a `yaw_pitch` scene: rings from the ROI's nearest
/// point out to its farthest, each with its own pitch and yaw step.
pub(super) fn plan(scene: &Scene, opts: &PlanOptions, budget: &Budget) -> Result<Coverage, PlanError> {
    let local = Local::new(scene);
    let (near, far) = local.radii();
    let g = scene.gimbal();
    let (lo, hi) = (g.pitch[0].max(-FRAC_PI_2), g.pitch[1].min(0.0));
    if lo >= hi {
        return Err(Invalid::new(Field::ROI, Reason::BeyondReach { axis: Axis::Pitch, need: [-FRAC_PI_2, 0.0], limits: g.pitch }).into());
    }
    let mut cells = Vec::new();
    let mut r1 = if near <= MARGIN { 0.0 } else { near * (1.0 - 1e-12) };
    let mut zone = 0;
    while r1 < far {
        budget.check()?;
        // The farthest outer radius some pitch reaches from this inner one.
        let top = ring_reach(scene, hi, r1).min(far * (1.0 + 1e-9) + MARGIN);
        if top <= r1 * (1.0 + 1e-9) + 1e-6 {
            return Err(roi_refused(
                "the ROI reaches so far from the nadir point that no pitch within the limits covers its next ring (too close to the horizon)",
            ));
        }
        // The outer radius covering the most radius per stare.
        // Coarse steps over (r1, top], then finer ones about the best.
        let mut choice = (f64::INFINITY, top, 0.0, 0.0);
        let try_r2 = |r2: f64, choice: &mut (f64, f64, f64, f64)| {
            let (theta, w) = best_pitch(scene, lo, hi, r1, r2);
            if w > 0.0 {
                let score = local.estimate(r1, r2, w).max(1) as f64 / (r2.min(far) - r1).max(1e-9);
                if score < choice.0 || (score == choice.0 && r2 > choice.1) {
                    *choice = (score, r2, theta, w);
                }
            }
        };
        let coarse = (top - r1) / CANDIDATES as f64;
        for k in 1..=CANDIDATES {
            try_r2(r1 + coarse * k as f64, &mut choice);
        }
        let centre = choice.1;
        for k in 1..=FINE_CANDIDATES {
            let off = coarse * k as f64 / (FINE_CANDIDATES + 1) as f64;
            for r2 in [centre - off, centre + off] {
                if r2 > r1 && r2 <= top {
                    try_r2(r2, &mut choice);
                }
            }
        }
        let (_, r2, theta, w) = choice;
        if w <= 0.0 {
            return Err(roi_refused("no pitch within the limits covers the ROI's ring (too close to the horizon)"));
        }
        let ranges = local.yaw_ranges(r1, r2);
        if w >= PI && !ranges.is_empty() {
            // The whole ring in one stare, at any yaw.
            cells.push(Cell { orientation: Orientation { pitch: theta, roll: 0f64.clamp(g.yaw[0], g.yaw[1]) }, zone });
        } else {
            for (start, len) in ranges {
                let n = stares_for(len, w);
                if cells.len() + n > opts.max_cells {
                    return Err(PlanError::TooManyCells { limit: opts.max_cells });
                }
                let (start, len) = if len >= TAU { (-PI, TAU) } else { (start - MARGIN, len + 2.0 * MARGIN) };
                let yaw0 = yaw_in_limits(g, start, len)?;
                for k in 0..n {
                    let yaw = yaw0 + len * (2 * k + 1) as f64 / (2 * n) as f64;
                    cells.push(Cell {
                        orientation: Orientation { pitch: theta, roll: if g.yaw_continuous() { wrap(yaw) } else { yaw } },
                        zone,
                    });
                }
            }
        }
        if cells.len() > opts.max_cells {
            return Err(PlanError::TooManyCells { limit: opts.max_cells });
        }
        zone += 1;
        r1 = r2;
    }
    Ok(Coverage { cells, zones: zone })
}

/// The start of the yaw range `(start, len)` as the gimbal's yaw limits
/// hold it (any turn of it, when they are continuous).
fn yaw_in_limits(g: &crate::geometry::GimbalLimits, start: f64, len: f64) -> Result<f64, PlanError> {
    if g.yaw_continuous() {
        return Ok(start);
    }
    for k in [0.0, 1.0, -1.0, 2.0, -2.0] {
        let s = start + k * TAU;
        if s >= g.yaw[0] && s + len <= g.yaw[1] {
            return Ok(s);
        }
    }
    Err(Invalid::new(Field::ROI, Reason::BeyondReach { axis: Axis::Yaw, need: [start, start + len], limits: g.yaw }).into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Camera, GimbalLimits, Platform, RoiShape};

    fn scene() -> Scene {
        let roi = RoiShape::Circle { center: [0.0, 3000.0], radius: 500.0 };
        let pf = Platform { heading: 0.0, ..Platform::table1() };
        crate::planner::validate::scene_for(GimbalKind::YawPitch, Camera::table1(), pf, GimbalLimits::default(), None, &roi).unwrap()
    }

    #[test]
    fn the_sector_lies_inside_the_footprint() {
        // Sample the sector |α| ≤ w of each ring and test every point
        // against the footprint's corners (point in convex quadrilateral).
        let s = scene();
        let mut tried = 0;
        for (r1, r2) in [(0.0, 300.0), (200.0, 600.0), (1700.0, 2300.0), (3000.0, 3600.0), (5000.0, 6000.0)] {
            let (theta, w) = best_pitch(&s, -FRAC_PI_2, 0.0, r1, r2);
            assert!(w > 0.0, "ring {r1}..{r2}");
            let r = GimbalKind::YawPitch.rotation(Orientation { pitch: theta, roll: 0.0 });
            let q: Vec<[f64; 2]> =
                s.camera().sensor_corners().iter().map(|c| r * c).map(|d| [5000.0 * d.x / d.z, 5000.0 * d.y / d.z]).collect();
            let side = |a: [f64; 2], b: [f64; 2], p: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
            for i in 0..=40 {
                for j in 0..=40 {
                    let rho = r1 + (r2 - r1) * f64::from(i) / 40.0;
                    let a = -w + 2.0 * w * f64::from(j) / 40.0;
                    let p = [rho * a.cos(), rho * a.sin()];
                    let signs: Vec<f64> = (0..4).map(|k| side(q[k], q[(k + 1) % 4], p)).collect();
                    let inside = signs.iter().all(|&v| v >= -1e-6) || signs.iter().all(|&v| v <= 1e-6);
                    assert!(inside, "ring {r1}..{r2}, θ {theta}, w {w}: {p:?} outside {q:?}");
                    tried += 1;
                }
            }
            // Wider is not inside: the sector is the widest (within the sampling).
            let p = [r2 * (w + 0.01).cos(), r2 * (w + 0.01).sin()];
            let q1 = [r1 * (w + 0.01).cos(), r1 * (w + 0.01).sin()];
            let out = |p: [f64; 2]| {
                let signs: Vec<f64> = (0..4).map(|k| side(q[k], q[(k + 1) % 4], p)).collect();
                !(signs.iter().all(|&v| v >= 0.0) || signs.iter().all(|&v| v <= 0.0))
            };
            assert!(w >= PI - 1e-9 || out(p) || out(q1), "ring {r1}..{r2}: w {w} could be wider");
        }
        assert!(tried > 8000);
    }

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
