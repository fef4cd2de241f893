//! Random regions beyond the paper (concave, with holes, in several parts)
//! for the tests and the reproduction's region table: seeded, in the
//! Table 1 scene, every region valid and inside the resolution disk.

use super::table1_scene;
use crate::coverage::{Coverage, Method, PlanOptions, plan};
use crate::geometry::{Camera, Platform, PolygonShape, RoiShape, resolution_radius, validate_roi};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

/// A family of generated regions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// Star-shaped polygons with 5–8 spikes.
    Star,
    /// L, U and comb shapes, scaled and turned.
    Lucomb,
    /// Random simple polygons (8–16 vertices at random radii, star-shaped).
    Random,
    /// A convex-ish outer ring with 1–3 holes.
    Holes,
    /// 2–4 disjoint parts.
    Parts,
    /// A slit, an annulus, a hole touching its outer ring, a vertex exactly
    /// on a band edge.
    Awkward,
}

impl Family {
    /// Every family, in table order.
    pub const ALL: [Family; 6] = [Family::Star, Family::Lucomb, Family::Random, Family::Holes, Family::Parts, Family::Awkward];

    /// Name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Family::Star => "stars",
            Family::Lucomb => "L/U/comb",
            Family::Random => "random simple",
            Family::Holes => "1–3 holes",
            Family::Parts => "2–4 parts",
            Family::Awkward => "awkward",
        }
    }
}

/// A seeded generator of regions in the Table 1 scene.
#[derive(Debug)]
pub struct RegionSampler {
    rng: ChaCha8Rng,
    r_m: f64,
    draws: usize,
}

type Ring = Vec<[f64; 2]>;

fn regular(n: usize, r: f64, phase: f64) -> Ring {
    (0..n)
        .map(|k| {
            let a = phase + std::f64::consts::TAU * k as f64 / n as f64;
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

impl RegionSampler {
    /// A sampler with its seed.
    pub fn new(seed: u64) -> Self {
        let r_m = resolution_radius(&Camera::table1(), Platform::table1().altitude, 2.0).expect("Table 1 has a resolution disk");
        RegionSampler { rng: ChaCha8Rng::seed_from_u64(seed), r_m, draws: 0 }
    }

    fn u(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.rng.random::<f64>()
    }

    fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.rng.random::<u64>() % (hi - lo + 1) as u64) as usize
    }

    /// The next region of `family` that validates and can be planned.
    pub fn draw(&mut self, family: Family) -> RoiShape {
        loop {
            self.draws += 1;
            let shape = self.candidate(family);
            if validate_roi(&shape).is_ok()
                && let Ok(scene) = table1_scene(&shape)
                && plan(Method::Ahg, &scene, &PlanOptions::default()).is_ok()
            {
                return shape;
            }
        }
    }

    /// Draws made so far, rejected ones included.
    pub fn draws(&self) -> usize {
        self.draws
    }

    /// Unit shapes scaled by a size drawn like the paper's circles, turned
    /// and placed inside the resolution disk.
    fn place(&mut self, polygons: Vec<(Ring, Vec<Ring>)>) -> RoiShape {
        let size = self.u(900.0, 0.5 * self.r_m);
        let turn = self.u(0.0, std::f64::consts::TAU);
        let reach = (self.r_m - size * 1.05).max(0.0) * self.u(0.0, 1.0).sqrt();
        let at = self.u(0.0, std::f64::consts::TAU);
        let c = [reach * at.cos(), reach * at.sin()];
        let (s, co) = turn.sin_cos();
        let map = |r: Ring| -> Ring {
            r.into_iter().map(|p| [c[0] + size * (co * p[0] - s * p[1]), c[1] + size * (s * p[0] + co * p[1])]).collect()
        };
        let mut parts: Vec<PolygonShape> = polygons
            .into_iter()
            .map(|(outer, holes)| PolygonShape { vertices: map(outer), holes: holes.into_iter().map(map).collect() })
            .collect();
        if parts.len() == 1 {
            let p = parts.remove(0);
            RoiShape::Polygon { vertices: p.vertices, holes: p.holes }
        } else {
            RoiShape::MultiPolygon { polygons: parts }
        }
    }

    fn candidate(&mut self, family: Family) -> RoiShape {
        match family {
            Family::Star => {
                let k = self.int(5, 8);
                let inner = self.u(0.35, 0.7);
                let ring = (0..2 * k)
                    .map(|i| {
                        let a = std::f64::consts::PI * i as f64 / k as f64 + self.u(-0.1, 0.1);
                        let r = if i % 2 == 0 { 1.0 } else { inner };
                        [r * a.cos(), r * a.sin()]
                    })
                    .collect();
                self.place(vec![(ring, vec![])])
            }
            Family::Lucomb => {
                let ring = match self.int(0, 2) {
                    0 => {
                        let t = self.u(-0.4, 0.2);
                        vec![[-1.0, -1.0], [1.0, -1.0], [1.0, t], [t, t], [t, 1.0], [-1.0, 1.0]]
                    }
                    1 => {
                        let (w, d) = (self.u(0.25, 0.6), self.u(0.3, 0.8));
                        vec![
                            [-1.0, -1.0],
                            [1.0, -1.0],
                            [1.0, 1.0],
                            [w, 1.0],
                            [w, 1.0 - 2.0 * d],
                            [-w, 1.0 - 2.0 * d],
                            [-w, 1.0],
                            [-1.0, 1.0],
                        ]
                    }
                    _ => comb(self.int(3, 4), self.u(-0.7, -0.3)),
                };
                self.place(vec![(ring, vec![])])
            }
            Family::Random => {
                let n = self.int(8, 16);
                let mut angles: Vec<f64> = (0..n).map(|_| self.u(0.0, std::f64::consts::TAU)).collect();
                angles.sort_by(f64::total_cmp);
                let ring = angles
                    .into_iter()
                    .map(|a| {
                        let r = self.u(0.3, 1.0);
                        [r * a.cos(), r * a.sin()]
                    })
                    .collect();
                self.place(vec![(ring, vec![])])
            }
            Family::Holes => {
                let n = self.int(6, 12);
                let phase = self.u(0.0, 1.0);
                let outer = regular(n, 1.0, phase).into_iter().map(|p| [p[0] * 0.92, p[1]]).collect();
                let holes = (0..self.int(1, 3))
                    .map(|_| {
                        let (r, a, d) = (self.u(0.12, 0.3), self.u(0.0, std::f64::consts::TAU), self.u(0.0, 0.55));
                        let m = self.int(3, 6);
                        let ph = self.u(0.0, 1.0);
                        regular(m, r, ph).into_iter().map(|p| [p[0] + d * a.cos(), p[1] + d * a.sin()]).collect()
                    })
                    .collect();
                self.place(vec![(outer, holes)])
            }
            Family::Parts => {
                let parts = (0..self.int(2, 4))
                    .map(|_| {
                        let (r, a, d) = (self.u(0.15, 0.4), self.u(0.0, std::f64::consts::TAU), self.u(0.2, 1.0));
                        let m = self.int(3, 7);
                        let ph = self.u(0.0, 1.0);
                        (regular(m, r, ph).into_iter().map(|p| [p[0] + d * a.cos(), p[1] + d * a.sin()]).collect(), vec![])
                    })
                    .collect();
                self.place(parts)
            }
            Family::Awkward => match self.int(0, 3) {
                0 => {
                    // A slit: a square with a notch 1 % of its width wide.
                    let (x, w) = (self.u(-0.5, 0.5), 0.01);
                    let ring =
                        vec![[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [x + w, 1.0], [x + w, -0.6], [x - w, -0.6], [x - w, 1.0], [-1.0, 1.0]];
                    self.place(vec![(ring, vec![])])
                }
                1 => {
                    let n = self.int(8, 24);
                    let inner = self.u(0.5, 0.85);
                    self.place(vec![(regular(n, 1.0, 0.0), vec![regular(n, inner, 0.1)])])
                }
                2 => {
                    // A hole with a vertex on the middle of an outer edge.
                    let hole = vec![[1.0, 0.0], [0.4, 0.3], [0.3, -0.2]];
                    self.place(vec![(vec![[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]], vec![hole])])
                }
                _ => self.on_band_edge(),
            },
        }
    }

    /// An L with its reflex vertex moved onto the lower parallel of one of
    /// its AHG zones' bands.
    fn on_band_edge(&mut self) -> RoiShape {
        let t = self.u(-0.4, 0.2);
        let shape = self.place(vec![(vec![[-1.0, -1.0], [1.0, -1.0], [1.0, t], [t, t], [t, 1.0], [-1.0, 1.0]], vec![])]);
        let RoiShape::Polygon { mut vertices, holes } = shape else { return shape };
        let Ok(scene) = table1_scene(&RoiShape::Polygon { vertices: vertices.clone(), holes: holes.clone() }) else {
            return RoiShape::Polygon { vertices, holes };
        };
        let Ok(cov) = plan(Method::Ahg, &scene, &PlanOptions::default()) else { return RoiShape::Polygon { vertices, holes } };
        let cam = Camera::table1();
        let pf = Platform::table1();
        let mut pitches: Vec<f64> = cov.cells.iter().map(|c| c.orientation.pitch).collect();
        pitches.dedup();
        let theta = pitches[pitches.len() / 2];
        let s = theta - cam.fov_pitch() / 2.0;
        let lat = if s > 0.0 { s } else { cam.corner_latitude(s) };
        let (_, lon) = pf.local_to_sphere(pf.to_local(vertices[3]));
        if let Some(l) = pf.sphere_to_local(lat, lon) {
            vertices[3] = pf.to_world(l);
        }
        RoiShape::Polygon { vertices, holes }
    }
}

fn comb(teeth: usize, base: f64) -> Ring {
    let tw = 2.0 / (2 * teeth - 1) as f64;
    let x0 = |j: usize| -1.0 + 2.0 * j as f64 * tw;
    let x1 = |j: usize| -1.0 + (2 * j + 1) as f64 * tw;
    let mut ring = vec![[-1.0, -1.0], [1.0, -1.0]];
    for j in (0..teeth).rev() {
        ring.push([x1(j), 1.0]);
        ring.push([x0(j), 1.0]);
        if j > 0 {
            ring.push([x0(j), base]);
            ring.push([x1(j - 1), base]);
        }
    }
    ring
}

/// `per_family` regions of every family, in family order, from `seed`.
pub fn generate(seed: u64, per_family: usize) -> Vec<(Family, RoiShape)> {
    let mut s = RegionSampler::new(seed);
    Family::ALL.iter().flat_map(|&f| (0..per_family).map(move |_| f).collect::<Vec<_>>()).map(|f| (f, s.draw(f))).collect()
}

/// The first `n` regions drawn from `seed`, the `families` in turn, whose
/// AHG plan in the Table 1 scene has a cell count within `cells`, each
/// with that plan (the load test's region requests; its benchmark).
pub fn with_ahg_cells(seed: u64, families: &[Family], n: usize, cells: std::ops::RangeInclusive<usize>) -> Vec<(RoiShape, Coverage)> {
    let mut s = RegionSampler::new(seed);
    let mut out = Vec::with_capacity(n);
    for family in families.iter().cycle() {
        if out.len() == n {
            break;
        }
        let roi = s.draw(*family);
        let Ok(scene) = table1_scene(&roi) else { continue };
        let Ok(cov) = plan(Method::Ahg, &scene, &PlanOptions::default()) else { continue };
        if cells.contains(&cov.cells.len()) {
            out.push((roi, cov));
        }
    }
    out
}
