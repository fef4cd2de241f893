//! The paper's inscribed band for a ring: the widest sector of the ring
//! inside a pan–tilt footprint, and the pitch that makes it widest.

use crate::coverage::{MARGIN, Scene};
use crate::geometry::HORIZON_TOLERANCE;
use smallvec::SmallVec;
use std::f64::consts::FRAC_PI_2;

/// Pitches sampled per inner radius to score its outer-radius candidates.
const RING_SAMPLES: usize = 12;
/// Fewer samples than this in a candidate's window and its start is
/// evaluated too.
const MIN_INSIDE: usize = 2;
/// Golden-section steps about the best sample (the bracket, two sample
/// spacings at first, shrinks 0.618× each).
const GOLDEN_STEPS: usize = 5;

/// The footprint at yaw 0, which is symmetric about the ray of yaw 0 (the
/// width axis is horizontal, so the near and far image edges meet the
/// ground on lines across the ray): its near and far edges `x = near`,
/// `x = far` in the body-aligned ground frame, and its upper side edge as
/// the half-plane `n · p ≤ c` with `n` a unit normal pointing away from
/// the ray.
#[derive(Debug, Clone, Copy)]
struct Trapezoid {
    near: f64,
    far: f64,
    n: [f64; 2],
    c: f64,
}

/// What the sector search needs of a scene, once per plan: the altitude,
/// the sensor's half sides and focal length, the half field of view along
/// the pitch, and the pitch limits.
#[derive(Debug, Clone, Copy)]
pub(super) struct Optics {
    h: f64,
    half_height: f64,
    half_width: f64,
    f: f64,
    /// `δ = atan(l_y / 2f)`.
    delta: f64,
    lo: f64,
    hi: f64,
}

impl Optics {
    /// `scene`'s optics with the pitch limits `[lo, hi]`.
    pub(super) fn new(scene: &Scene, lo: f64, hi: f64) -> Optics {
        let cam = scene.camera();
        let (half_height, half_width) = (cam.height() / 2.0, cam.width() / 2.0);
        let delta = (cam.height() / (2.0 * cam.focal_length)).atan();
        Optics { h: scene.platform().altitude, half_height, half_width, f: cam.focal_length, delta, lo, hi }
    }

    /// The elevation of the ground point `r` out (−π/2 at nadir).
    fn elevation(&self, r: f64) -> f64 {
        if r <= 0.0 { -FRAC_PI_2 } else { -(self.h / r).atan() }
    }

    /// The footprint at pitch `theta` and yaw 0; `None` when a corner does
    /// not meet the ground. At yaw 0 the camera's axes are `c_z = (cos θ,
    /// 0, −sin θ)`, `c_x = (0, 1, 0)` and `c_y = c_x × c_z = (−sin θ, 0,
    /// −cos θ)` ([`GimbalKind::rotation`](crate::geometry::GimbalKind::rotation)), so a corner `(a, b, f)` of the
    /// sensor has the ray `(f cos θ − a sin θ, b, −(a cos θ + f sin θ))`.
    fn footprint(&self, theta: f64) -> Option<Trapezoid> {
        let (st, ct) = theta.sin_cos();
        // The corners right of the ray (the width axis is the body's right
        // at yaw 0), nearer first; the other two mirror them.
        let mut q = [[0.0; 2]; 2];
        for (slot, a) in q.iter_mut().zip([self.half_height, -self.half_height]) {
            let d = [self.f * ct - a * st, self.half_width, -(a * ct + self.f * st)];
            let norm2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if d[2] <= 0.0 || d[2] * d[2] <= HORIZON_TOLERANCE * HORIZON_TOLERANCE * norm2 {
                return None;
            }
            *slot = [self.h * d[0] / d[2], self.h * d[1] / d[2]];
        }
        let (a, b) = if q[0][0] <= q[1][0] { (q[0], q[1]) } else { (q[1], q[0]) };
        let n = [a[1] - b[1], b[0] - a[0]];
        let norm = (n[0] * n[0] + n[1] * n[1]).sqrt();
        if norm <= 0.0 {
            return None;
        }
        let n = [n[0] / norm, n[1] / norm];
        Some(Trapezoid { near: a[0], far: b[0], n, c: n[0] * a[0] + n[1] * a[1] })
    }

    /// The pitches whose footprint spans the ring from the inner radius of
    /// elevation `e1` to `r2` along its own yaw: the near edge (elevation
    /// `θ − δ`) at most `r1` out, the far edge (`θ + δ`) at least `r2`,
    /// within the limits.
    fn window(&self, e1: f64, r2: f64) -> Option<(f64, f64)> {
        let a = (self.elevation(r2) - self.delta).max(self.lo);
        let b = (e1 + self.delta).min(self.hi);
        (a < b).then_some((a, b))
    }

    /// The farthest outer radius a ring from `r1` can reach: where the
    /// pitch window closes (the pitch limit and the horizon bound it too).
    pub(super) fn reach(&self, r1: f64) -> f64 {
        let inner = if r1 <= 0.0 { FRAC_PI_2 } else { (self.h / r1).atan() };
        // The far edge's depression: at least the window's, at most the limit's.
        let depression = (inner - 2.0 * self.delta).max(-(self.hi + self.delta));
        if depression <= 0.0 { f64::INFINITY } else { self.h / depression.tan() }
    }
}

impl Trapezoid {
    /// The cosine of how far the circle of radius `r` stays inside from
    /// yaw 0 either way (−1 for all of it), `None` when `(r, 0)` is
    /// outside. By the symmetry the upper half decides, and the arc from
    /// `(r, 0)` leaves first through the near edge or the upper side: the
    /// far edge holds all of it once it holds `(r, 0)`, and the lower
    /// side meets the upper half only beyond the near or the far edge.
    fn arc_cos(&self, r: f64) -> Option<f64> {
        if r > self.far || r < self.near || self.n[0] * r > self.c {
            return None;
        }
        if r <= 0.0 {
            return Some(-1.0);
        }
        // Near edge: r cos α ≥ near.
        let near = (self.near / r).max(-1.0);
        // Side: r cos(α − φ) ≤ c leaves at α = φ − acos(c / r), with
        // (cos φ, sin φ) = n and φ − acos(c / r) in [0, π] since (r, 0) is in.
        let u = self.c / r;
        let side = if u >= 1.0 { -1.0 } else { self.n[0] * u + self.n[1] * (1.0 - u * u).max(0.0).sqrt() };
        Some(near.max(side))
    }
}

/// The cosine of the half-width of the ring `[r1, r2]`'s widest sector
/// inside the footprint at pitch `theta`; above 1 when there is none.
/// Both bounding arcs inside the convex footprint put their hull, and so
/// the sector, inside it.
fn half_width_cos(o: &Optics, theta: f64, r1: f64, r2: f64) -> f64 {
    let Some(t) = o.footprint(theta) else { return 2.0 };
    match (t.arc_cos(r1), t.arc_cos(r2)) {
        (Some(a), Some(b)) => a.max(b),
        _ => 2.0,
    }
}

/// The half-width whose cosine is `k` (0 when there is none), less the
/// margin.
fn from_cos(k: f64) -> f64 {
    if k >= 1.0 { 0.0 } else { (k.max(-1.0).acos() - MARGIN).max(0.0) }
}

/// Footprints sampled once per inner radius `r1` over the pitches any
/// ring from it can use (the union of its candidates' pitch windows),
/// each with its arc cosine at `r1`: scoring an outer radius then costs
/// one new footprint, at its own window's start.
pub(super) struct Samples {
    r1: f64,
    /// The pitch between consecutive samples.
    spacing: f64,
    /// The elevation of `r1`.
    e1: f64,
    at: SmallVec<[(f64, Trapezoid, f64); RING_SAMPLES + 1]>,
}

impl Samples {
    pub(super) fn new(o: &Optics, r1: f64) -> Samples {
        let mut at = SmallVec::new();
        let e1 = o.elevation(r1);
        let mut spacing = 0.0;
        // The window of the narrowest ring from r1 holds every other's.
        if let Some((a, b)) = o.window(e1, r1) {
            spacing = (b - a) / RING_SAMPLES as f64;
            for k in 0..=RING_SAMPLES {
                let t = a + (b - a) * k as f64 / RING_SAMPLES as f64;
                if let Some(tr) = o.footprint(t)
                    && let Some(k1) = tr.arc_cos(r1)
                {
                    at.push((t, tr, k1));
                }
            }
        }
        Samples { r1, spacing, e1, at }
    }

    /// The best sampled pitch for the ring `[r1, r2]` and its half-width
    /// (0 when none serves).
    pub(super) fn best(&self, o: &Optics, r2: f64) -> (f64, f64) {
        let Some((a, b)) = o.window(self.e1, r2) else { return (o.lo, 0.0) };
        let mut best = (a, 2.0);
        let mut inside = 0;
        for &(t, tr, k1) in &self.at {
            if (a..=b).contains(&t) {
                inside += 1;
                // The wider of the two arcs bounds the sector: a sample
                // whose inner arc is already no better needs no outer one.
                if k1 < best.1
                    && let Some(k2) = tr.arc_cos(r2)
                    && k1.max(k2) < best.1
                {
                    best = (t, k1.max(k2));
                }
            }
        }
        // A narrow window (the outer radii near the reach) holds few
        // samples: its start, where the far edge meets r2, too.
        if inside < MIN_INSIDE {
            let k = half_width_cos(o, a, self.r1, r2);
            if k < best.1 {
                best = (a, k);
            }
        }
        (best.0, from_cos(best.1))
    }

    /// The pitch giving the ring `[r1, r2]` its widest sector, and that
    /// half-width: golden sections (on the half-width's cosine, which is
    /// smallest where it is widest) about the sampled pitch `around`,
    /// within a sample spacing either way, never narrower than at
    /// `around`.
    pub(super) fn refine(&self, o: &Optics, r2: f64, around: f64) -> (f64, f64) {
        let Some((lo, hi)) = o.window(self.e1, r2) else { return (o.lo, 0.0) };
        let f = |t: f64| half_width_cos(o, t, self.r1, r2);
        let (best, bk) = (around, f(around));
        if bk >= 1.0 {
            return (best, 0.0);
        }
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let (mut a, mut b) = ((best - self.spacing).max(lo), (best + self.spacing).min(hi));
        let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
        let (mut f1, mut f2) = (f(x1), f(x2));
        for _ in 0..GOLDEN_STEPS {
            if f1 <= f2 {
                (b, x2, f2) = (x2, x1, f1);
                x1 = b - g * (b - a);
                f1 = f(x1);
            } else {
                (a, x1, f1) = (x1, x2, f2);
                x2 = a + g * (b - a);
                f2 = f(x2);
            }
        }
        let (t, k) = if f1 <= f2 { (x1, f1) } else { (x2, f2) };
        if k < bk { (t, from_cos(k)) } else { (best, from_cos(bk)) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Camera, GimbalKind, GimbalLimits, Orientation, Platform, RoiShape};
    use std::f64::consts::PI;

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
            let o = Optics::new(&s, -FRAC_PI_2, 0.0);
            let samples = Samples::new(&o, r1);
            let (sampled, _) = samples.best(&o, r2);
            let (theta, w) = samples.refine(&o, r2, sampled);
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
