//! The paper's inscribed band for a ring: the widest sector of the ring
//! inside a pan–tilt footprint, and the pitch that makes it widest.

use super::polar::turn;
use crate::coverage::{MARGIN, Scene};
use crate::geometry::{GimbalKind, HORIZON_TOLERANCE, Orientation};
use std::f64::consts::{FRAC_PI_2, PI};

/// Pitches sampled before the golden-section refinement.
const PITCH_SAMPLES: usize = 6;
/// Golden-section steps after the samples (the bracket shrinks 0.618× each).
const GOLDEN_STEPS: usize = 14;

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
pub(super) fn ring_reach(scene: &Scene, hi: f64, r1: f64) -> f64 {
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
pub(super) fn best_pitch(scene: &Scene, lo: f64, hi: f64, r1: f64, r2: f64) -> (f64, f64) {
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
}
