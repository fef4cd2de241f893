//! Exact polygon clipping of footprints against an ROI (geo's boolean
//! operations), shared by the coverage-rate metric and the baselines whose
//! collision test is a clipping.

use super::Roi;
use crate::budget::{Budget, Cancelled};
use geo::{Area, BooleanOps, Coord, LineString, MapCoords, MultiPolygon, Polygon};

/// Vertices of the polygon that stands in for a circle ROI when clipping. It
/// is circumscribed (it contains the circle), so a coverage rate measured
/// against it never flatters the plan.
pub const CIRCLE_SEGMENTS: usize = 1024;

/// Footprints per union in [`RoiClipper::coverage_rate_within`].
pub const RATE_CHUNK: usize = 64;

/// A closed polygon (no holes) through `points`, in their order.
pub fn ring(points: impl IntoIterator<Item = [f64; 2]>) -> Polygon<f64> {
    let mut cs: Vec<Coord<f64>> = points.into_iter().map(|p| Coord { x: p[0], y: p[1] }).collect();
    cs.push(cs[0]);
    Polygon::new(LineString(cs), vec![])
}

/// The ROI as polygons: a circle as its circumscribed
/// [`CIRCLE_SEGMENTS`]-gon, a convex polygon as itself (both one
/// counter-clockwise ring), a region as its parts with their holes.
pub fn roi_polygon(roi: &Roi) -> MultiPolygon<f64> {
    let line = |pts: &[[f64; 2]]| ring(pts.iter().copied()).exterior().clone();
    match roi {
        Roi::Polygon { vertices } => MultiPolygon(vec![ring(vertices.iter().copied())]),
        Roi::Circle { center, radius } => MultiPolygon(vec![ring(circumscribed(*center, *radius, CIRCLE_SEGMENTS))]),
        Roi::Region(r) => {
            MultiPolygon(r.parts().iter().map(|p| Polygon::new(line(&p.outer), p.holes.iter().map(|h| line(h)).collect())).collect())
        }
    }
}

/// The `n` counter-clockwise vertices of the regular `n`-gon circumscribed
/// about a circle (its edges touch the circle, so it contains it).
pub fn circumscribed(center: [f64; 2], radius: f64, n: usize) -> Vec<[f64; 2]> {
    let rv = radius / (std::f64::consts::PI / n as f64).cos();
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            [center[0] + rv * a.cos(), center[1] + rv * a.sin()]
        })
        .collect()
}

/// An ROI ready for clipping: its polygon moved to its own first vertex,
/// because the boolean operations work in a fixed-point grid scaled to the
/// inputs' extent and far-away origins would cost precision.
#[derive(Debug, Clone)]
pub struct RoiClipper {
    origin: [f64; 2],
    roi: MultiPolygon<f64>,
    area: f64,
}

impl RoiClipper {
    /// Prepare `roi` (a circle as its circumscribed polygon).
    pub fn new(roi: &Roi) -> Self {
        let polys = roi_polygon(roi);
        let first = polys.0[0].exterior().0[0];
        let origin = [first.x, first.y];
        let roi = polys.map_coords(|c| Coord { x: c.x - origin[0], y: c.y - origin[1] });
        let area = roi.unsigned_area();
        RoiClipper { origin, roi, area }
    }

    fn local(&self, quad: &[[f64; 2]; 4]) -> Polygon<f64> {
        ring(quad.iter().map(|p| [p[0] - self.origin[0], p[1] - self.origin[1]]))
    }

    /// Area (m²) of the ROI inside the world quadrilateral `quad`.
    pub fn overlap(&self, quad: &[[f64; 2]; 4]) -> f64 {
        self.roi.intersection(&MultiPolygon(vec![self.local(quad)])).unsigned_area()
    }

    /// `CR = Area(ROI ∩ ⋃ footprints) / Area(ROI)` (paper Sec. 5.2), computed
    /// as `1 − Area(ROI ∖ ⋃ footprints) / Area(ROI)`: a fully covered ROI
    /// then leaves an empty difference and a rate of exactly 1, instead of
    /// the fixed-point grid's rounding of the whole area. Coordinates must be
    /// finite (validated ROIs, footprints below the horizon).
    pub fn coverage_rate(&self, footprints: &[[[f64; 2]; 4]]) -> f64 {
        if footprints.is_empty() || self.area <= 0.0 {
            return 0.0;
        }
        let polys: Vec<Polygon<f64>> = footprints.iter().map(|f| self.local(f)).collect();
        let union = geo::unary_union(&polys);
        let uncovered = self.roi.difference(&union).unsigned_area();
        (1.0 - uncovered / self.area).clamp(0.0, 1.0)
    }

    /// [`coverage_rate`](Self::coverage_rate) that asks `budget` between
    /// chunks of [`RATE_CHUNK`] footprints: a plan of thousands of cells
    /// is subtracted from the ROI one chunk's union at a time, so an
    /// abandoned request stops within one chunk. Plans of at most one chunk
    /// are measured exactly as by `coverage_rate`.
    pub fn coverage_rate_within(&self, footprints: &[[[f64; 2]; 4]], budget: &Budget) -> Result<f64, Cancelled> {
        budget.check()?;
        if footprints.len() <= RATE_CHUNK {
            return Ok(self.coverage_rate(footprints));
        }
        let mut uncovered = self.roi.clone();
        for chunk in footprints.chunks(RATE_CHUNK) {
            budget.check()?;
            let polys: Vec<Polygon<f64>> = chunk.iter().map(|f| self.local(f)).collect();
            uncovered = uncovered.difference(&geo::unary_union(&polys));
            if uncovered.0.is_empty() {
                break;
            }
        }
        Ok((1.0 - uncovered.unsigned_area() / self.area).clamp(0.0, 1.0))
    }
}
