//! The ROI's convex pieces cut along a grid of tiles, so that each of many
//! footprints is subtracted only from the pieces near it.

use super::{Buffers, ConvexCover, Quad, Work, area, split, subtract};
use crate::geometry::planar::bbox;
use std::borrow::Cow;

/// Footprints at which the pieces are first cut along a grid: below it,
/// subtracting each from all the pieces costs about the same or less (a
/// paper-sized plan has 6–15; at 100 footprints, squat ones took 64 µs
/// without the grid and 90 µs with it, long thin ones 157 µs and 107 µs).
pub(super) const GRID_MIN_QUADS: usize = 128;

/// The ROI's pieces cut along a grid of square tiles, each tile holding
/// its own: a footprint is then subtracted only from the pieces of the
/// tiles it meets, so the work grows with the footprints rather than with
/// footprints times the pieces of the whole ROI, and a long thin footprint
/// cuts its neighbours' pieces where it crosses them, not along the ROI's
/// whole length.
pub(super) struct Grid {
    lo: [f64; 2],
    side: f64,
    cols: usize,
    rows: usize,
}

impl Grid {
    /// A grid for subtracting `quads` from `cover` (none for few
    /// footprints). The tile's side is the median footprint's square root
    /// of area, so a footprint meets a few tiles and a tile a few
    /// footprints, whatever their shape; at most four tiles per footprint.
    pub(super) fn for_quads(cover: &ConvexCover, quads: &[[[f64; 2]; 4]]) -> Option<(Grid, Vec<Quad>)> {
        if quads.len() < GRID_MIN_QUADS || cover.pieces.is_empty() {
            return None;
        }
        let quads: Vec<Quad> = quads.iter().map(Quad::new).collect();
        let (lo, hi) = cover.pieces.iter().fold(([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]), |(lo, hi), p| {
            ([lo[0].min(p.lo[0]), lo[1].min(p.lo[1])], [hi[0].max(p.hi[0]), hi[1].max(p.hi[1])])
        });
        let extent = [hi[0] - lo[0], hi[1] - lo[1]];
        let mut areas: Vec<f64> = quads.iter().map(|q| area(&q.pts)).collect();
        let mid = areas.len() / 2;
        let (_, median, _) = areas.select_nth_unstable_by(mid, f64::total_cmp);
        let most = (4 * quads.len()) as f64;
        let side = median.sqrt().max((extent[0] * extent[1] / most).sqrt());
        if !(side.is_finite() && side > 0.0) {
            return None;
        }
        let count = |e: f64| ((e / side).ceil() as usize).clamp(1, 4 * quads.len());
        let (cols, rows) = (count(extent[0]), count(extent[1]));
        (cols * rows > 1).then_some((Grid { lo, side, cols, rows }, quads))
    }

    /// The tiles' columns `lo..=hi` that the span `x0..=x1` meets.
    fn cols(&self, x0: f64, x1: f64) -> Option<(usize, usize)> {
        self.span(x0, x1, 0, self.cols)
    }

    /// The tiles `lo..=hi` along `axis` (of `n`) that the span `a..=b`
    /// meets, counting those it misses by rounding: a tile gets a piece or
    /// a footprint that turns out to miss it rather than lose one that
    /// meets it by a hair.
    fn span(&self, a: f64, b: f64, axis: usize, n: usize) -> Option<(usize, usize)> {
        let hair = 1e-9 * self.side;
        let t = |v: f64| ((v - self.lo[axis]) / self.side).floor();
        let (ta, tb) = (t(a - hair), t(b + hair));
        if tb < 0.0 || ta >= n as f64 {
            return None;
        }
        Some((ta.max(0.0) as usize, (tb as usize).min(n - 1)))
    }

    /// The bottom and top of row `row`: the first and the last reach
    /// below and above everything (whatever the rounding of
    /// `lo + rows · side`).
    fn row_bounds(&self, row: usize) -> (f64, f64) {
        let at = |k: usize| self.lo[1] + k as f64 * self.side;
        let bottom = if row == 0 { f64::NEG_INFINITY } else { at(row) };
        let top = if row + 1 == self.rows { f64::INFINITY } else { at(row + 1) };
        (bottom, top)
    }

    /// Subtract `quads` tile by tile and gather what is left.
    pub(super) fn left<'a, E>(
        &self,
        cover: &'a ConvexCover,
        quads: &[Quad],
        bufs: &mut Buffers,
        check: &mut impl FnMut() -> Result<(), E>,
    ) -> Result<Vec<Work<'a>>, E> {
        let mut tiles: Vec<Vec<Work<'a>>> = (0..self.cols * self.rows).map(|_| Vec::new()).collect();
        let (mut strip, mut rest, mut inside, mut outside) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (k, piece) in cover.pieces.iter().enumerate() {
            if k % 64 == 63 {
                check()?;
            }
            let (Some((c0, c1)), Some((r0, r1))) = (self.cols(piece.lo[0], piece.hi[0]), self.span(piece.lo[1], piece.hi[1], 1, self.rows))
            else {
                continue;
            };
            if (c0, r0) == (c1, r1) {
                tiles[r0 * self.cols + c0].push(Work::of(piece));
                continue;
            }
            // Row by row from the bottom, each row's strip column by column
            // from the left: a cut along a tile's top or right side keeps
            // what is below or left of it for the tile, the rest goes on,
            // so every point of the piece lands in exactly one tile.
            rest.clone_from(&piece.pts);
            for row in r0..=r1 {
                if row < r1 {
                    let y = self.row_bounds(row).1;
                    split(&rest, [0.0, y], [1.0, y], &mut inside, &mut strip);
                    std::mem::swap(&mut rest, &mut inside);
                } else {
                    std::mem::swap(&mut strip, &mut rest);
                }
                if strip.len() < 3 {
                    continue;
                }
                let (lo, hi) = bbox(&strip);
                let Some((s0, s1)) = self.cols(lo[0], hi[0]) else { continue };
                for col in s0..=s1 {
                    let part = if col < s1 {
                        let x = self.lo[0] + (col + 1) as f64 * self.side;
                        split(&strip, [x, 0.0], [x, 1.0], &mut inside, &mut outside);
                        std::mem::swap(&mut strip, &mut outside);
                        &inside
                    } else {
                        &strip
                    };
                    let a = if part.len() >= 3 { area(part) } else { 0.0 };
                    if a > cover.sliver {
                        tiles[row * self.cols + col].push(Work::new(Cow::Owned(part.clone()), piece.sign, a));
                    }
                    if strip.len() < 3 {
                        break;
                    }
                }
                if rest.len() < 3 {
                    break;
                }
            }
        }
        let mut next = Vec::new();
        let mut visits = 0usize;
        for q in quads {
            let Some((r0, r1)) = self.span(q.lo[1], q.hi[1], 1, self.rows) else { continue };
            for row in r0..=r1 {
                let (bottom, top) = self.row_bounds(row);
                let hair = 1e-9 * self.side;
                let Some((x0, x1)) = q.x_range((bottom - hair).max(q.lo[1]), (top + hair).min(q.hi[1])) else { continue };
                let Some((c0, c1)) = self.cols(x0, x1) else { continue };
                for tile in &mut tiles[row * self.cols + c0..=row * self.cols + c1] {
                    if !tile.is_empty() {
                        // Asked per tile: footprints that cross many
                        // pieces cost more than a footprint each.
                        visits += 1;
                        if visits.is_multiple_of(16) {
                            check()?;
                        }
                        subtract(q, tile, &mut next, bufs, cover.sliver);
                    }
                }
            }
        }
        Ok(tiles.into_iter().flatten().collect())
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::holed_disk;
    use super::*;

    /// `n` footprints from a fixed generator over the disk: long thin ones
    /// (aspect up to 200) at every angle, and squat ones, smaller the more
    /// there are so that they leave gaps.
    fn many(n: usize, seed: u64) -> Vec<[[f64; 2]; 4]> {
        let mut next = crate::path::oracle::uniform(seed);
        let f = (120.0 / n as f64).sqrt().min(1.0);
        (0..n)
            .map(|k| {
                let (x, y, a) = (-12.0 + 24.0 * next(), -12.0 + 24.0 * next(), std::f64::consts::PI * next());
                let (l, w) = if k % 2 == 0 { (2.0 + 6.0 * next(), 0.03 + 0.2 * next()) } else { (0.5 + 2.0 * next(), 0.5 + 2.0 * next()) };
                let (l, w) = (l * f, w * f);
                let (c, s) = (a.cos(), a.sin());
                let skew = 0.2 * w * next();
                [[-l, -w], [l, -w - skew], [l, w], [-l, w + skew]].map(|p| [x + c * p[0] - s * p[1], y + s * p[0] + c * p[1]])
            })
            .collect()
    }

    #[test]
    fn the_grid_leaves_what_one_footprint_at_a_time_leaves() {
        // Subtracting in chunks below the grid's threshold takes the path
        // without a grid; all at once takes the grid's.
        let cover = holed_disk();
        let ok = || Ok::<(), ()>(());
        for (n, seed) in [(GRID_MIN_QUADS, 1), (300, 2), (800, 3), (1500, 4)] {
            let quads = many(n, seed);
            let grid = cover.uncovered(&quads, ok).unwrap();
            let mut rest = cover.clone();
            for chunk in quads.chunks(GRID_MIN_QUADS - 1) {
                rest = rest.remainder(chunk, ok).unwrap();
            }
            let flat = rest.area();
            assert!(grid > 0.0 && grid < cover.area(), "n {n}: {grid} of {}", cover.area());
            assert!((grid - flat).abs() <= 1e-9 * cover.area(), "n {n}: grid {grid}, flat {flat}");
            let left = cover.remainder(&quads, ok).unwrap();
            assert!((left.area() - grid).abs() <= 1e-12 * cover.area());
        }
        // Covered by many footprints (a fine grid of squares over the disk
        // and hole): exactly nothing left.
        let squares: Vec<_> = (0..30 * 30)
            .map(|k| {
                let (x, y) = (-12.0 + (k % 30) as f64 * 0.8, -12.0 + (k / 30) as f64 * 0.8);
                [[x, y], [x + 0.81, y], [x + 0.81, y + 0.81], [x, y + 0.81]]
            })
            .collect();
        assert_eq!(cover.uncovered(&squares, ok).unwrap(), 0.0);
        assert_eq!(cover.remainder(&squares, ok).unwrap().pieces().len(), 0);
        // A budget that runs out stops the grid too.
        assert_eq!(cover.uncovered(&squares, || Err::<(), _>("spent")), Err("spent"));
    }
}
