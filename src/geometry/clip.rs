//! Exact polygon clipping of footprints against an ROI (geo's boolean
//! operations), shared by the coverage-rate metric and the baselines whose
//! collision test is a clipping.

use super::Roi;
use super::cover::ConvexCover;
use crate::budget::{Budget, Cancelled};
use geo::{Area, BooleanOps, Coord, LineString, MapCoords, MultiPolygon, Polygon, TriangulateEarcut};
use std::sync::{Arc, OnceLock};

/// Vertices of the polygon that stands in for a circle ROI when clipping. It
/// is circumscribed (it contains the circle), so a coverage rate measured
/// against it never flatters the plan.
pub const CIRCLE_SEGMENTS: usize = 1024;
/// Sides of the polygon a circular ROI is planned as by the `yaw_pitch`
/// rings: coarser than the metric's, since every ring's yaw range walks
/// its edges, and circumscribed, so the cover stays complete.
pub const RING_CIRCLE_SEGMENTS: usize = 32;

/// Footprints per union in [`RoiClipper::coverage_rate_boolean`].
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
    let unit = |k: usize| {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        (a.cos(), a.sin())
    };
    // Every plan's coverage rate needs the metric's circle, and every
    // yaw_pitch plan the rings' coarser one: their directions are
    // computed once.
    const CACHED: [usize; 2] = [CIRCLE_SEGMENTS, RING_CIRCLE_SEGMENTS];
    static DIRECTIONS: [OnceLock<Vec<(f64, f64)>>; 2] = [const { OnceLock::new() }; 2];
    if let Some(i) = CACHED.iter().position(|&m| m == n) {
        let dirs = DIRECTIONS[i].get_or_init(|| (0..n).map(unit).collect());
        return dirs.iter().map(|&(c, s)| [center[0] + rv * c, center[1] + rv * s]).collect();
    }
    (0..n)
        .map(|k| {
            let (c, s) = unit(k);
            [center[0] + rv * c, center[1] + rv * s]
        })
        .collect()
}

/// A simple ring as ear-cut triangles; the ring itself when the triangles
/// do not add up to its area (which a valid ring never shows, but the
/// pieces must tile it exactly).
fn ring_pieces(ring: &[[f64; 2]]) -> Vec<Vec<[f64; 2]>> {
    let poly = self::ring(ring.iter().copied());
    let area = poly.unsigned_area();
    let tris: Vec<Vec<[f64; 2]>> = poly.earcut_triangles().into_iter().map(|t| t.to_array().iter().map(|c| [c.x, c.y]).collect()).collect();
    let sum: f64 = tris.iter().map(|t| super::planar::signed_area(t).abs()).sum();
    if (sum - area).abs() <= 1e-9 * area { tris } else { vec![ring.to_vec()] }
}

/// An ROI ready for clipping: its polygons moved to their own first vertex
/// (the boolean operations work in a fixed-point grid scaled to the inputs'
/// extent, and far-away origins would cost precision), and split into
/// convex pieces for the coverage rate ([`ConvexCover`]).
#[derive(Debug, Clone)]
pub struct RoiClipper<'a> {
    origin: [f64; 2],
    roi: &'a Roi,
    /// The ROI for the boolean operations, made when first needed.
    polygons: OnceLock<(MultiPolygon<f64>, f64)>,
    /// The convex pieces, in metres from `origin` divided by `scale`.
    cover: Arc<ConvexCover>,
    scale: f64,
}

/// The metric's circle (circumscribed [`CIRCLE_SEGMENTS`]-gon) about the
/// unit circle scaled to a circumradius of 1, from its first vertex `(1, 0)`:
/// every circle ROI's pieces, shared.
fn unit_circle() -> Arc<ConvexCover> {
    static UNIT: OnceLock<Arc<ConvexCover>> = OnceLock::new();
    UNIT.get_or_init(|| {
        let n = CIRCLE_SEGMENTS;
        let pts = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                [a.cos() - 1.0, a.sin()]
            })
            .collect();
        Arc::new(ConvexCover::new([(pts, 1.0)]))
    })
    .clone()
}

impl<'a> RoiClipper<'a> {
    /// Prepare `roi` (a circle as its circumscribed polygon, a region as
    /// the ear-cut triangles of its parts).
    pub fn new(roi: &'a Roi) -> Self {
        let origin = match roi {
            Roi::Circle { center, radius } => [center[0] + radius / (std::f64::consts::PI / CIRCLE_SEGMENTS as f64).cos(), center[1]],
            Roi::Polygon { vertices } => vertices[0],
            Roi::Region(r) => r.parts()[0].outer[0],
        };
        let shift = |pts: &[[f64; 2]]| pts.iter().map(|p| [p[0] - origin[0], p[1] - origin[1]]).collect::<Vec<_>>();
        let (cover, scale) = match roi {
            Roi::Circle { radius, .. } => (unit_circle(), radius / (std::f64::consts::PI / CIRCLE_SEGMENTS as f64).cos()),
            Roi::Polygon { vertices } => (Arc::new(ConvexCover::new([(shift(vertices), 1.0)])), 1.0),
            Roi::Region(r) => {
                // Each ring on its own: ear cutting a polygon whose hole
                // touches its outer ring can lose the hole.
                let pieces = r.parts().iter().flat_map(|p| p.rings().enumerate()).flat_map(|(k, ring)| {
                    let sign = if k == 0 { 1.0 } else { -1.0 };
                    ring_pieces(&shift(ring)).into_iter().map(move |t| (t, sign))
                });
                (Arc::new(ConvexCover::new(pieces)), 1.0)
            }
        };
        RoiClipper { origin, roi, polygons: OnceLock::new(), cover, scale }
    }

    /// The convex pieces themselves, in the coordinates of
    /// [`local_quads`](Self::local_quads).
    pub fn convex_cover(&self) -> &ConvexCover {
        &self.cover
    }

    /// The convex pieces the coverage rate subtracts footprints from, with
    /// their signs (−1 for a hole's), in metres from [`origin`](Self::origin)
    /// divided by [`scale`](Self::scale).
    pub fn pieces(&self) -> Vec<(Vec<[f64; 2]>, f64)> {
        self.cover.pieces()
    }

    /// The unit of the pieces' coordinates, metres (a circle's pieces are
    /// shared by every circle, scaled).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The world point the clipper's coordinates are relative to.
    pub fn origin(&self) -> [f64; 2] {
        self.origin
    }

    fn polygons(&self) -> &(MultiPolygon<f64>, f64) {
        self.polygons.get_or_init(|| {
            let roi = roi_polygon(self.roi).map_coords(|c| Coord { x: c.x - self.origin[0], y: c.y - self.origin[1] });
            let area = roi.unsigned_area();
            (roi, area)
        })
    }

    fn local(&self, quad: &[[f64; 2]; 4]) -> Polygon<f64> {
        ring(quad.iter().map(|p| [p[0] - self.origin[0], p[1] - self.origin[1]]))
    }

    /// World footprints in the coordinates of the [`convex_cover`](Self::convex_cover):
    /// metres from [`origin`](Self::origin) over [`scale`](Self::scale).
    pub fn local_quads(&self, footprints: &[[[f64; 2]; 4]]) -> Vec<[[f64; 2]; 4]> {
        let (o, k) = (self.origin, 1.0 / self.scale);
        footprints.iter().map(|f| f.map(|p| [(p[0] - o[0]) * k, (p[1] - o[1]) * k])).collect()
    }

    /// Area (m²) of the ROI inside the world quadrilateral `quad`.
    pub fn overlap(&self, quad: &[[f64; 2]; 4]) -> f64 {
        self.polygons().0.intersection(&MultiPolygon(vec![self.local(quad)])).unsigned_area()
    }

    /// `CR = Area(ROI ∩ ⋃ footprints) / Area(ROI)` (paper Sec. 5.2), computed
    /// as `1 − Area(ROI ∖ ⋃ footprints) / Area(ROI)` by subtracting each
    /// footprint from the ROI's convex pieces ([`ConvexCover`]): a fully
    /// covered ROI leaves no piece and a rate of exactly 1. Footprints must
    /// be convex with finite coordinates (validated ROIs, footprints below
    /// the horizon). Agrees with [`coverage_rate_boolean`](Self::coverage_rate_boolean)
    /// to 1e-9 (tests/coverage_rate.rs).
    pub fn coverage_rate(&self, footprints: &[[[f64; 2]; 4]]) -> f64 {
        // An unlimited budget is never spent.
        self.coverage_rate_within(footprints, &Budget::unlimited()).unwrap_or(0.0)
    }

    /// [`coverage_rate`](Self::coverage_rate) that asks `budget` first and
    /// every 64 footprints, so an abandoned request stops within a few
    /// microseconds.
    pub fn coverage_rate_within(&self, footprints: &[[[f64; 2]; 4]], budget: &Budget) -> Result<f64, Cancelled> {
        Ok((1.0 - self.uncovered_within(footprints, budget)?).clamp(0.0, 1.0))
    }

    /// The uncovered fraction `Area(ROI ∖ ⋃ footprints) / Area(ROI)`,
    /// exactly 0 when the footprints cover the ROI (what
    /// [`coverage_rate`](Self::coverage_rate) subtracts from 1, without
    /// the rounding of that subtraction).
    pub fn uncovered_within(&self, footprints: &[[[f64; 2]; 4]], budget: &Budget) -> Result<f64, Cancelled> {
        budget.check()?;
        let area = self.cover.area();
        if footprints.is_empty() || area <= 0.0 {
            return Ok(1.0);
        }
        Ok(self.cover.uncovered(&self.local_quads(footprints), || budget.check())? / area)
    }

    /// The coverage rate by geo's general boolean operations: the union of
    /// the footprints subtracted from the ROI, [`RATE_CHUNK`] footprints at
    /// a time. The oracle of [`coverage_rate`](Self::coverage_rate).
    pub fn coverage_rate_boolean(&self, footprints: &[[[f64; 2]; 4]]) -> f64 {
        let (roi, area) = self.polygons();
        if footprints.is_empty() || *area <= 0.0 {
            return 0.0;
        }
        let mut uncovered = roi.clone();
        for chunk in footprints.chunks(RATE_CHUNK) {
            let polys: Vec<Polygon<f64>> = chunk.iter().map(|f| self.local(f)).collect();
            uncovered = uncovered.difference(&geo::unary_union(&polys));
            if uncovered.0.is_empty() {
                break;
            }
        }
        (1.0 - uncovered.unsigned_area() / area).clamp(0.0, 1.0)
    }
}
