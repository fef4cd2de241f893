//! The ROI as seen on the virtual scanning sphere, and the two calipers.
//!
//! Works in body-aligned ground offsets `(a, b)` from the nadir point
//! (`a` forward, `b` right) where a ground point's VSS latitude is
//! `atan2(a, sqrt(b² + h²))` and its longitude `atan2(b, h)`: lines of
//! constant roll are the lines `b = const`, parallels are the hyperbola
//! branches `a = tan(lat) · sqrt(b² + h²)`.

mod circle;
mod polygon;
mod region;

use crate::geometry::{Camera, Platform, Roi};

/// Relative enlargement of circle ROIs before planning, so that the
/// circumscribed polygon the metrics clip against (see
/// [`crate::metrics::CIRCLE_SEGMENTS`]) is covered too: that polygon reaches
/// `R / cos(π/n)`, less than `R (1 + CIRCLE_MARGIN)`.
pub const CIRCLE_MARGIN: f64 = 1e-5;

#[derive(Debug, Clone)]
pub(super) enum Shape {
    /// `crit`: the parameters `t` (sorted) and latitudes of the points where
    /// the latitude along the circle is stationary; it is monotone between them.
    Circle {
        c: [f64; 2],
        r: f64,
        crit: Vec<(f64, f64)>,
    },
    Polygon {
        pts: Vec<[f64; 2]>,
        lat: Vec<f64>,
        edge_lat: Vec<[f64; 2]>,
    },
    /// Outer rings and holes, edges split where their latitude peaks.
    Region {
        rings: Vec<region::SphereRing>,
    },
}

/// An ROI prepared for the calipers: local coordinates and its extreme
/// latitudes (meridional curved caliper, Sec. 4.2.1) and longitudes.
#[derive(Debug, Clone)]
pub(crate) struct SphereRoi {
    shape: Shape,
    h: f64,
    /// Smallest latitude of the ROI (southern extreme hyperbola).
    pub lat_min: f64,
    /// Largest latitude of the ROI (northern extreme hyperbola).
    pub lat_max: f64,
    /// Smallest longitude (roll) of the ROI.
    pub lon_min: f64,
    /// Largest longitude (roll) of the ROI.
    pub lon_max: f64,
    extreme_pts: [[f64; 2]; 2],
}

/// Latitude and longitude of a local ground point at altitude `h`.
pub(super) fn sphere(h: f64, p: [f64; 2]) -> (f64, f64) {
    (p[0].atan2(p[1].hypot(h)), p[1].atan2(h))
}

impl SphereRoi {
    /// Altitude of the platform the ROI is seen from.
    pub fn altitude(&self) -> f64 {
        self.h
    }

    /// Prepare a validated ROI seen from `platform`.
    pub fn new(platform: &Platform, roi: &Roi) -> Self {
        let h = platform.altitude;
        match roi {
            Roi::Circle { center, radius } => circle::prepare(h, platform.to_local(*center), *radius),
            Roi::Polygon { vertices } => polygon::prepare(h, vertices.iter().map(|&v| platform.to_local(v)).collect()),
            Roi::Region(r) => region::prepare(
                h,
                r.parts()
                    .iter()
                    .flat_map(|part| std::iter::once((&part.outer, false)).chain(part.holes.iter().map(|hole| (hole, true))))
                    .map(|(ring, hole)| (ring.iter().map(|&v| platform.to_local(v)).collect(), hole))
                    .collect(),
            ),
        }
    }

    /// Zonal straight caliper (Sec. 4.2.3) of the zonal slice between the
    /// parallels `lo` and `hi`, for cameras at pitch `pitch`.
    ///
    /// Returns `(roll_w, roll_e)`: the rolls of the extreme cameras by the
    /// Step 3 formula with the half-width on the inside of each support point
    /// (docs/geometry.md, reading 1), `roll_w = min(lon + g(lat)/2)` and
    /// `roll_e = max(lon − g(lat)/2)` over the candidate support points
    /// (reading 6): vertices inside the band, crossings of the boundary with
    /// the two parallels, the latitude extremes, and for a circle the points
    /// where it is tangent to an outer sideline. `None` if the slice is empty.
    pub fn zonal_caliper(&self, cam: &Camera, lo: f64, hi: f64, pitch: f64) -> Option<(f64, f64)> {
        if hi < self.lat_min || lo > self.lat_max {
            return None;
        }
        let h = self.h;
        let mut west = f64::INFINITY;
        let mut east = f64::NEG_INFINITY;
        let mut add = |lat: f64, b: f64| {
            let lon = b.atan2(h);
            let half = cam.zonal_step(lat) / 2.0;
            west = west.min(lon + half);
            east = east.max(lon - half);
        };
        for p in self.extreme_pts {
            let lat = sphere(h, p).0;
            if lat >= lo && lat <= hi {
                add(lat, p[1]);
            }
        }
        let parallels = [lo, hi].into_iter().filter(|&c| c > self.lat_min && c < self.lat_max);
        match &self.shape {
            Shape::Polygon { pts, lat, edge_lat } => {
                let n = pts.len();
                for i in 0..n {
                    if lat[i] >= lo && lat[i] <= hi {
                        add(lat[i], pts[i][1]);
                    }
                }
                for c in parallels {
                    for i in 0..n {
                        if edge_lat[i][0] <= c && c <= edge_lat[i][1] {
                            polygon::edge_crossings(pts[i], pts[(i + 1) % n], h, c, |b| add(c, b));
                        }
                    }
                }
            }
            Shape::Region { .. } => {
                // The whole slice at once: every component's support points.
                self.slice_components(lo, hi, |_, lat, b| add(lat, b));
            }
            Shape::Circle { c: ctr, r, crit } => {
                for c in parallels {
                    circle::crossings(*ctr, *r, h, crit, c, |b| add(c, b));
                }
                let half_w = cam.width() / 2.0;
                let f = cam.focal_length;
                for mirror in [1.0, -1.0] {
                    let m = [ctr[0], mirror * ctr[1]];
                    if let Some(p) = circle::sideline_tangency(m, *r, h, f, half_w, pitch, cam) {
                        let lat = sphere(h, p).0;
                        if lat >= lo && lat <= hi {
                            add(lat, mirror * p[1]);
                        }
                    }
                }
            }
        }
        (west.is_finite() && east.is_finite()).then_some((west, east))
    }
}

impl SphereRoi {
    /// Whether the convex quadrilateral `quad` (local coordinates) overlaps
    /// the ROI with positive area: the collision test of the fill planners.
    pub fn meets(&self, quad: &[[f64; 2]; 4]) -> bool {
        match &self.shape {
            Shape::Polygon { pts, .. } => !separated(quad, pts) && !separated(pts, quad),
            Shape::Region { .. } => {
                let o = quad[0];
                let quad_area = ((1..3)
                    .map(|i| (quad[i][0] - o[0]) * (quad[i + 1][1] - o[1]) - (quad[i + 1][0] - o[0]) * (quad[i][1] - o[1]))
                    .sum::<f64>()
                    / 2.0)
                    .abs();
                // Rounding of the clipped rings' areas, not overlap.
                self.region_overlap(quad) > 1e-12 * quad_area
            }
            Shape::Circle { c, r, .. } => {
                let n = quad.len();
                let mut inside = true;
                let mut sign = 0.0;
                let mut nearest = f64::INFINITY;
                for i in 0..n {
                    let (p, q) = (quad[i], quad[(i + 1) % n]);
                    let e = [q[0] - p[0], q[1] - p[1]];
                    let cross = e[0] * (c[1] - p[1]) - e[1] * (c[0] - p[0]);
                    if sign == 0.0 {
                        sign = cross.signum();
                    } else if cross * sign < 0.0 {
                        inside = false;
                    }
                    let len2 = e[0] * e[0] + e[1] * e[1];
                    let t = (((c[0] - p[0]) * e[0] + (c[1] - p[1]) * e[1]) / len2).clamp(0.0, 1.0);
                    nearest = nearest.min((p[0] + t * e[0] - c[0]).hypot(p[1] + t * e[1] - c[1]));
                }
                inside || nearest < *r
            }
        }
    }
}

/// Separating-axis test: is there an edge of `a` whose line has all of `b`
/// on or beyond its outer side? Works for either winding of `a`.
fn separated(a: &[[f64; 2]], b: &[[f64; 2]]) -> bool {
    let n = a.len();
    let orient = {
        let o = a[0];
        (1..n - 1).map(|i| (a[i][0] - o[0]) * (a[i + 1][1] - o[1]) - (a[i + 1][0] - o[0]) * (a[i][1] - o[1])).sum::<f64>().signum()
    };
    (0..n).any(|i| {
        let (p, q) = (a[i], a[(i + 1) % n]);
        let e = [q[0] - p[0], q[1] - p[1]];
        b.iter().all(|v| orient * (e[0] * (v[1] - p[1]) - e[1] * (v[0] - p[0])) <= 0.0)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute_lat_range(pf: &Platform, roi: &Roi) -> (f64, f64) {
        let h = pf.altitude;
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut see = |p: [f64; 2]| {
            let l = sphere(h, pf.to_local(p)).0;
            lo = lo.min(l);
            hi = hi.max(l);
        };
        match roi {
            Roi::Circle { center, radius } => {
                let r = radius * (1.0 + CIRCLE_MARGIN);
                for k in 0..200_000 {
                    let t = std::f64::consts::TAU * f64::from(k) / 200_000.0;
                    see([center[0] + r * t.cos(), center[1] + r * t.sin()]);
                }
            }
            Roi::Polygon { vertices } => sample_ring(vertices, &mut see),
            Roi::Region(r) => r.rings().for_each(|ring| sample_ring(ring, &mut see)),
        }
        (lo, hi)
    }

    fn sample_ring(vertices: &[[f64; 2]], see: &mut impl FnMut([f64; 2])) {
        let n = vertices.len();
        for i in 0..n {
            let (p, q) = (vertices[i], vertices[(i + 1) % n]);
            for k in 0..=20_000 {
                let s = f64::from(k) / 20_000.0;
                see([p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])]);
            }
        }
    }

    fn region(outer: &[[f64; 2]], holes: &[&[[f64; 2]]]) -> Roi {
        let shape = crate::geometry::RoiShape::Polygon { vertices: outer.to_vec(), holes: holes.iter().map(|h| h.to_vec()).collect() };
        crate::geometry::validate_roi(&shape).unwrap()
    }

    /// A U opening forward (north with heading 0): its arms side by side.
    fn u_shape() -> Roi {
        region(
            &[
                [-3000.0, 0.0],
                [3000.0, 0.0],
                [3000.0, 4000.0],
                [1000.0, 4000.0],
                [1000.0, 1000.0],
                [-1000.0, 1000.0],
                [-1000.0, 4000.0],
                [-3000.0, 4000.0],
            ],
            &[],
        )
    }

    #[test]
    fn a_band_across_the_arms_of_a_u_has_two_components() {
        let pf = Platform { heading: 0.0, ..Platform::table1() };
        let s = SphereRoi::new(&pf, &u_shape());
        let lat = |a: f64| sphere(pf.altitude, [a, 0.0]).0;
        let count = |lo: f64, hi: f64| s.slice_components(lo, hi, |_, _, _| {});
        // Across the arms only, across the base only, across both.
        assert_eq!(count(lat(2000.0), lat(3000.0)), 2);
        assert_eq!(count(lat(200.0), lat(800.0)), 1);
        assert_eq!(count(lat(500.0), lat(3000.0)), 1);
        assert_eq!(count(lat(5000.0), lat(6000.0)), 0);
        // A hole inside the band splits nothing; one across it makes a ring.
        let holed = region(
            &[[-3000.0, 0.0], [3000.0, 0.0], [3000.0, 4000.0], [-3000.0, 4000.0]],
            &[&[[-1000.0, 1000.0], [1000.0, 1000.0], [1000.0, 3000.0], [-1000.0, 3000.0]]],
        );
        let s = SphereRoi::new(&pf, &holed);
        assert_eq!(s.slice_components(lat(1500.0), lat(2500.0), |_, _, _| {}), 2);
        assert_eq!(s.slice_components(lat(500.0), lat(3500.0), |_, _, _| {}), 1);
    }

    #[test]
    fn region_overlap_is_the_clipped_area() {
        let pf = Platform { heading: 0.0, position: [0.0, 0.0], ..Platform::table1() };
        let s = SphereRoi::new(&pf, &u_shape());
        // Local offsets are (forward, right) = (y, x) here.
        let quad = |x0: f64, y0: f64, x1: f64, y1: f64| [[y0, x0], [y0, x1], [y1, x1], [y1, x0]];
        assert!((s.region_overlap(&quad(-4000.0, -1.0, 4000.0, 5000.0)) - (6000.0 * 4000.0 - 2000.0 * 3000.0)).abs() < 1e-3);
        assert!((s.region_overlap(&quad(-500.0, 500.0, 500.0, 2000.0)) - 1000.0 * 500.0).abs() < 1e-6);
        assert!(!s.meets(&quad(-500.0, 1500.0, 500.0, 2000.0)));
        assert!(s.meets(&quad(500.0, 1500.0, 1500.0, 2000.0)));
    }

    #[test]
    fn meridional_caliper_matches_dense_sampling() {
        let pf = Platform::table1();
        let rois = [
            Roi::Circle { center: [1200.0, -300.0], radius: 900.0 },
            Roi::Circle { center: [-4000.0, 3000.0], radius: 2500.0 },
            Roi::Circle { center: [9000.0, 30000.0], radius: 12000.0 },
            Roi::Polygon { vertices: vec![[-3000.0, 2000.0], [4000.0, 2500.0], [500.0, 6000.0]] },
            Roi::Polygon { vertices: vec![[-6000.0, -1000.0], [6000.0, -1500.0], [6000.0, -900.0], [-6000.0, -400.0]] },
            u_shape(),
            region(&[[-5000.0, 2000.0], [5000.0, 2500.0], [0.0, 6000.0], [0.0, 3000.0]], &[]),
        ];
        for roi in &rois {
            let s = SphereRoi::new(&pf, roi);
            let (lo, hi) = brute_lat_range(&pf, roi);
            assert!(s.lat_min <= lo + 1e-12 && s.lat_min >= lo - 1e-9, "{roi:?}: {} vs {lo}", s.lat_min);
            assert!(s.lat_max >= hi - 1e-12 && s.lat_max <= hi + 1e-9, "{roi:?}: {} vs {hi}", s.lat_max);
        }
    }
}
