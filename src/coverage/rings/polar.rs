//! The ROI as the rings see it: in the body-aligned ground frame around
//! the nadir point, and its exact yaw ranges within a ring.

use super::raster::Raster;
use crate::coverage::Scene;
use crate::geometry::{RING_CIRCLE_SEGMENTS, Roi, circumscribed, roi_polygon};
use std::f64::consts::{PI, TAU};

/// The ROI in the body-aligned ground frame around the nadir point.
pub(super) struct Local {
    /// Every ring of the ROI (outer rings and holes) as edges `(a, b)`.
    edges: Vec<([f64; 2], [f64; 2])>,
    /// Each edge's ends' angles about the nadir point (`atan2`): the
    /// raster and the yaw ranges of pieces ending at a vertex share them.
    angles: Vec<[f64; 2]>,
    /// Each edge's nearest and farthest distance from the nadir point:
    /// a ring meets only the edges whose span overlaps it.
    spans: Vec<[f64; 2]>,
    /// The polar raster that steers the ring widths.
    pub(super) raster: Raster,
}

impl Local {
    pub(super) fn new(scene: &Scene) -> Local {
        let local = scene.platform().local_frame();
        let mut edges = Vec::new();
        let mut angles = Vec::new();
        // Each vertex moved to the local frame and its angle taken once;
        // consecutive ones make the edges.
        let mut add_ring = |points: &mut dyn Iterator<Item = [f64; 2]>| {
            let Some(first) = points.next().map(local) else { return };
            let (mut prev, mut prev_angle) = (first, first[1].atan2(first[0]));
            for p in points {
                let q = local(p);
                let angle = q[1].atan2(q[0]);
                edges.push((prev, q));
                angles.push([prev_angle, angle]);
                (prev, prev_angle) = (q, angle);
            }
        };
        match scene.roi() {
            Roi::Circle { center, radius } => {
                let v = circumscribed(*center, *radius, RING_CIRCLE_SEGMENTS);
                add_ring(&mut v.iter().copied().chain(std::iter::once(v[0])));
            }
            roi => {
                for p in &roi_polygon(roi).0 {
                    for l in std::iter::once(p.exterior()).chain(p.interiors()) {
                        add_ring(&mut l.coords().map(|c| [c.x, c.y]));
                    }
                }
            }
        }
        let raster = Raster::new(&edges, &angles);
        let spans = edges.iter().map(|&(a, b)| [segment_distance(a, b), norm(a).max(norm(b))]).collect();
        Local { edges, angles, spans, raster }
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
        let near = self.spans.iter().map(|s| s[0]).fold(f64::INFINITY, f64::min);
        let far = self.spans.iter().map(|s| s[1]).fold(0.0, f64::max);
        (if self.contains([0.0, 0.0]) { 0.0 } else { near }, far)
    }

    /// The ROI's yaw ranges within the ring `[r1, r2]`, exactly: the angles
    /// swept by the boundary of the ROI's part in the ring (the ROI's edges
    /// within the ring, the ring's circles within the ROI), which for a part
    /// away from the nadir point are the angles the part spans. `(start,
    /// length)` in radians, or one range of a full turn.
    pub(super) fn yaw_ranges(&self, r1: f64, r2: f64) -> Vec<(f64, f64)> {
        self.ring_ranges(r1, r2, &mut None)
    }

    /// [`Local::yaw_ranges`] of consecutive rings, which share a circle:
    /// `boundary` brings the one at `r1` from the ring below, when there
    /// is one, and takes the one at `r2` to the ring above.
    pub(super) fn ring_ranges(&self, r1: f64, r2: f64, boundary: &mut Option<Boundary>) -> Vec<(f64, f64)> {
        const FULL: (f64, f64) = (-PI, TAU);
        if r1 <= 0.0 && self.contains([0.0, 0.0]) {
            return vec![FULL];
        }
        // Widened a little either way: the ranges may only grow. The
        // circle between two rings is the one just outside their common
        // radius, in both.
        let outside = |r: f64| r * (1.0 + 1e-12);
        let below = boundary.take().filter(|b| b.r == r1);
        let (lo, hi) = (if below.is_some() { outside(r1) } else { r1 * (1.0 - 1e-12) }, outside(r2));
        let mut sweeps = Vec::new();
        for ((&(a, b), span), ends) in self.edges.iter().zip(&self.spans).zip(&self.angles) {
            if span[1] < lo || span[0] > hi {
                continue;
            }
            for (t0, t1) in within_ring(a, b, lo, hi) {
                let (p, q) = (lerp(a, b, t0), lerp(a, b, t1));
                if segment_distance(p, q) <= 0.0 {
                    // Through the nadir point: every yaw is near.
                    return vec![FULL];
                }
                // A piece ending at a vertex has that vertex's angle.
                let angle = |t: f64, p: [f64; 2]| match t {
                    0.0 => ends[0],
                    1.0 => ends[1],
                    _ => p[1].atan2(p[0]),
                };
                let a0 = angle(t0, p);
                let d = wrap(angle(t1, q) - a0);
                sweeps.push(if d >= 0.0 { (a0, d) } else { (a0 + d, -d) });
            }
        }
        let inner = match below {
            Some(b) => b.circle,
            None => self.circle(lo),
        };
        let outer = self.circle(hi);
        for circle in [&inner, &outer] {
            match circle {
                Circle::All => return vec![FULL],
                Circle::Arcs(arcs) => sweeps.extend_from_slice(arcs),
            }
        }
        *boundary = Some(Boundary { r: r2, circle: outer });
        join_arcs(sweeps)
    }

    /// What of the circle of radius `r` about the nadir point lies inside
    /// the ROI: the arcs between its crossings with the ROI's edges that
    /// do, each found by a point-in-ROI test, or by alternation from the
    /// first when every crossing is a clean one.
    fn circle(&self, r: f64) -> Circle {
        if r <= 0.0 {
            return Circle::Arcs(Vec::new());
        }
        let mut cuts: Vec<f64> = Vec::new();
        // A crossing at or near a vertex, or a tangent, may be counted
        // twice or not at all: then every arc is tested.
        let mut clean = true;
        for (&(a, b), span) in self.edges.iter().zip(&self.spans) {
            if span[1] < r || span[0] > r {
                continue;
            }
            let roots = circle_roots(a, b, r);
            let tangent = (roots[1] - roots[0]).abs() <= 1e-9;
            clean &= !tangent && roots.iter().all(|t| t.is_nan() || (t.abs() > 1e-9 && (t - 1.0).abs() > 1e-9));
            for t in roots.into_iter().filter(|t| (0.0..=1.0).contains(t)) {
                let p = lerp(a, b, t);
                cuts.push(p[1].atan2(p[0]));
            }
        }
        if cuts.is_empty() {
            return if self.contains([r, 0.0]) { Circle::All } else { Circle::Arcs(Vec::new()) };
        }
        cuts.sort_by(f64::total_cmp);
        clean &= cuts.len().is_multiple_of(2) && cuts.windows(2).all(|w| w[1] - w[0] > 1e-9);
        let inside = |c: f64, next: f64| {
            let mid = 0.5 * (c + next);
            self.contains([r * mid.cos(), r * mid.sin()])
        };
        let first = clean.then(|| inside(cuts[0], cuts[1]));
        let mut arcs = Vec::new();
        for (k, &c) in cuts.iter().enumerate() {
            let next = if k + 1 < cuts.len() { cuts[k + 1] } else { cuts[0] + TAU };
            let within = match first {
                Some(first) => (k % 2 == 0) == first,
                None => next > c && inside(c, next),
            };
            if within && next > c {
                arcs.push((c, next - c));
            }
        }
        Circle::Arcs(arcs)
    }
}

/// What of a circle about the nadir point lies inside the ROI.
pub(super) enum Circle {
    /// All of it.
    All,
    /// These arcs `(start, length)`.
    Arcs(Vec<(f64, f64)>),
}

/// The circle between two consecutive rings: the rings' common radius
/// `r`, and what of the circle just outside it lies inside the ROI.
pub(super) struct Boundary {
    r: f64,
    circle: Circle,
}

/// `a + t (b − a)`.
fn lerp(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// The roots of `|a + t (b − a)|² = r²`, smaller first (NaN for none).
fn circle_roots(a: [f64; 2], b: [f64; 2], r: f64) -> [f64; 2] {
    let e = [b[0] - a[0], b[1] - a[1]];
    let (qa, qb, qc) = (e[0] * e[0] + e[1] * e[1], 2.0 * (a[0] * e[0] + a[1] * e[1]), a[0] * a[0] + a[1] * a[1] - r * r);
    let disc = qb * qb - 4.0 * qa * qc;
    if qa <= 0.0 || disc < 0.0 {
        [f64::NAN; 2]
    } else {
        let s = disc.sqrt();
        [(-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa)]
    }
}

/// The parameter intervals of the segment `ab` within `lo ≤ |p| ≤ hi`.
fn within_ring(a: [f64; 2], b: [f64; 2], lo: f64, hi: f64) -> impl Iterator<Item = (f64, f64)> {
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
    let none = (1.0, 0.0);
    let parts = match below(hi).map(|(o0, o1)| (o0.max(0.0), o1.min(1.0))) {
        Some((o0, o1)) if o0 <= o1 => match below(lo).filter(|_| lo > 0.0) {
            Some((i0, i1)) if i1 > o0 && i0 < o1 => [(o0, i0.min(o1)), (i1.max(o0), o1)],
            _ => [(o0, o1), none],
        },
        _ => [none, none],
    };
    parts.into_iter().filter(|(x, y)| y >= x)
}

/// `a` wrapped to `(-π, π]`.
pub(super) fn wrap(a: f64) -> f64 {
    // Differences of two angles (most calls) need one turn at most.
    if a > -PI && a <= PI {
        return a;
    }
    if a > PI && a <= 3.0 * PI {
        return a - TAU;
    }
    if a > -3.0 * PI && a <= -PI {
        return a + TAU;
    }
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI { w + TAU } else { w }
}

/// Distance from the origin to the segment `ab`.
fn segment_distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 { (-(a[0] * dx + a[1] * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    norm([a[0] + t * dx, a[1] + t * dy])
}

/// `|p|` (no overflow to guard against at ground distances, unlike `hypot`'s).
fn norm(p: [f64; 2]) -> f64 {
    (p[0] * p[0] + p[1] * p[1]).sqrt()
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

    #[test]
    fn a_circle_inside_the_roi_is_what_a_fine_walk_along_it_finds() {
        // A concave polygon with a hole, on circles through its vertices
        // too (crossings at a vertex), against points 0.001° apart.
        use crate::geometry::{Camera, GimbalKind, GimbalLimits, Platform, RoiShape};
        let square = |c: [f64; 2], h: f64| vec![[c[0] - h, c[1] - h], [c[0] + h, c[1] - h], [c[0] + h, c[1] + h], [c[0] - h, c[1] + h]];
        let roi = RoiShape::Polygon {
            vertices: vec![[-1500.0, 1000.0], [1500.0, 1000.0], [1500.0, 4000.0], [0.0, 2500.0], [-1500.0, 4000.0]],
            holes: vec![square([-600.0, 2000.0], 300.0)],
        };
        let pf = Platform { heading: 0.0, ..Platform::table1() };
        let scene =
            crate::planner::validate::scene_for(GimbalKind::YawPitch, Camera::table1(), pf, GimbalLimits::default(), None, &roi).unwrap();
        let local = Local::new(&scene);
        let mut radii: Vec<f64> = (0..40).map(|k| 900.0 + 100.0 * f64::from(k)).collect();
        radii.extend(local.edges.iter().map(|e| norm(e.0)));
        let mut arcs_seen = 0;
        for r in radii {
            let Circle::Arcs(arcs) = local.circle(r) else { panic!("the nadir point is outside, so no circle is") };
            arcs_seen += arcs.len();
            for k in 0..360_000 {
                let a = -PI + TAU * f64::from(k) / 360_000.0;
                let on = arcs.iter().any(|&(s, l)| (a - s).rem_euclid(TAU) <= l);
                // Points on the ROI's boundary (a cut, a tangent) may go
                // either way.
                let p = [r * a.cos(), r * a.sin()];
                let off = |q: [f64; 2]| [q[0] - p[0], q[1] - p[1]];
                if local.edges.iter().all(|&(e0, e1)| segment_distance(off(e0), off(e1)) > 1e-3) {
                    assert_eq!(on, local.contains(p), "r {r}, angle {a}: {arcs:?}");
                }
            }
        }
        assert!(arcs_seen > 40, "{arcs_seen} arcs");
    }
}
