//! The terrain surface the planner works on: a height grid in map
//! coordinates (longitude and latitude for a DEM, local metres for an
//! inline grid), its triangles, and where its points are in the local ENU
//! frame of the platform (docs/geometry.md, "Terrain").

use super::Dem;
use super::enu::EnuFrame;
use std::sync::Arc;

mod walk;

/// Mean earth radius for the chord's sag below a geodetic line, metres.
const EARTH_RADIUS_M: f64 = 6_371_000.0;

/// How map coordinates are placed in the local ENU frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MapFrame {
    /// Map coordinates are ENU metres already (an inline grid).
    Local,
    /// Map coordinates are `[lon, lat]` degrees on WGS84, placed in the ENU
    /// frame at `origin_deg` (height 0) exactly, through ECEF.
    Geodetic {
        /// `[lon, lat]` of the frame's origin, degrees.
        origin_deg: [f64; 2],
    },
}

/// A height field on a regular grid, rows from south to north, each grid
/// cell split along its south-west to north-east diagonal into two planar
/// triangles. A `NaN` sample leaves its cells undefined. Shared between
/// requests (a decoded DEM is cached as one).
#[derive(Debug, Clone, PartialEq)]
pub struct HeightGrid {
    /// Map coordinates of the south-west sample.
    origin: [f64; 2],
    /// Sample spacing in map units, both > 0.
    spacing: [f64; 2],
    /// Samples per row.
    nx: usize,
    /// Rows.
    ny: usize,
    /// Heights, metres, row by row from the south.
    heights: Vec<f32>,
    /// Lowest and highest sample with data.
    range: [f64; 2],
}

/// A height grid placed in the platform's ENU frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    grid: Arc<HeightGrid>,
    frame: MapFrame,
    /// The ENU frame of a geodetic map.
    enu: Option<EnuFrame>,
}

/// Why a surface cannot be made from a grid.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SurfaceError {
    /// Fewer than two rows or columns.
    #[error("a terrain grid needs at least 2 × 2 samples")]
    TooSmall,
    /// Rows of different lengths.
    #[error("row {0} has {1} samples where row 0 has {2}")]
    Ragged(usize, usize, usize),
    /// Non-finite or non-positive spacing or origin.
    #[error("spacing must be finite and > 0, the origin finite")]
    BadSpacing,
    /// No sample with data.
    #[error("no sample has a height")]
    Empty,
}

impl HeightGrid {
    /// A grid of `rows` (south to north, each west to east) from `origin`,
    /// `spacing` map units apart; a non-finite height has no data.
    pub fn new(origin: [f64; 2], spacing: [f64; 2], rows: &[Vec<f64>]) -> Result<Self, SurfaceError> {
        let ny = rows.len();
        let nx = rows.first().map_or(0, Vec::len);
        if nx < 2 || ny < 2 {
            return Err(SurfaceError::TooSmall);
        }
        if let Some((j, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != nx) {
            return Err(SurfaceError::Ragged(j, r.len(), nx));
        }
        let heights = rows.iter().flatten().map(|&h| if h.is_finite() { h as f32 } else { f32::NAN }).collect();
        Self::from_parts(origin, spacing, nx, ny, heights)
    }

    /// The grid of a DEM, in longitude and latitude.
    pub fn from_dem(dem: &Dem) -> Result<Self, SurfaceError> {
        let [west, south, _, _] = dem.bounds_deg();
        let mut heights = Vec::with_capacity(dem.heights.len());
        for row in dem.heights.chunks(dem.width.max(1)).rev() {
            heights.extend_from_slice(row);
        }
        Self::from_parts([west, south], dem.spacing_deg, dem.width, dem.height, heights)
    }

    fn from_parts(origin: [f64; 2], spacing: [f64; 2], nx: usize, ny: usize, heights: Vec<f32>) -> Result<Self, SurfaceError> {
        if nx < 2 || ny < 2 {
            return Err(SurfaceError::TooSmall);
        }
        if !(origin.iter().all(|v| v.is_finite()) && spacing.iter().all(|s| s.is_finite() && *s > 0.0)) {
            return Err(SurfaceError::BadSpacing);
        }
        let mut range: Option<[f64; 2]> = None;
        for &h in heights.iter().filter(|h| h.is_finite()) {
            let h = f64::from(h);
            range = Some(range.map_or([h, h], |[lo, hi]| [lo.min(h), hi.max(h)]));
        }
        let range = range.ok_or(SurfaceError::Empty)?;
        Ok(HeightGrid { origin, spacing, nx, ny, heights, range })
    }

    /// Bytes the heights hold.
    pub fn bytes(&self) -> usize {
        self.heights.len() * std::mem::size_of::<f32>()
    }

    /// `[west, south, east, north]` of the samples, map units.
    pub fn bounds(&self) -> [f64; 4] {
        let [x0, y0] = self.origin;
        [x0, y0, x0 + (self.nx - 1) as f64 * self.spacing[0], y0 + (self.ny - 1) as f64 * self.spacing[1]]
    }
}

impl Surface {
    /// `grid` placed in ENU by `frame`.
    pub fn new(grid: Arc<HeightGrid>, frame: MapFrame) -> Self {
        let enu = match frame {
            MapFrame::Local => None,
            MapFrame::Geodetic { origin_deg } => Some(EnuFrame::new(origin_deg)),
        };
        Surface { grid, frame, enu }
    }

    /// The ENU frame of a geodetic map (`None` for local metres).
    pub fn enu_frame(&self) -> Option<EnuFrame> {
        self.enu
    }

    /// How map coordinates are placed in ENU.
    pub fn frame(&self) -> MapFrame {
        self.frame
    }

    /// Lowest and highest height with data, metres.
    pub fn height_range(&self) -> [f64; 2] {
        self.grid.range
    }

    /// Sample spacing in map units.
    pub fn spacing(&self) -> [f64; 2] {
        self.grid.spacing
    }

    /// `[west, south, east, north]` of the samples, map units.
    pub fn bounds(&self) -> [f64; 4] {
        self.grid.bounds()
    }

    /// The sample spacing in metres on the ground, roughly (the smaller axis).
    pub fn spacing_m(&self) -> f64 {
        match self.frame {
            MapFrame::Local => self.grid.spacing[0].min(self.grid.spacing[1]),
            MapFrame::Geodetic { .. } => {
                let lat = (self.grid.origin[1] + self.bounds()[3]) / 2.0;
                let m = EARTH_RADIUS_M * std::f64::consts::PI / 180.0;
                (self.grid.spacing[0] * m * lat.to_radians().cos()).min(self.grid.spacing[1] * m)
            }
        }
    }

    fn sample(&self, i: usize, j: usize) -> f64 {
        f64::from(self.grid.heights[j * self.grid.nx + i])
    }

    /// Grid coordinates (fractional column and row) of a map point.
    pub fn grid_coords(&self, p: [f64; 2]) -> [f64; 2] {
        [(p[0] - self.grid.origin[0]) / self.grid.spacing[0], (p[1] - self.grid.origin[1]) / self.grid.spacing[1]]
    }

    /// The map point at grid coordinates `g`.
    pub fn map_point(&self, g: [f64; 2]) -> [f64; 2] {
        [self.grid.origin[0] + g[0] * self.grid.spacing[0], self.grid.origin[1] + g[1] * self.grid.spacing[1]]
    }

    /// The surface's height at map point `p`, on its triangle; `None`
    /// outside the grid or on an undefined cell.
    pub fn height_at(&self, p: [f64; 2]) -> Option<f64> {
        self.height_at_grid(self.grid_coords(p))
    }

    /// [`Surface::height_at`] in grid coordinates.
    pub fn height_at_grid(&self, [u, v]: [f64; 2]) -> Option<f64> {
        // A point on the last row or column belongs to the cell before it.
        let tol = 1e-9;
        if !(u >= -tol && v >= -tol && u <= (self.grid.nx - 1) as f64 + tol && v <= (self.grid.ny - 1) as f64 + tol) {
            return None;
        }
        let i = (u.floor().max(0.0) as usize).min(self.grid.nx - 2);
        let j = (v.floor().max(0.0) as usize).min(self.grid.ny - 2);
        let (fu, fv) = ((u - i as f64).clamp(0.0, 1.0), (v - j as f64).clamp(0.0, 1.0));
        let (h00, h11) = (self.sample(i, j), self.sample(i + 1, j + 1));
        let h = if fu >= fv {
            // The south-east triangle: (0,0), (1,0), (1,1).
            let h10 = self.sample(i + 1, j);
            h00 + fu * (h10 - h00) + fv * (h11 - h10)
        } else {
            // The north-west triangle: (0,0), (1,1), (0,1).
            let h01 = self.sample(i, j + 1);
            h00 + fv * (h01 - h00) + fu * (h11 - h01)
        };
        h.is_finite().then_some(h)
    }

    /// The ENU position of the map point `p` at height `h`.
    pub fn lift(&self, p: [f64; 2], h: f64) -> [f64; 3] {
        match &self.enu {
            None => [p[0], p[1], h],
            Some(f) => f.enu_of(p, h),
        }
    }

    /// The map point and height of the ENU position `q`.
    pub fn unlift(&self, q: [f64; 3]) -> ([f64; 2], f64) {
        match &self.enu {
            None => ([q[0], q[1]], q[2]),
            Some(f) => f.geodetic_of(q),
        }
    }

    /// The surface point (map point, height) under the map point `p`.
    pub fn ground(&self, p: [f64; 2]) -> Option<[f64; 3]> {
        self.height_at(p).map(|h| self.lift(p, h))
    }

    /// The triangles of the cells whose grid coordinates overlap `[u0, v0]
    /// – [u1, v1]`, each as three grid-coordinate corners, counter-clockwise,
    /// with their heights; undefined cells left out.
    pub fn triangles(&self, lo: [f64; 2], hi: [f64; 2]) -> impl Iterator<Item = [([f64; 2], f64); 3]> + '_ {
        let clamp = |x: f64, n: usize| (x.max(0.0) as usize).min(n - 2);
        let (i0, i1) = (clamp(lo[0].floor(), self.grid.nx), clamp(hi[0].floor(), self.grid.nx));
        let (j0, j1) = (clamp(lo[1].floor(), self.grid.ny), clamp(hi[1].floor(), self.grid.ny));
        (j0..=j1).flat_map(move |j| (i0..=i1).map(move |i| (i, j))).flat_map(move |(i, j)| {
            let c = |di: usize, dj: usize| ([(i + di) as f64, (j + dj) as f64], self.sample(i + di, j + dj));
            let (p00, p10, p11, p01) = (c(0, 0), c(1, 0), c(1, 1), c(0, 1));
            [[p00, p10, p11], [p00, p11, p01]].into_iter().filter(|t| t.iter().all(|(_, h)| h.is_finite()))
        })
    }

    /// The grid nodes with data inside `[lo, hi]` (grid coordinates), as
    /// map points with their heights.
    pub fn nodes(&self, lo: [f64; 2], hi: [f64; 2]) -> impl Iterator<Item = ([f64; 2], f64)> + '_ {
        let (i0, i1) = ((lo[0].ceil().max(0.0)) as usize, (hi[0].floor().min((self.grid.nx - 1) as f64)).max(-1.0));
        let (j0, j1) = ((lo[1].ceil().max(0.0)) as usize, (hi[1].floor().min((self.grid.ny - 1) as f64)).max(-1.0));
        let (i1, j1) = (i1 as i64, j1 as i64);
        (j0 as i64..=j1).flat_map(move |j| (i0 as i64..=i1).map(move |i| (i as usize, j as usize))).filter_map(move |(i, j)| {
            let h = self.sample(i, j);
            h.is_finite().then(|| (self.map_point([i as f64, j as f64]), h))
        })
    }

    /// Whether the open segment from the ENU point `from` to the surface
    /// point (map `p`, height `h`) passes more than `depth` metres below
    /// the surface. `top` is a height no surface point on the way
    /// exceeds: only below it can the segment pass under the surface.
    pub fn passes_below(&self, from: [f64; 3], p: [f64; 2], h: f64, top: f64, depth: f64) -> bool {
        let to = self.lift(p, h);
        let s0 = if from[2] > top { ((from[2] - top) / (from[2] - to[2])).clamp(0.0, 1.0) } else { 0.0 };
        let start = lerp3(from, to, s0);
        let mut below = false;
        // The end's map point is known: one conversion fewer per point.
        self.march_between((start, self.unlift(start)), (to, (p, h)), |w, _, gap| {
            // The end is the point itself, where the gap is 0.
            below = w < 1.0 - 1e-9 && gap > depth;
            !below
        });
        below
    }

    /// The first surface point on the ray from `from` along `dir` (ENU),
    /// within `max_range` metres: its map point and height.
    pub fn ray_hit(&self, from: [f64; 3], dir: [f64; 3], max_range: f64) -> Option<([f64; 2], f64)> {
        let [lo, hi] = self.grid.range;
        let norm = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
        if !(dir[2] < 0.0 && norm > 0.0) {
            return None;
        }
        let dir = [dir[0] / norm, dir[1] / norm, dir[2] / norm];
        let along = |z: f64| ((from[2] - z) / -dir[2]).clamp(0.0, max_range);
        // The curvature lowers the surface in ENU: the ray meets it no
        // later than where it passes its lowest height less that drop.
        let far = along(lo - max_range * max_range / (2.0 * EARTH_RADIUS_M) - 1.0);
        let near = along(hi);
        let at = |s: f64| [from[0] + s * dir[0], from[1] + s * dir[1], from[2] + s * dir[2]];
        let mut last: Option<([f64; 2], f64)> = None;
        let mut hit = None;
        self.march(at(near), at(far), |_, m, gap| {
            if gap >= 0.0 {
                // Both the ray and the surface are straight between crossings.
                hit = Some(match last {
                    Some((m0, g0)) if g0 < 0.0 => {
                        let f = g0 / (g0 - gap);
                        [m0[0] + f * (m[0] - m0[0]), m0[1] + f * (m[1] - m0[1])]
                    }
                    _ => m,
                });
                return false;
            }
            last = gap.is_finite().then_some((m, gap));
            true
        });
        let m = hit?;
        self.height_at(m).map(|h| (m, h))
    }

    /// Walk the ENU segment `a → b` over the map, calling `visit(w, map
    /// point, gap)` at its ends and at every grid crossing in between
    /// (`w` the fraction along it, `gap` the surface's height above the
    /// segment there; `NaN` off the surface) until it returns `false`.
    /// Between two crossings both are straight, so their gap is linear.
    fn march(&self, a: [f64; 3], b: [f64; 3], visit: impl FnMut(f64, [f64; 2], f64) -> bool) {
        self.march_between((a, self.unlift(a)), (b, self.unlift(b)), visit);
    }

    /// [`Surface::march`] with the ends' map points and heights given.
    fn march_between(
        &self,
        (a, (ma, ha)): ([f64; 3], ([f64; 2], f64)),
        (b, (mb, hb)): ([f64; 3], ([f64; 2], f64)),
        mut visit: impl FnMut(f64, [f64; 2], f64) -> bool,
    ) {
        // A straight ENU chord runs below the geodetic line over the same
        // ground by w(1 − w) L² / 2R.
        let sag = match self.frame {
            MapFrame::Local => 0.0,
            MapFrame::Geodetic { .. } => ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)) / (2.0 * EARTH_RADIUS_M),
        };
        self.each_crossing(ma, mb, |w| {
            let m = [ma[0] + w * (mb[0] - ma[0]), ma[1] + w * (mb[1] - ma[1])];
            let seg = ha + w * (hb - ha) - w * (1.0 - w) * sag;
            let gap = self.height_at(m).map_or(f64::NAN, |h| h - seg);
            visit(w, m, gap)
        });
    }
}

fn lerp3(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])]
}
