//! Regions beyond the paper (docs/geometry.md, "Regions beyond the paper"):
//! concave polygons, polygons with holes and several disjoint parts.
//!
//! Validation (`validation.rs`) proves what the planners rely on: every
//! ring is simple, rings meet at most in isolated points, every hole lies
//! inside its own outer ring, holes of a part do not overlap and parts do
//! not overlap. Then the region is the set of points inside an odd number
//! of rings, and its area is the sum of the rings' signed areas (outer
//! rings counter-clockwise, holes clockwise).

mod validation;

pub use validation::MAX_REGION_VERTICES;
pub(crate) use validation::validate_region;

use super::planar::signed_area;

/// One polygon as given: an outer ring and holes, either winding, open or
/// closed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PolygonShape {
    /// Outer ring `(x, y)`.
    pub vertices: Vec<[f64; 2]>,
    /// Holes, each a ring `(x, y)`.
    pub holes: Vec<Vec<[f64; 2]>>,
}

/// One validated part of a region: a simple outer ring, counter-clockwise,
/// and holes inside it, clockwise, no repeated vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Outer ring, counter-clockwise.
    pub outer: Vec<[f64; 2]>,
    /// Holes, clockwise.
    pub holes: Vec<Vec<[f64; 2]>>,
}

impl Part {
    /// A point inside the part (not in a hole): the middle of the widest
    /// stretch inside it of a horizontal line across its outer ring, placed
    /// off the middle by an odd fraction so that it rarely meets a vertex.
    pub fn interior_point(&self) -> [f64; 2] {
        let (y0, y1) = self.outer.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p[1]), b.max(p[1])));
        let y = y0 + 0.5131 * (y1 - y0);
        let mut xs: Vec<f64> = Vec::new();
        for ring in self.rings() {
            let n = ring.len();
            for i in 0..n {
                let (a, b) = (ring[i], ring[(i + 1) % n]);
                if (a[1] <= y) != (b[1] <= y) {
                    xs.push(a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]));
                }
            }
        }
        xs.sort_by(f64::total_cmp);
        let widest = xs.chunks_exact(2).max_by(|p, q| (p[1] - p[0]).total_cmp(&(q[1] - q[0])));
        match widest {
            Some(w) => [0.5 * (w[0] + w[1]), y],
            None => self.outer[0],
        }
    }

    /// The outer ring followed by the holes.
    pub fn rings(&self) -> impl Iterator<Item = &[[f64; 2]]> {
        std::iter::once(self.outer.as_slice()).chain(self.holes.iter().map(Vec::as_slice))
    }
}

/// A validated region: one or more parts that do not overlap. It is never
/// a single convex polygon without holes (that is [`super::Roi::Polygon`],
/// planned exactly as the paper plans it).
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    parts: Vec<Part>,
}

impl Region {
    /// A region of already validated parts (counter-clockwise outer rings,
    /// clockwise holes, no overlaps): the parts of a validated region
    /// grouped anew.
    pub(crate) fn from_parts(parts: Vec<Part>) -> Self {
        Region { parts }
    }

    /// The parts.
    pub fn parts(&self) -> &[Part] {
        &self.parts
    }

    /// Every ring of every part.
    pub fn rings(&self) -> impl Iterator<Item = &[[f64; 2]]> {
        self.parts.iter().flat_map(Part::rings)
    }

    /// Whether `p` is inside the region (inside an odd number of its rings).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let mut inside = false;
        for ring in self.rings() {
            let n = ring.len();
            for i in 0..n {
                let (a, b) = (ring[i], ring[(i + 1) % n]);
                if (a[1] <= p[1]) != (b[1] <= p[1]) && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]) {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Area in square metres (holes excluded).
    pub fn area(&self) -> f64 {
        self.rings().map(signed_area).sum()
    }

    /// Counter-clockwise convex hull of the outer rings (Andrew's monotone
    /// chain), without collinear vertices.
    pub fn hull(&self) -> Vec<[f64; 2]> {
        convex_hull(self.parts.iter().flat_map(|p| p.outer.iter().copied()).collect())
    }
}

/// Counter-clockwise convex hull of `pts` without collinear vertices.
fn convex_hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}
