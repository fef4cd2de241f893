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
//! the ring, by exact clipping; the stares of a ring step by at most `2w`
//! across it. The meridional caliper chooses each ring's outer radius and
//! pitch to cover the most radius per stare, estimated on a polar raster of
//! the ROI: the estimate only steers, the cover is exact either way.

use super::{Cell, Coverage, MARGIN, PlanError, PlanOptions, Scene, roi_refused};
use crate::budget::Budget;
use crate::field::{Axis, Field, Invalid, Reason};
use crate::geometry::{CIRCLE_SEGMENTS, GimbalKind, HORIZON_TOLERANCE, Orientation, circumscribed, roi_polygon};
use geo::{BooleanOps, Contains, LineString, MultiPolygon, Polygon};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Rays of the polar raster that steers the ring widths.
const RAYS: usize = 720;
/// Outer radii tried for each ring.
const CANDIDATES: usize = 16;
/// Pitches sampled before the golden-section refinement.
const PITCH_SAMPLES: usize = 8;

/// The ROI in the body-aligned ground frame around the nadir point.
struct Local {
    /// Every ring of the ROI (outer rings and holes), closed or not.
    rings: Vec<Vec<[f64; 2]>>,
    /// The ROI as clipping takes it.
    polygon: MultiPolygon<f64>,
    /// Along each ray of the raster, the ROI's radial intervals.
    raster: Vec<Vec<[f64; 2]>>,
}

impl Local {
    fn new(scene: &Scene) -> Local {
        let pf = scene.platform();
        let world = roi_polygon(scene.roi());
        let map =
            |l: &LineString<f64>| LineString::from(l.0.iter().map(|c| pf.to_local([c.x, c.y])).map(|p| (p[0], p[1])).collect::<Vec<_>>());
        let polygon =
            MultiPolygon(world.0.iter().map(|p| Polygon::new(map(p.exterior()), p.interiors().iter().map(map).collect())).collect());
        let rings: Vec<Vec<[f64; 2]>> = polygon
            .0
            .iter()
            .flat_map(|p| std::iter::once(p.exterior()).chain(p.interiors()))
            .map(|l| l.0.iter().map(|c| [c.x, c.y]).collect())
            .collect();
        let raster = (0..RAYS).map(|k| ray_intervals(&rings, (k as f64 + 0.5) / RAYS as f64 * TAU - PI)).collect();
        Local { rings, polygon, raster }
    }

    /// Nearest and farthest ROI distance from the nadir point.
    fn radii(&self) -> (f64, f64) {
        let inside = self.polygon.contains(&geo::Point::new(0.0, 0.0));
        let mut near = f64::INFINITY;
        let mut far: f64 = 0.0;
        for r in &self.rings {
            for (a, b) in r.iter().zip(r.iter().cycle().skip(1)) {
                near = near.min(segment_distance(*a, *b));
                far = far.max(a[0].hypot(a[1]));
            }
        }
        (if inside { 0.0 } else { near }, far)
    }

    /// Stares a ring of half-width `w` would need, by the raster.
    fn estimate(&self, r1: f64, r2: f64, w: f64) -> usize {
        let occupied: Vec<bool> = self.raster.iter().map(|iv| iv.iter().any(|i| i[0] <= r2 && i[1] >= r1)).collect();
        let arcs = runs(&occupied);
        arcs.iter().map(|&(_, len)| stares_for(len, w)).sum()
    }

    /// The ROI's yaw ranges within the ring `[r1, r2]`, exactly: the ROI
    /// clipped to a polygon holding the ring, every edge's sweep joined.
    /// `(start, length)` in radians, or one range of a full turn.
    fn yaw_ranges(&self, r1: f64, r2: f64) -> Vec<(f64, f64)> {
        let outer = circumscribed([0.0, 0.0], r2, CIRCLE_SEGMENTS);
        let ring = |pts: Vec<[f64; 2]>| LineString::from(pts.into_iter().map(|p| (p[0], p[1])).collect::<Vec<_>>());
        let holes = if r1 > 0.0 {
            // Inscribed: its vertices on the inner circle, so it lies inside it.
            let n = CIRCLE_SEGMENTS;
            vec![ring((0..n).map(|k| (k as f64 / n as f64) * TAU).map(|a| [r1 * a.cos(), r1 * a.sin()]).collect())]
        } else {
            vec![]
        };
        let annulus = MultiPolygon(vec![Polygon::new(ring(outer), holes)]);
        let piece = self.polygon.intersection(&annulus);
        if piece.contains(&geo::Point::new(0.0, 0.0)) {
            return vec![(-PI, TAU)];
        }
        let mut sweeps = Vec::new();
        for p in &piece.0 {
            for l in std::iter::once(p.exterior()).chain(p.interiors()) {
                for s in l.lines() {
                    let (a, b) = ([s.start.x, s.start.y], [s.end.x, s.end.y]);
                    if segment_distance(a, b) <= 0.0 {
                        // Through the nadir point: every yaw is near.
                        return vec![(-PI, TAU)];
                    }
                    let (a0, a1) = (a[1].atan2(a[0]), b[1].atan2(b[0]));
                    let d = wrap(a1 - a0);
                    sweeps.push(if d >= 0.0 { (a0, d) } else { (a0 + d, -d) });
                }
            }
        }
        join_arcs(sweeps)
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

/// Along the ray at angle `alpha`, the radial intervals inside the rings
/// (even–odd).
fn ray_intervals(rings: &[Vec<[f64; 2]>], alpha: f64) -> Vec<[f64; 2]> {
    let (s, c) = alpha.sin_cos();
    let mut hits = Vec::new();
    for r in rings {
        for (a, b) in r.iter().zip(r.iter().cycle().skip(1)) {
            // Solve t u = a + k (b − a), t ≥ 0, 0 ≤ k < 1.
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let den = c * ey - s * ex;
            if den.abs() < 1e-300 {
                continue;
            }
            let t = (a[0] * ey - a[1] * ex) / den;
            let k = (a[0] * s - a[1] * c) / den;
            if t >= 0.0 && (0.0..1.0).contains(&k) {
                hits.push(t);
            }
        }
    }
    hits.sort_by(f64::total_cmp);
    let mut out = Vec::new();
    let mut it = hits.iter().copied();
    if hits.len() % 2 == 1 {
        out.push([0.0, it.next().unwrap_or(0.0)]);
    }
    while let (Some(a), Some(b)) = (it.next(), it.next()) {
        out.push([a, b]);
    }
    out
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

/// The footprint at pitch `theta` and yaw 0 in the body-aligned ground
/// frame, counter-clockwise, as half-planes `n · p ≤ c`; `None` when a
/// corner does not meet the ground.
fn footprint(scene: &Scene, theta: f64) -> Option<[([f64; 2], f64); 4]> {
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
    let mut out = [([0.0; 2], 0.0); 4];
    for k in 0..4 {
        let (a, b) = (q[k], q[(k + 1) % 4]);
        let n = [b[1] - a[1], a[0] - b[0]];
        out[k] = (n, n[0] * a[0] + n[1] * a[1]);
    }
    Some(out)
}

/// How far the circle of radius `r` stays inside the half-planes from
/// yaw 0 either way: `π` for all of it, `None` when `(r, 0)` is outside.
fn arc_inside(planes: &[([f64; 2], f64); 4], r: f64) -> Option<f64> {
    let mut w = PI;
    for &(n, c) in planes {
        if n[0] * r > c {
            return None;
        }
        let a = r * n[0].hypot(n[1]);
        if a <= c {
            continue;
        }
        let phi = n[1].atan2(n[0]);
        let beta = (c / a).clamp(-1.0, 1.0).acos();
        // The circle leaves the half-plane on (φ − β, φ + β).
        w = w.min((phi - beta).rem_euclid(TAU)).min((-(phi + beta)).rem_euclid(TAU));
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
    for _ in 0..30 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if f(x1) >= f(x2) {
            b = x2;
        } else {
            a = x1;
        }
    }
    let t = (a + b) / 2.0;
    let w = f(t);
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
        let mut choice = (f64::INFINITY, top, 0.0, 0.0);
        for k in 1..=CANDIDATES {
            let r2 = r1 + (top - r1) * k as f64 / CANDIDATES as f64;
            let (theta, w) = best_pitch(scene, lo, hi, r1, r2);
            if w <= 0.0 {
                continue;
            }
            let score = local.estimate(r1, r2, w).max(1) as f64 / (r2.min(far) - r1).max(1e-9);
            if score <= choice.0 {
                choice = (score, r2, theta, w);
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
