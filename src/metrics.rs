//! Plan metrics (paper Sec. 5.2): coverage rate by exact polygon clipping
//! and the cell count.

use crate::budget::{Budget, Cancelled};
use crate::coverage::{Coverage, Scene};
use crate::geometry::Roi;

pub use crate::geometry::{CIRCLE_SEGMENTS, RoiClipper, ring, roi_polygon};

/// Footprints of every cell of `cov`, as world polygons. Cells whose
/// footprint is unbounded are left out (planners never return such cells).
pub fn footprints(scene: &Scene, cov: &Coverage) -> Vec<[[f64; 2]; 4]> {
    cov.cells.iter().filter_map(|c| scene.footprint(c.orientation)).collect()
}

/// Coverage rate `CR = Area(ROI ∩ ⋃ footprints) / Area(ROI)` by exact
/// clipping (Sec. 5.2), computed as `1 − Area(ROI ∖ ⋃ footprints) / Area(ROI)`.
/// Coordinates are finite by construction: ROIs are
/// validated and footprints with a corner at the horizon are never formed.
pub fn coverage_rate(scene: &Scene, cov: &Coverage) -> f64 {
    coverage_rate_of(scene.roi(), &footprints(scene, cov))
}

/// [`coverage_rate_of`] that gives up when `budget` runs out (see
/// [`RoiClipper::coverage_rate_within`]).
pub fn coverage_rate_within(roi: &Roi, footprints: &[[[f64; 2]; 4]], budget: &Budget) -> Result<f64, Cancelled> {
    RoiClipper::new(roi).coverage_rate_within(footprints, budget)
}

/// [`coverage_rate`] for explicit footprints.
pub fn coverage_rate_of(roi: &Roi, footprints: &[[[f64; 2]; 4]]) -> f64 {
    RoiClipper::new(roi).coverage_rate(footprints)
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
