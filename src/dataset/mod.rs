//! Random ROIs drawn as in the paper's Sec. 5.1 (Table 1 parameters).
//!
//! Circles: radius `~ U[b·h/f · max(n_x, n_y), r_M]`, centre in polar
//! coordinates `~ U[0, r_M − r] × U[0, 2π)` around the nadir point. Convex
//! polygons: the convex hull of 3–12 points drawn uniformly (by area) in a
//! disk drawn like a circle ROI, so that polygons come in the same spread of
//! sizes and places as circles, all inside `S_M`.
//!
//! [`generate`] keeps the samples whose AHG plan has 6..=15 cells, sorted
//! into ten groups by that count (group 1 = 6 cells … group 10 = 15 cells),
//! by rejection: draws continue until every group of both types holds
//! `per_group` samples. Uniform radii make some counts rare (for circles
//! about 0.1 % of draws give 11 cells), so the generator draws until full
//! rather than rescaling sizes; every kept sample is still a Sec. 5.1 draw.

pub mod regions;

use crate::coverage::{Method, PlanOptions, Scene, plan};
use crate::geometry::{Camera, GimbalLimits, Platform, RoiShape, resolution_radius};
use geo::{ConvexHull, MultiPoint, Point};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

/// Seeded generator of Sec. 5.1 ROIs around a platform's nadir point.
#[derive(Debug)]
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
                let shape = RoiShape::Polygon { vertices, holes: vec![] };
                if crate::geometry::validate_roi(&shape).is_ok() {
                    return shape;
                }
            }
        }
    }
}

/// Smallest AHG cell count kept (group 1).
pub const MIN_CELLS: usize = 6;
/// Number of groups (counts `MIN_CELLS ..= MIN_CELLS + GROUPS - 1`).
pub const GROUPS: usize = 10;
/// Draws per ROI type after which [`generate`] gives up.
pub const MAX_DRAWS: usize = 5_000_000;

/// The two ROI types of the dataset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RoiKind {
    /// Disks.
    Circle,
    /// Convex polygons.
    Polygon,
}

impl RoiKind {
    /// Both kinds, circles first.
    pub const ALL: [RoiKind; 2] = [RoiKind::Circle, RoiKind::Polygon];

    /// Lower-case name (`circle`, `polygon`).
    pub fn name(self) -> &'static str {
        match self {
            RoiKind::Circle => "circle",
            RoiKind::Polygon => "polygon",
        }
    }
}

/// One dataset entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Position in the dataset, from 0.
    pub id: usize,
    /// ROI type.
    pub kind: RoiKind,
    /// Group 1..=10 (`ahg_cells − 5`).
    pub group: usize,
    /// Cells of the AHG plan.
    pub ahg_cells: usize,
    /// The ROI in world metres (platform of Table 1).
    pub roi: RoiShape,
}

/// The scene of a Table 1 sample: camera, platform, ±90° gimbal, 2 m threshold.
pub fn table1_scene(roi: &RoiShape) -> Result<Scene, crate::coverage::PlanError> {
    crate::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), roi)
}

/// Why a dataset could not be generated.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("after {draws} {kind} draws group {group} holds {have} of {want} samples")]
pub struct DatasetError {
    /// ROI type that did not fill.
    pub kind: &'static str,
    /// Draws made.
    pub draws: usize,
    /// First group short of samples.
    pub group: usize,
    /// Samples it holds.
    pub have: usize,
    /// Samples asked for.
    pub want: usize,
}

/// The Sec. 5.1 dataset: `per_group` samples in each of the ten groups,
/// circles then polygons, each group in draw order. The same seed gives the
/// same dataset; circles and polygons draw from separate streams.
pub fn generate(seed: u64, per_group: usize) -> Result<Vec<Sample>, DatasetError> {
    let mut out = Vec::with_capacity(2 * GROUPS * per_group);
    let opts = PlanOptions::default();
    for kind in RoiKind::ALL {
        let stream = match kind {
            RoiKind::Circle => 0,
            RoiKind::Polygon => 1,
        };
        let mut sampler = RoiSampler::table1(seed.wrapping_mul(2).wrapping_add(stream));
        let mut groups: Vec<Vec<(usize, RoiShape)>> = vec![Vec::new(); GROUPS];
        let mut draws = 0;
        while groups.iter().any(|g| g.len() < per_group) {
            if draws >= MAX_DRAWS {
                let (g, have) =
                    groups.iter().enumerate().find(|(_, g)| g.len() < per_group).map(|(i, g)| (i + 1, g.len())).unwrap_or((0, 0));
                return Err(DatasetError { kind: kind.name(), draws, group: g, have, want: per_group });
            }
            draws += 1;
            let roi = match kind {
                RoiKind::Circle => sampler.circle(),
                RoiKind::Polygon => sampler.polygon(),
            };
            // Draws lie in S_M by construction; one the planner refuses
            // (never seen with Table 1) is simply not a sample.
            let Ok(scene) = table1_scene(&roi) else { continue };
            let Ok(cov) = plan(Method::Ahg, &scene, &opts) else { continue };
            let n = cov.cells.len();
            if (MIN_CELLS..MIN_CELLS + GROUPS).contains(&n) && groups[n - MIN_CELLS].len() < per_group {
                groups[n - MIN_CELLS].push((n, roi));
            }
        }
        for (g, members) in groups.into_iter().enumerate() {
            for (ahg_cells, roi) in members {
                out.push(Sample { id: out.len(), kind, group: g + 1, ahg_cells, roi });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_fill_deterministically_and_hold_their_counts() {
        let a = generate(11, 2).unwrap();
        assert_eq!(a, generate(11, 2).unwrap());
        assert_ne!(a, generate(12, 2).unwrap());
        assert_eq!(a.len(), 2 * GROUPS * 2);
        for kind in RoiKind::ALL {
            for g in 1..=GROUPS {
                assert_eq!(a.iter().filter(|s| s.kind == kind && s.group == g).count(), 2, "{kind:?} group {g}");
            }
        }
        for (i, s) in a.iter().enumerate() {
            assert_eq!(s.id, i);
            assert_eq!(s.ahg_cells, s.group + MIN_CELLS - 1);
            let scene = table1_scene(&s.roi).unwrap();
            assert_eq!(plan(Method::Ahg, &scene, &PlanOptions::default()).unwrap().cells.len(), s.ahg_cells);
            assert_eq!(matches!(s.roi, RoiShape::Circle { .. }), s.kind == RoiKind::Circle);
        }
    }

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
