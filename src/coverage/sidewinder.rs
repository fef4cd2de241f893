//! Replanning sidewinder (RS), the paper's third baseline (Sec. 5.4, after
//! Shao et al. [31]).
//!
//! Our reading, for a platform that does not move during the scan:
//!
//! - Cells are tiles of the camera's nadir footprint size on the ground
//!   (`H` along the heading × `W` across it), axis-aligned with the body
//!   frame; a tile is observed by pointing the line of sight at its centre.
//! - The first grid is anchored at the ROI's centroid; its tiles are those
//!   that meet the uncovered area with positive area (clipping), visited
//!   row by row from the rear, rows alternating direction (sidewinder).
//! - After every commitment the observed footprint is subtracted from the
//!   uncovered area and the grid is rebuilt on what is left, anchored at the
//!   next tile of the previous tour (replanning). Before that, the origin is
//!   moved back along the sweep by up to half a tile, by golden-section
//!   search, to the smallest shift that leaves no uncovered area behind the
//!   new tile (a "taboo" tile that would have to be revisited).
//! - Tiles behind the origin are never planned again in that sweep; if the
//!   sweep ends with area still uncovered (taboo that no shift could avoid),
//!   a new sweep starts on the remainder. The loop ends when the ROI is
//!   covered, so RS is complete by construction, at the price of cells.

use super::flood_fill::roi_center;
use super::{Cell, Coverage, PlanError, PlanOptions, Scene};
use crate::budget::Cancelled;
use crate::geometry::{Orientation, Platform, ring, roi_polygon};
use geo::MapCoords;
use geo::{Area, BooleanOps, BoundingRect, Centroid, MultiPolygon, Polygon};

/// Uncovered area below this fraction of the ROI's area counts as covered:
/// the clipping's own rounding, far below anything a camera could see.
const DONE: f64 = 1e-12;

/// Shift weight: one tile of shift costs as much as `1/TABOO_WEIGHT` of a
/// tile's area left behind, so the search takes the smallest shift that
/// leaves nothing behind.
const TABOO_WEIGHT: f64 = 1e4;

/// Golden-section iterations: the shift is found to 0.5 · 0.618^24 ≈ 5e-6
/// of a tile.
const GOLDEN_ITERATIONS: usize = 24;

struct Tile {
    row: i64,
    center: [f64; 2],
    dir: f64,
}

struct Sweep<'a> {
    scene: &'a Scene,
    /// Tile size along the heading (`a`) and across it (`b`), metres.
    size: [f64; 2],
    /// Translation from world to the clipping frame (body-aligned offsets
    /// from the ROI's centre): small numbers keep the fixed-point grid fine.
    offset: [f64; 2],
    /// Asked once per row of every grid rebuild: a rebuild clips every
    /// tile of the remaining area's bounding box.
    budget: &'a crate::budget::Budget,
}

fn rect(c: [f64; 2], size: [f64; 2]) -> Polygon<f64> {
    let (ha, hb) = (size[0] / 2.0, size[1] / 2.0);
    ring([[c[0] - ha, c[1] - hb], [c[0] + ha, c[1] - hb], [c[0] + ha, c[1] + hb], [c[0] - ha, c[1] + hb]])
}

fn area(m: &MultiPolygon<f64>) -> f64 {
    m.unsigned_area()
}

impl Sweep<'_> {
    fn platform(&self) -> &Platform {
        self.scene.platform()
    }

    /// The orientation whose line of sight meets the ground at `c`
    /// (clipping frame).
    fn aim(&self, c: [f64; 2]) -> Orientation {
        let (pitch, roll) = self.platform().local_to_sphere([c[0] + self.offset[0], c[1] + self.offset[1]]);
        Orientation { pitch, roll }
    }

    /// Footprint of `o` in the clipping frame, `None` past the horizon.
    fn footprint(&self, o: Orientation) -> Option<MultiPolygon<f64>> {
        let quad = self.platform().footprint(self.scene.camera(), o)?;
        let pts = quad.map(|p| {
            let l = self.platform().to_local(p);
            [l[0] - self.offset[0], l[1] - self.offset[1]]
        });
        Some(MultiPolygon(vec![ring(pts)]))
    }

    /// Tiles of the grid through `origin` that meet `uncovered`, in sweep
    /// order. `start` = `Some(dir)`: the origin's row is run in direction
    /// `dir` (±1 along `b`) from the origin on, tiles behind it dropped;
    /// `None`: a fresh sweep from the rearmost row, first row eastward.
    fn tour(&self, uncovered: &MultiPolygon<f64>, origin: [f64; 2], start: Option<f64>) -> Result<Vec<Tile>, Cancelled> {
        let Some(bb) = uncovered.bounding_rect() else { return Ok(Vec::new()) };
        let [h, w] = self.size;
        let i0 = ((bb.min().x - origin[0]) / h - 0.5).floor() as i64;
        let i1 = ((bb.max().x - origin[0]) / h + 0.5).ceil() as i64;
        let j0 = ((bb.min().y - origin[1]) / w - 0.5).floor() as i64;
        let j1 = ((bb.max().y - origin[1]) / w + 0.5).ceil() as i64;
        let tile_area = h * w;
        // (row index, [(column index, tile centre)])
        type Row = (i64, Vec<(i64, [f64; 2])>);
        let mut rows: Vec<Row> = Vec::new();
        for i in i0.max(if start.is_some() { 0 } else { i64::MIN })..=i1 {
            self.budget.check()?;
            let mut row = Vec::new();
            for j in j0..=j1 {
                let c = [origin[0] + h * i as f64, origin[1] + w * j as f64];
                let t = rect(c, self.size);
                let tb = t.bounding_rect().expect("a tile has corners");
                if tb.max().x < bb.min().x || tb.min().x > bb.max().x || tb.max().y < bb.min().y || tb.min().y > bb.max().y {
                    continue;
                }
                if area(&uncovered.intersection(&MultiPolygon(vec![t]))) > 1e-12 * tile_area {
                    row.push((j, c));
                }
            }
            if !row.is_empty() {
                rows.push((i, row));
            }
        }
        let mut out = Vec::new();
        let first_dir = start.unwrap_or(1.0);
        for (k, (i, row)) in rows.into_iter().enumerate() {
            // Row direction alternates with the row index relative to the
            // origin's row (or the first row of a fresh sweep).
            let parity = if start.is_some() { i } else { k as i64 };
            let dir = if parity % 2 == 0 { first_dir } else { -first_dir };
            let mut row: Vec<_> = row.into_iter().filter(|(j, _)| !(start.is_some() && i == 0 && (*j as f64) * dir < 0.0)).collect();
            row.sort_by(|x, y| ((x.0 as f64) * dir).total_cmp(&((y.0 as f64) * dir)));
            out.extend(row.into_iter().map(|(_, center)| Tile { row: i, center, dir }));
        }
        Ok(out)
    }

    /// Uncovered area a tile at `c` in a row run in direction `dir` would
    /// leave behind it after its footprint is taken: everything of
    /// `uncovered` in earlier rows or earlier in this row.
    fn left_behind(&self, uncovered: &MultiPolygon<f64>, c: [f64; 2], dir: f64) -> f64 {
        let Some(bb) = uncovered.bounding_rect() else { return 0.0 };
        let [h, w] = self.size;
        let (lo_a, hi_b, lo_b) = (bb.min().x - 1.0, bb.max().y + 1.0, bb.min().y - 1.0);
        let rear = c[0] - h / 2.0;
        let mut behind = Vec::new();
        if rear > lo_a {
            behind.push(ring([[lo_a, lo_b], [rear, lo_b], [rear, hi_b], [lo_a, hi_b]]));
        }
        let edge = c[1] - dir * w / 2.0;
        let far = if dir > 0.0 { lo_b } else { hi_b };
        if (edge - far) * dir > 0.0 {
            let (b0, b1) = if dir > 0.0 { (far, edge) } else { (edge, far) };
            behind.push(ring([[rear, b0], [rear + h, b0], [rear + h, b1], [rear, b1]]));
        }
        if behind.is_empty() {
            return 0.0;
        }
        let mut left = uncovered.intersection(&MultiPolygon(behind));
        if let Some(fp) = self.footprint(self.aim(c)) {
            left = left.difference(&fp);
        }
        area(&left)
    }
}

fn nadir_footprint(scene: &Scene) -> Result<[[f64; 2]; 4], PlanError> {
    scene.platform().footprint(scene.camera(), Orientation { pitch: 0.0, roll: 0.0 }).ok_or_else(|| {
        crate::field::Invalid::says(crate::field::Field::Camera(None), "the nadir footprint is unbounded (field of view too wide)").into()
    })
}

/// The ROI's area over one nadir tile's: about the number of stares the
/// replanning sidewinder makes (fewer where off-nadir footprints outgrow
/// their tiles).
pub fn nadir_tiles(scene: &Scene) -> Result<f64, PlanError> {
    let nadir = nadir_footprint(scene)?;
    let tile = crate::geometry::ring(nadir).unsigned_area();
    Ok(scene.roi().area() / tile)
}

pub(crate) fn plan(scene: &Scene, opts: &PlanOptions, budget: &crate::budget::Budget) -> Result<Coverage, PlanError> {
    let platform = scene.platform();
    let nadir = nadir_footprint(scene)?;
    let local: Vec<[f64; 2]> = nadir.iter().map(|&p| platform.to_local(p)).collect();
    let extent =
        |k: usize| local.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max) - local.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
    let center = platform.to_local(roi_center(scene));
    let sweep = Sweep { scene, size: [extent(0), extent(1)], offset: center, budget };
    let mut uncovered = roi_polygon(scene.roi()).map_coords(|c| {
        let l = platform.to_local([c.x, c.y]);
        geo::Coord { x: l[0] - center[0], y: l[1] - center[1] }
    });
    let done = DONE * area(&uncovered);
    let tile_area = sweep.size[0] * sweep.size[1];
    let mut cells: Vec<Cell> = Vec::new();
    let mut zone = 0usize;
    while area(&uncovered) > done {
        budget.check()?;
        let Some(centroid) = uncovered.centroid() else { break };
        let mut tour = sweep.tour(&uncovered, [centroid.x(), centroid.y()], None)?;
        if tour.is_empty() {
            break;
        }
        // Row numbers of a fresh grid are its own; a new sweep opens a new zone.
        if !cells.is_empty() {
            zone += 1;
        }
        let mut last_row: Option<i64> = None;
        loop {
            // Each stare clips the uncovered area and searches a shift.
            budget.check()?;
            let tile = &tour[0];
            if last_row.is_some_and(|r| r != tile.row) {
                zone += 1;
            }
            let o = sweep.aim(tile.center);
            if cells.len() >= opts.max_cells {
                return Err(PlanError::TooManyCells { limit: opts.max_cells });
            }
            cells.push(Cell { orientation: o, zone });
            if let Some(fp) = sweep.footprint(o) {
                uncovered = uncovered.difference(&fp);
            }
            if area(&uncovered) <= done || tour.len() < 2 {
                break;
            }
            let next = &tour[1];
            let same_row = next.row == tile.row;
            // Move the next origin back along the sweep: within a row
            // against its direction, at a new row towards the rows behind.
            let back = if same_row { [0.0, -next.dir] } else { [-1.0, 0.0] };
            let half = if same_row { sweep.size[1] / 2.0 } else { sweep.size[0] / 2.0 };
            let at = |s: f64| [next.center[0] + back[0] * s, next.center[1] + back[1] * s];
            let shift = crate::numerics::golden_section(
                |s| s / half + TABOO_WEIGHT * sweep.left_behind(&uncovered, at(s), next.dir) / tile_area,
                0.0,
                half,
                GOLDEN_ITERATIONS,
            );
            tour = sweep.tour(&uncovered, at(shift), Some(next.dir))?;
            // The rebuilt grid numbers rows from the origin's: the tile just
            // committed was in its row 0 or in the row before.
            last_row = Some(if same_row { 0 } else { -1 });
            if tour.is_empty() {
                break;
            }
        }
    }
    Ok(Coverage { zones: if cells.is_empty() { 0 } else { zone + 1 }, cells })
}
