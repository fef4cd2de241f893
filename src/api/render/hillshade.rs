//! The terrain under a picture of a plan: a hillshade on a grid of the
//! picture's ground, lit from the north-west 45° up (the cartographers'
//! default), in a few grey levels merged into runs so that the picture
//! stays small.

use crate::terrain::Surface;

/// Shade cells across the picture.
const COLUMNS: usize = 90;
/// Most rows (a picture much taller than wide).
const MAX_ROWS: usize = 270;
/// Grey levels of the shade.
const LEVELS: f64 = 16.0;
/// The light in ENU (east, north, up): azimuth 315°, elevation 45°.
const LIGHT: [f64; 3] = [-0.5, 0.5, std::f64::consts::FRAC_1_SQRT_2];

/// Lambertian brightness in `[0, 1]` of ground whose height rises by
/// `dzdx` per metre east and `dzdy` per metre north.
pub(super) fn brightness(dzdx: f64, dzdy: f64) -> f64 {
    let n = [-dzdx, -dzdy, 1.0];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    ((n[0] * LIGHT[0] + n[1] * LIGHT[1] + n[2] * LIGHT[2]) / len).max(0.0)
}

/// One run of shade: ENU `[west, south]` and `[east, north]` corners and
/// its grey (0 black, 255 white).
pub(super) struct Run {
    pub lo: [f64; 2],
    pub hi: [f64; 2],
    pub grey: u8,
}

/// The shade over the ENU box `[lo, hi]` (x east, y north) where the
/// surface has heights; `z` is a height about the ground's, to place ENU
/// points on the map.
pub(super) fn runs(surface: &Surface, lo: [f64; 2], hi: [f64; 2], z: f64) -> Vec<Run> {
    let cell = (hi[0] - lo[0]) / COLUMNS as f64;
    if cell.is_nan() || cell <= 0.0 {
        return vec![];
    }
    let rows = (((hi[1] - lo[1]) / cell).ceil() as usize).clamp(1, MAX_ROWS);
    // Heights at the cell centres, one more cell all round for the slopes.
    let (nx, ny) = (COLUMNS + 2, rows + 2);
    let mut h = vec![None; nx * ny];
    for j in 0..ny {
        for i in 0..nx {
            let q = [lo[0] + (i as f64 - 0.5) * cell, lo[1] + (j as f64 - 0.5) * cell, z];
            h[j * nx + i] = surface.height_at(surface.unlift(q).0);
        }
    }
    let at = |i: usize, j: usize| h[j * nx + i];
    // A slope by central differences, one-sided at the grid's edge.
    let slope = |a: Option<f64>, c: Option<f64>, b: Option<f64>| match (a, c, b) {
        (Some(a), _, Some(b)) => (b - a) / (2.0 * cell),
        (None, Some(c), Some(b)) => (b - c) / cell,
        (Some(a), Some(c), None) => (c - a) / cell,
        _ => 0.0,
    };
    let mut out = Vec::new();
    for j in 1..=rows {
        let mut run: Option<(usize, u8)> = None;
        for i in 1..=COLUMNS + 1 {
            let grey = (i <= COLUMNS).then(|| at(i, j)).flatten().map(|c| {
                let dzdx = slope(at(i - 1, j), Some(c), at(i + 1, j));
                let dzdy = slope(at(i, j - 1), Some(c), at(i, j + 1));
                let level = (brightness(dzdx, dzdy) * (LEVELS - 1.0)).round() / (LEVELS - 1.0);
                (60.0 + 180.0 * level) as u8
            });
            if let Some((start, g)) = run
                && grey != Some(g)
            {
                let y = lo[1] + (j - 1) as f64 * cell;
                out.push(Run { lo: [lo[0] + (start - 1) as f64 * cell, y], hi: [lo[0] + (i - 1) as f64 * cell, y + cell], grey: g });
                run = None;
            }
            if run.is_none() {
                run = grey.map(|g| (i, g));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{brightness, runs};
    use crate::terrain::{HeightGrid, MapFrame, Surface};
    use std::sync::Arc;

    #[test]
    fn a_north_south_ridge_is_lit_on_its_west_flank() {
        // 100 m high about x = 500, on a 10 m grid over 1 km square.
        let rows: Vec<Vec<f64>> =
            (0..=100).map(|_| (0..=100).map(|i| 100.0 * (-((f64::from(i) * 10.0 - 500.0) / 100.0).powi(2)).exp()).collect()).collect();
        let s = Surface::new(Arc::new(HeightGrid::new([0.0, 0.0], [10.0, 10.0], &rows).unwrap()), MapFrame::Local);
        let shade = runs(&s, [0.0, 0.0], [1000.0, 1000.0], 0.0);
        assert!(!shade.is_empty());
        // Every run lies within the box, rows tile it without overlap.
        for r in &shade {
            assert!(r.lo[0] >= -1e-9 && r.hi[0] <= 1000.0 + 1e-9 && r.lo[0] < r.hi[0] && r.lo[1] < r.hi[1]);
        }
        // The mean grey of the runs over x, one a row.
        let mean = |x: f64| {
            let g: Vec<f64> = shade.iter().filter(|r| r.lo[0] <= x && x < r.hi[0]).map(|r| f64::from(r.grey)).collect();
            assert!(g.len() > 50, "{} rows over x = {x}", g.len());
            g.iter().sum::<f64>() / g.len() as f64
        };
        let (west, east, plain) = (mean(430.0), mean(570.0), mean(100.0));
        assert!(west > plain && plain > east, "west flank {west}, plain {plain}, east flank {east}");
    }

    #[test]
    fn slopes_facing_the_light_are_brighter() {
        let flat = brightness(0.0, 0.0);
        // Rising to the south-east faces north-west, towards the light.
        let towards = brightness(0.5, -0.5);
        let away = brightness(-0.5, 0.5);
        assert!(towards > flat && flat > away, "{towards} {flat} {away}");
        assert!((flat - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        // A cliff facing away is black, not negative.
        assert_eq!(brightness(-100.0, 100.0), 0.0);
    }
}
