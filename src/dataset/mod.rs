//! Random ROIs drawn as in the paper's Sec. 5.1 (Table 1 parameters).
//!
//! Circles: radius `~ U[b·h/f · max(n_x, n_y), r_M]`, centre in polar
//! coordinates `~ U[0, r_M − r] × U[0, 2π)` around the nadir point. Convex
//! polygons: the convex hull of 3–12 points drawn uniformly (by area) in a
//! disk drawn like a circle ROI, so that polygons come in the same spread of
//! sizes and places as circles, all inside `S_M`.

use crate::geometry::{Camera, Platform, RoiShape, resolution_radius};
use geo::{ConvexHull, MultiPoint, Point};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Seeded generator of Sec. 5.1 ROIs around a platform's nadir point.
#[derive(Debug, Clone)]
pub struct RoiSampler {
    rng: ChaCha8Rng,
    center: [f64; 2],
    r_min: f64,
    r_max: f64,
}

impl RoiSampler {
    /// Sampler for the Table 1 camera and platform with a 2 m threshold.
    pub fn table1(seed: u64) -> Self {
        Self::new(seed, &Camera::table1(), &Platform::table1(), 2.0)
    }

    /// Sampler for any camera, platform and resolution threshold (metres).
    ///
    /// # Panics
    /// If the threshold admits no disk at all (see [`resolution_radius`]).
    pub fn new(seed: u64, camera: &Camera, platform: &Platform, threshold: f64) -> Self {
        let r_max = resolution_radius(camera, platform.altitude, threshold).expect("threshold admits a resolution disk");
        let r_min = camera.pixel_size * platform.altitude / camera.focal_length * f64::from(camera.pixels_x.max(camera.pixels_y));
        RoiSampler { rng: ChaCha8Rng::seed_from_u64(seed), center: platform.position, r_min: r_min.min(r_max), r_max }
    }

    /// Radius of the resolution disk `S_M`.
    pub fn disk_radius(&self) -> f64 {
        self.r_max
    }

    fn disk(&mut self) -> ([f64; 2], f64) {
        let r = self.rng.random_range(self.r_min..=self.r_max);
        let rho = self.rng.random_range(0.0..=(self.r_max - r));
        let alpha = self.rng.random_range(0.0..std::f64::consts::TAU);
        ([self.center[0] + rho * alpha.cos(), self.center[1] + rho * alpha.sin()], r)
    }

    /// A random circle ROI.
    pub fn circle(&mut self) -> RoiShape {
        let (center, radius) = self.disk();
        RoiShape::Circle { center, radius }
    }

    /// A random convex polygon ROI.
    pub fn polygon(&mut self) -> RoiShape {
        loop {
            let (c, r) = self.disk();
            let k = self.rng.random_range(3..=12);
            let pts: Vec<Point<f64>> = (0..k)
                .map(|_| {
                    let rho = r * self.rng.random::<f64>().sqrt();
                    let a = self.rng.random_range(0.0..std::f64::consts::TAU);
                    Point::new(c[0] + rho * a.cos(), c[1] + rho * a.sin())
                })
                .collect();
            let hull = MultiPoint(pts).convex_hull();
            let ring = &hull.exterior().0;
            if ring.len() >= 4 {
                let vertices: Vec<[f64; 2]> = ring[..ring.len() - 1].iter().map(|c| [c.x, c.y]).collect();
                let shape = RoiShape::Polygon { vertices };
                if crate::geometry::validate_roi(&shape).is_ok() {
                    return shape;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_inside_the_disk() {
        let mut a = RoiSampler::table1(7);
        let mut b = RoiSampler::table1(7);
        for _ in 0..200 {
            let (ca, cb) = (a.circle(), b.circle());
            assert_eq!(ca, cb);
            let (pa, pb) = (a.polygon(), b.polygon());
            assert_eq!(pa, pb);
            let roi = crate::geometry::validate_roi(&pa).unwrap();
            assert!(roi.max_distance_from([0.0, 0.0]) <= a.disk_radius() + 1e-6);
            let roi = crate::geometry::validate_roi(&ca).unwrap();
            assert!(roi.max_distance_from([0.0, 0.0]) <= a.disk_radius() + 1e-6);
        }
    }
}
