//! Plan metrics (paper Sec. 5.2): coverage rate by exact polygon clipping
//! and the cell count.

use crate::coverage::{Coverage, Scene};
use crate::geometry::Roi;
use geo::{Area, BooleanOps, Coord, LineString, MultiPolygon, Polygon};

/// Vertices of the polygon that stands in for a circle ROI when clipping. It
/// is circumscribed (it contains the circle), so a coverage rate measured
/// against it never flatters the plan.
pub const CIRCLE_SEGMENTS: usize = 1024;

fn ring(points: impl IntoIterator<Item = [f64; 2]>) -> Polygon<f64> {
    let mut cs: Vec<Coord<f64>> = points.into_iter().map(|p| Coord { x: p[0], y: p[1] }).collect();
    cs.push(cs[0]);
    Polygon::new(LineString(cs), vec![])
}

/// The ROI as a counter-clockwise polygon (a circle as its circumscribed
/// [`CIRCLE_SEGMENTS`]-gon).
pub fn roi_polygon(roi: &Roi) -> Polygon<f64> {
    match roi {
        Roi::Polygon { vertices } => ring(vertices.iter().copied()),
        Roi::Circle { center, radius } => {
            let n = CIRCLE_SEGMENTS;
            let rv = radius / (std::f64::consts::PI / n as f64).cos();
            ring((0..n).map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                [center[0] + rv * a.cos(), center[1] + rv * a.sin()]
            }))
        }
    }
}

/// Footprints of every cell of `cov`, as world polygons. Cells whose
/// footprint is unbounded are left out (planners never return such cells).
pub fn footprints(scene: &Scene, cov: &Coverage) -> Vec<[[f64; 2]; 4]> {
    cov.cells.iter().filter_map(|c| scene.platform().footprint(scene.camera(), c.orientation)).collect()
}

/// Coverage rate `CR = Area(ROI ∩ ⋃ footprints) / Area(ROI)` by exact
/// clipping (Sec. 5.2), computed as `1 − Area(ROI ∖ ⋃ footprints) / Area(ROI)`.
/// Coordinates are finite by construction: ROIs are
/// validated and footprints with a corner at the horizon are never formed.
pub fn coverage_rate(scene: &Scene, cov: &Coverage) -> f64 {
    coverage_rate_of(scene.roi(), &footprints(scene, cov))
}

/// [`coverage_rate`] for explicit footprints.
pub fn coverage_rate_of(roi: &Roi, footprints: &[[[f64; 2]; 4]]) -> f64 {
    let roi_poly = roi_polygon(roi);
    let area = roi_poly.unsigned_area();
    if footprints.is_empty() || area <= 0.0 {
        return 0.0;
    }
    // Clip around the ROI's own first vertex: the boolean ops work in a
    // fixed-point grid scaled to the inputs' extent, so far-away origins
    // would cost precision.
    let o = roi_poly.exterior().0[0];
    let shift = |p: [f64; 2]| [p[0] - o.x, p[1] - o.y];
    let roi_local =
        MultiPolygon(vec![ring(roi_poly.exterior().0[..roi_poly.exterior().0.len() - 1].iter().map(|c| [c.x - o.x, c.y - o.y]))]);
    let polys: Vec<Polygon<f64>> = footprints.iter().map(|f| ring(f.iter().map(|&p| shift(p)))).collect();
    let union = geo::unary_union(&polys);
    // Measure what is left uncovered rather than what is covered: a fully
    // covered ROI then leaves an empty difference and a rate of exactly 1,
    // instead of the fixed-point grid's rounding of the whole area.
    let uncovered = roi_local.difference(&union).unsigned_area();
    (1.0 - uncovered / area).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_covered_square() {
        let roi = Roi::Polygon { vertices: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]] };
        let fp = [[[1.0, -1.0], [3.0, -1.0], [3.0, 3.0], [1.0, 3.0]]];
        assert!((coverage_rate_of(&roi, &fp) - 0.5).abs() < 1e-12);
        let two = [fp[0], [[-1.0, -1.0], [1.5, -1.0], [1.5, 1.0], [-1.0, 1.0]]];
        assert!((coverage_rate_of(&roi, &two) - 0.75).abs() < 1e-12);
        assert_eq!(coverage_rate_of(&roi, &[]), 0.0);
    }

    #[test]
    fn a_square_inscribed_in_the_circle_does_not_cover_it() {
        let roi = Roi::Circle { center: [10.0, 10.0], radius: 1.0 };
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let fp = [[[10.0 - s, 10.0 - s], [10.0 + s, 10.0 - s], [10.0 + s, 10.0 + s], [10.0 - s, 10.0 + s]]];
        let cr = coverage_rate_of(&roi, &fp);
        assert!((cr - 2.0 / std::f64::consts::PI).abs() < 1e-4, "{cr}");
        let big = [[[8.0, 8.0], [12.0, 8.0], [12.0, 12.0], [8.0, 12.0]]];
        let cr = coverage_rate_of(&roi, &big);
        assert!((cr - 1.0).abs() < 1e-12, "{cr}");
    }
}
