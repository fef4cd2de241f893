//! Proven lower bounds on the cell count of any complete plan: the ROI's
//! solid angle over the sensor's, and a packing of boundary points no
//! stare can see two of.

use super::dist_between;
use crate::coverage::Scene;
use crate::geometry::{Roi, RoiClipper, bbox};

/// Triangles at most this many times smaller than the ROI's extent in the
/// solid-angle integral of [`cell_count_lower_bound`].
const BOUND_SUBDIVISION: f64 = 32.0;

/// Most triangles the solid-angle integral splits the ROI into.
const BOUND_TRIANGLES: usize = 1 << 18;

/// A proven lower bound on the number of stares of any plan that covers
/// the ROI of `scene` completely: the larger of `solid_angle_bound` and
/// `packing_bound`. `None` when the ROI is too large to integrate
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
    let (lo, hi) = bbox(triangles.iter().flat_map(|(t, _)| t));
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
