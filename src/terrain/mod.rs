//! Terrains: height fields the ground may follow instead of the paper's
//! plane (its assumption f). This module holds the model and its readers;
//! it does no I/O (a GeoTIFF arrives as bytes).
//!
//! The surface is the one `docs/geometry.md` ("Terrain") fixes: heights at
//! sample points on a regular longitude–latitude grid, each grid cell of
//! four samples split along its south-west to north-east diagonal into two
//! planar triangles; a sample with no data leaves its cells undefined.

pub mod cover;
mod enu;
pub mod geotiff;
pub mod scan;
pub mod seen;
pub mod surface;

pub use cover::{Frustum, RoiMesh};
pub use enu::EnuFrame;
pub use geotiff::{DemLimits, GeoTiffError, decode};
pub use seen::{Seen, SeenError, seen};
pub use surface::{HeightGrid, MapFrame, Surface, SurfaceError};

/// A digital elevation model on a regular WGS84 grid, north-up.
#[derive(Debug, Clone, PartialEq)]
pub struct Dem {
    /// Samples per row (west to east).
    pub width: usize,
    /// Rows (north to south).
    pub height: usize,
    /// Longitude and latitude of the first sample (the north-west one), degrees.
    pub origin_deg: [f64; 2],
    /// Spacing of the samples in longitude and latitude, degrees, both > 0
    /// (rows go south).
    pub spacing_deg: [f64; 2],
    /// The file's no-data value, if it names one.
    pub nodata: Option<f64>,
    /// Heights, metres on the file's datum, row by row from the north;
    /// `NaN` where there is no data.
    pub heights: Vec<f32>,
}

impl Dem {
    /// `[west, south, east, north]` of the sample points, degrees: where the
    /// surface is defined (half a pixel inside GDAL's extent for a
    /// PixelIsArea file).
    pub fn bounds_deg(&self) -> [f64; 4] {
        let [west, north] = self.origin_deg;
        let east = west + (self.width.saturating_sub(1)) as f64 * self.spacing_deg[0];
        let south = north - (self.height.saturating_sub(1)) as f64 * self.spacing_deg[1];
        [west, south, east, north]
    }

    /// The lowest and highest height with data, or `None` when no sample has any.
    pub fn height_range_m(&self) -> Option<[f64; 2]> {
        let mut range: Option<[f64; 2]> = None;
        for &h in self.heights.iter().filter(|h| h.is_finite()) {
            let h = f64::from(h);
            range = Some(range.map_or([h, h], |[lo, hi]| [lo.min(h), hi.max(h)]));
        }
        range
    }

    /// The height at sample `(column, row)`, `None` outside or without data.
    pub fn sample(&self, column: usize, row: usize) -> Option<f64> {
        if column >= self.width || row >= self.height {
            return None;
        }
        let h = self.heights[row * self.width + column];
        h.is_finite().then_some(f64::from(h))
    }

    /// Bytes the decoded grid holds.
    pub fn grid_bytes(&self) -> usize {
        self.heights.len() * std::mem::size_of::<f32>()
    }
}
