//! The exact uncovered area of an ROI under convex footprints, by
//! half-plane clipping of convex pieces.
//!
//! A convex piece minus a convex quadrilateral is at most four convex
//! pieces: the part outside the first edge, the part inside the first and
//! outside the second, and so on; what is inside all four edges is covered.
//! Starting from the ROI split into convex pieces (a circle's circumscribed
//! polygon and a convex polygon are one piece, a region's rings are
//! triangulated), every footprint is subtracted from the pieces its
//! bounding box meets, and the uncovered area is the sum of what is left.
//! A hole lies inside its outer ring, so the region's uncovered area is
//! its outer rings' less its holes': hole pieces count negative. For a covering plan
//! the pieces run out after a few footprints. The general boolean
//! operations (geo) stay the test oracle.

use super::planar::{bbox, boxes_meet, signed_area as area};
use std::borrow::Cow;

/// Pieces whose area is below this fraction of the ROI's are dropped as
/// rounding: a split along a footprint edge that passes through a vertex
/// leaves slivers of about 1e-16 of the piece.
const SLIVER: f64 = 1e-13;

/// Pieces of more vertices than this are cut into an inner polygon and caps.
const LARGE: usize = 64;

#[derive(Debug, Clone)]
struct Piece {
    pts: Vec<[f64; 2]>,
    lo: [f64; 2],
    hi: [f64; 2],
    /// +1 for a piece of an outer ring, −1 for a piece of a hole.
    sign: f64,
    /// Its area (unsigned).
    area: f64,
}

impl Piece {
    fn new(pts: Vec<[f64; 2]>, sign: f64) -> Self {
        let a = area(&pts);
        Self::with_area(pts, sign, a)
    }

    fn with_area(pts: Vec<[f64; 2]>, sign: f64, area: f64) -> Self {
        let (lo, hi) = bbox(&pts);
        Piece { pts, lo, hi, sign, area }
    }

    fn signed_area(&self) -> f64 {
        self.sign * self.area
    }
}

/// Split the polygon `pts` by the line through `a → b`: the part on its
/// left (inside a counter-clockwise polygon whose edge it is) into
/// `inside`, the rest into `outside` (Sutherland–Hodgman). For a convex
/// `pts` both are convex; for a concave one they may run along the line
/// both ways, which leaves their signed areas exact.
pub(crate) fn split(pts: &[[f64; 2]], a: [f64; 2], b: [f64; 2], inside: &mut Vec<[f64; 2]>, outside: &mut Vec<[f64; 2]>) {
    inside.clear();
    outside.clear();
    let d = [b[0] - a[0], b[1] - a[1]];
    let side = |p: [f64; 2]| d[0] * (p[1] - a[1]) - d[1] * (p[0] - a[0]);
    let Some(&first) = pts.first() else { return };
    // Each vertex's side once, and the next vertex without a division (the
    // same points; alone, this measured within noise of before).
    let (mut p, mut sp) = (first, side(first));
    for &q in pts[1..].iter().chain([&first]) {
        let sq = side(q);
        if sp >= 0.0 {
            inside.push(p);
        }
        if sp <= 0.0 {
            outside.push(p);
        }
        if (sp > 0.0 && sq < 0.0) || (sp < 0.0 && sq > 0.0) {
            let t = sp / (sp - sq);
            let x = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
            inside.push(x);
            outside.push(x);
        }
        (p, sp) = (q, sq);
    }
}

/// An ROI as convex pieces, ready to have footprints subtracted.
#[derive(Debug, Clone)]
pub struct ConvexCover {
    pieces: Vec<Piece>,
    area: f64,
    /// Pieces of at most this area are rounding: [`SLIVER`] of the ROI's
    /// area, or of the area a [`remainder`](Self::remainder) was left from.
    sliver: f64,
}

impl ConvexCover {
    /// Pieces given as convex polygons (either winding) with their signs:
    /// `+1` pieces tile the outer rings without overlap, `−1` pieces tile
    /// the holes, each hole inside an outer ring.
    pub fn new(pieces: impl IntoIterator<Item = (Vec<[f64; 2]>, f64)>) -> Self {
        let mut out: Vec<Piece> = Vec::new();
        for (mut p, sign) in pieces {
            if area(&p) < 0.0 {
                p.reverse();
            }
            let n = p.len();
            if n <= LARGE {
                out.push(Piece::new(p, sign));
                continue;
            }
            // A many-sided piece (a circle's polygon) becomes an inner
            // polygon through every k-th vertex and the caps between it and
            // the rest, so that a footprint splits only the caps it meets.
            let k = (n as f64).sqrt().ceil() as usize;
            let corners: Vec<usize> = (0..n).step_by(k).collect();
            out.push(Piece::new(corners.iter().map(|&i| p[i]).collect(), sign));
            for (j, &i) in corners.iter().enumerate() {
                let end = corners.get(j + 1).copied().unwrap_or(n);
                if end - i >= 2 {
                    out.push(Piece::new((i..=end).map(|m| p[m % n]).collect(), sign));
                }
            }
        }
        let pieces = out;
        let area: f64 = pieces.iter().map(Piece::signed_area).sum();
        ConvexCover { pieces, area, sliver: SLIVER * area }
    }

    /// The part of the ROI inside the box `lo..hi` (each piece clipped by
    /// the box's four sides): where a local change of footprints can leave
    /// the ROI uncovered, when everything outside the box stays covered.
    pub fn clipped(&self, lo: [f64; 2], hi: [f64; 2]) -> ConvexCover {
        let sides = [[lo, [hi[0], lo[1]]], [[hi[0], lo[1]], hi], [hi, [lo[0], hi[1]]], [[lo[0], hi[1]], lo]];
        let (mut inside, mut outside) = (Vec::new(), Vec::new());
        let mut pieces = Vec::new();
        for piece in &self.pieces {
            if piece.hi[0] < lo[0] || piece.lo[0] > hi[0] || piece.hi[1] < lo[1] || piece.lo[1] > hi[1] {
                continue;
            }
            let mut pts = piece.pts.clone();
            let (mut plo, mut phi) = (piece.lo, piece.hi);
            for (e, [a, b]) in sides.into_iter().enumerate() {
                // A side with all the points inside would give them back
                // as they are, copied: skipped (the sides are axis-parallel,
                // so this test on the points' box is exact).
                if [plo[1] >= lo[1], phi[0] <= hi[0], phi[1] <= hi[1], plo[0] >= lo[0]][e] {
                    continue;
                }
                split(&pts, a, b, &mut inside, &mut outside);
                std::mem::swap(&mut pts, &mut inside);
                if pts.len() < 3 {
                    break;
                }
                (plo, phi) = bbox(&pts);
            }
            if pts.len() >= 3 && area(&pts) > 0.0 {
                pieces.push(Piece::new(pts, piece.sign));
            }
        }
        let area: f64 = pieces.iter().map(Piece::signed_area).sum();
        ConvexCover { pieces, area, sliver: SLIVER * area }
    }

    /// What `quads` leave uncovered, as pieces: subtracting more footprints
    /// from it gives the same uncovered area as subtracting all from
    /// `self`, at the cost of the few pieces left. Rounding is judged
    /// against `self`'s area.
    pub fn remainder<E>(&self, quads: &[[[f64; 2]; 4]], check: impl FnMut() -> Result<(), E>) -> Result<ConvexCover, E> {
        let left = self.left(quads, check)?;
        let area: f64 = left.iter().map(|p| p.sign * p.area).sum();
        if area <= self.sliver {
            return Ok(ConvexCover { pieces: Vec::new(), area: 0.0, sliver: self.sliver });
        }
        let pieces = left.into_iter().map(|w| Piece { pts: w.pts.into_owned(), lo: w.lo, hi: w.hi, sign: w.sign, area: w.area }).collect();
        Ok(ConvexCover { pieces, area, sliver: self.sliver })
    }

    /// The pieces, counter-clockwise, with their signs.
    pub fn pieces(&self) -> Vec<(Vec<[f64; 2]>, f64)> {
        self.pieces.iter().map(|p| (p.pts.clone(), p.sign)).collect()
    }

    /// Whether a piece's box meets the box `lo`–`hi` (no piece does when
    /// nothing of the ROI lies in that box).
    pub fn meets(&self, lo: [f64; 2], hi: [f64; 2]) -> bool {
        self.pieces.iter().any(|p| boxes_meet((p.lo, p.hi), (lo, hi)))
    }

    /// The area of the pieces (for a [`remainder`](Self::remainder), what
    /// is left uncovered: 0 within the rounding threshold).
    pub fn area(&self) -> f64 {
        self.area
    }

    /// The area left uncovered by the convex quadrilaterals `quads` (either
    /// winding). `check` is asked every 64 footprints and stops the
    /// computation with its error.
    pub fn uncovered<E>(&self, quads: &[[[f64; 2]; 4]], check: impl FnMut() -> Result<(), E>) -> Result<f64, E> {
        // Uncovered hole pieces cancel the outer pieces over them up to rounding.
        let left = self.left(quads, check)?.iter().map(|p| p.sign * p.area).sum::<f64>();
        Ok(if left <= self.sliver { 0.0 } else { left })
    }

    /// The pieces `quads` leave uncovered (none when they cover).
    fn left<E>(&self, quads: &[[[f64; 2]; 4]], mut check: impl FnMut() -> Result<(), E>) -> Result<Vec<Work<'_>>, E> {
        // The ROI's own pieces are borrowed until a footprint cuts them, and
        // the point buffers of covered pieces are reused, within a call and
        // between the calls on one thread: a plan's coverage rate is a few
        // microseconds, where allocations would be a third, and the
        // fewest_cells repair subtracts one footprint from a few pieces
        // thousands of times a plan.
        let mut bufs = BUFFERS.take();
        let left = match Grid::for_quads(self, quads) {
            Some((grid, quads)) => grid.left(self, &quads, &mut bufs, &mut check),
            None => {
                let mut pieces: Vec<Work<'_>> = self.pieces.iter().map(Work::of).collect();
                let mut next = Vec::with_capacity(pieces.len());
                let mut result = Ok(());
                for (k, q) in quads.iter().enumerate() {
                    if k % 64 == 63
                        && let Err(e) = check()
                    {
                        result = Err(e);
                        break;
                    }
                    subtract(&Quad::new(q), &mut pieces, &mut next, &mut bufs, self.sliver);
                    if pieces.is_empty() {
                        break;
                    }
                }
                result.map(|()| pieces)
            }
        };
        bufs.pool.truncate(POOLED);
        BUFFERS.set(bufs);
        left
    }
}

/// A footprint ready to subtract: counter-clockwise, with its box.
#[derive(Debug, Clone, Copy)]
struct Quad {
    pts: [[f64; 2]; 4],
    lo: [f64; 2],
    hi: [f64; 2],
}

impl Quad {
    fn new(quad: &[[f64; 2]; 4]) -> Self {
        let mut pts = *quad;
        if area(&pts) < 0.0 {
            pts.reverse();
        }
        let (lo, hi) = bbox(&pts);
        Quad { pts, lo, hi }
    }

    /// The extent in x of the footprint within the slab `y0 ≤ y ≤ y1`
    /// (none when it misses the slab): the footprint is convex, so its
    /// part in the slab spans from the least to the greatest x of its
    /// edges' parts in it.
    fn x_range(&self, y0: f64, y1: f64) -> Option<(f64, f64)> {
        if y0 > y1 {
            return None;
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for e in 0..4 {
            let (a, b) = (self.pts[e], self.pts[(e + 1) % 4]);
            let (ya, yb) = (a[1].min(b[1]), a[1].max(b[1]));
            if yb < y0 || ya > y1 {
                continue;
            }
            let at = |y: f64| if b[1] == a[1] { a[0] } else { a[0] + (b[0] - a[0]) * ((y - a[1]) / (b[1] - a[1])).clamp(0.0, 1.0) };
            for x in [at(ya.max(y0)), at(yb.min(y1))] {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        (lo <= hi).then_some((lo, hi))
    }
}

/// Footprints at which the pieces are first cut along a grid: below it,
/// subtracting each from all the pieces costs about the same or less (a
/// paper-sized plan has 6–15; at 100 footprints, squat ones took 64 µs
/// without the grid and 90 µs with it, long thin ones 157 µs and 107 µs).
const GRID_MIN_QUADS: usize = 128;

/// The ROI's pieces cut along a grid of square tiles, each tile holding
/// its own: a footprint is then subtracted only from the pieces of the
/// tiles it meets, so the work grows with the footprints rather than with
/// footprints times the pieces of the whole ROI, and a long thin footprint
/// cuts its neighbours' pieces where it crosses them, not along the ROI's
/// whole length.
struct Grid {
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
    fn for_quads(cover: &ConvexCover, quads: &[[[f64; 2]; 4]]) -> Option<(Grid, Vec<Quad>)> {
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

    /// The box of tile `(col, row)`. The last column and row reach the
    /// pieces' box whatever the rounding of `lo + cols · side`.
    fn tile(&self, col: usize, row: usize) -> ([f64; 2], [f64; 2]) {
        let at = |k: usize, axis: usize, n: usize| {
            if k == 0 {
                f64::NEG_INFINITY
            } else if k == n {
                f64::INFINITY
            } else {
                self.lo[axis] + k as f64 * self.side
            }
        };
        ([at(col, 0, self.cols), at(row, 1, self.rows)], [at(col + 1, 0, self.cols), at(row + 1, 1, self.rows)])
    }

    /// Subtract `quads` tile by tile and gather what is left.
    fn left<'a, E>(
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
                    let y = self.lo[1] + (row + 1) as f64 * self.side;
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
                let (lo, hi) = self.tile(0, row);
                let hair = 1e-9 * self.side;
                let Some((x0, x1)) = q.x_range((lo[1] - hair).max(q.lo[1]), (hi[1] + hair).min(q.hi[1])) else { continue };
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

/// Subtract the footprint `q` from `pieces` (`next` is scratch): each
/// piece it meets is split along its edges, the parts outside kept and
/// the part inside every edge dropped as covered.
#[inline]
fn subtract<'a>(q: &Quad, pieces: &mut Vec<Work<'a>>, next: &mut Vec<Work<'a>>, bufs: &mut Buffers, sliver: f64) {
    let Buffers { inside, outside, pool } = bufs;
    let fresh = |pool: &mut Vec<Vec<[f64; 2]>>| pool.pop().unwrap_or_else(|| Vec::with_capacity(16));
    let (q, lo, hi) = (q.pts, q.lo, q.hi);
    next.clear();
    'pieces: for piece in pieces.drain(..) {
        if piece.hi[0] < lo[0] || piece.lo[0] > hi[0] || piece.hi[1] < lo[1] || piece.lo[1] > hi[1] {
            next.push(piece);
            continue;
        }
        let mut rest = piece;
        let mut cut = false;
        for e in 0..4 {
            // Most edges miss a piece: no split, no copy.
            let (a, b) = (q[e], q[(e + 1) % 4]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let side = |p: [f64; 2]| d[0] * (p[1] - a[1]) - d[1] * (p[0] - a[0]);
            // The piece's box first: a line that misses it decides
            // the whole piece in four evaluations.
            let corners = [rest.lo, [rest.hi[0], rest.lo[1]], rest.hi, [rest.lo[0], rest.hi[1]]].map(side);
            let (mut any_in, mut any_out) = (corners.iter().any(|&c| c > 0.0), corners.iter().any(|&c| c < 0.0));
            if any_in && any_out {
                (any_in, any_out) = (false, false);
                for &p in rest.pts.iter() {
                    let v = side(p);
                    any_in |= v > 0.0;
                    any_out |= v < 0.0;
                }
            }
            if !any_out {
                continue;
            }
            if !any_in {
                if cut {
                    rest.fit();
                }
                next.push(rest);
                continue 'pieces;
            }
            split(&rest.pts, a, b, inside, outside);
            let out_area = if outside.len() >= 3 { area(outside) } else { 0.0 };
            let in_area = rest.area - out_area;
            if out_area > sliver {
                let pts = std::mem::replace(outside, fresh(pool));
                next.push(Work::new(Cow::Owned(pts), rest.sign, out_area));
            }
            if inside.len() < 3 || in_area <= sliver {
                rest.recycle(pool);
                continue 'pieces;
            }
            let spare = if matches!(rest.pts, Cow::Owned(_)) { Vec::new() } else { fresh(pool) };
            let old = std::mem::replace(&mut rest.pts, Cow::Owned(std::mem::replace(inside, spare)));
            if let Cow::Owned(v) = old {
                *inside = v;
            }
            rest.area = in_area;
            cut = true;
        }
        // What is inside every edge is covered.
        rest.recycle(pool);
    }
    std::mem::swap(pieces, next);
}

/// Point buffers left from [`ConvexCover::left`]'s last call on a thread.
#[derive(Default)]
struct Buffers {
    inside: Vec<[f64; 2]>,
    outside: Vec<[f64; 2]>,
    pool: Vec<Vec<[f64; 2]>>,
}

/// Most spare buffers kept between calls.
const POOLED: usize = 64;

thread_local! {
    static BUFFERS: std::cell::Cell<Buffers> = std::cell::Cell::new(Buffers::default());
}

/// A piece while footprints are subtracted: the ROI's own points until a
/// footprint cuts it.
struct Work<'a> {
    pts: Cow<'a, [[f64; 2]]>,
    lo: [f64; 2],
    hi: [f64; 2],
    sign: f64,
    area: f64,
}

impl<'a> Work<'a> {
    fn of(p: &'a Piece) -> Self {
        Work { pts: Cow::Borrowed(&p.pts), lo: p.lo, hi: p.hi, sign: p.sign, area: p.area }
    }

    fn new(pts: Cow<'a, [[f64; 2]]>, sign: f64, area: f64) -> Self {
        let mut w = Work { pts, lo: [0.0; 2], hi: [0.0; 2], sign, area };
        w.fit();
        w
    }

    /// Its bounding box, anew.
    fn fit(&mut self) {
        (self.lo, self.hi) = bbox(self.pts.iter());
    }

    fn recycle(self, pool: &mut Vec<Vec<[f64; 2]>>) {
        if let Cow::Owned(v) = self.pts {
            pool.push(v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subtracts_a_square_from_a_square() {
        let cover = ConvexCover::new([(vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]], 1.0)]);
        let ok = || Ok::<(), ()>(());
        let corner = [[1.0, 1.0], [3.0, 1.0], [3.0, 3.0], [1.0, 3.0]];
        assert!((cover.uncovered(&[corner], ok).unwrap() - 3.0).abs() < 1e-12);
        let all = [[-1.0, -1.0], [-1.0, 3.0], [3.0, 3.0], [3.0, -1.0]];
        assert_eq!(cover.uncovered(&[corner, all], ok).unwrap(), 0.0);
        let apart = [[5.0, 5.0], [6.0, 5.0], [6.0, 6.0], [5.0, 6.0]];
        assert!((cover.uncovered(&[apart], ok).unwrap() - 4.0).abs() < 1e-12);
        // A strip through the middle leaves two pieces.
        let strip = [[0.5, -1.0], [1.5, -1.0], [1.5, 3.0], [0.5, 3.0]];
        assert!((cover.uncovered(&[strip], ok).unwrap() - 2.0).abs() < 1e-12);
        // A hole counts negative: a 2×2 square with a 1×1 hole, half covered.
        let holed = ConvexCover::new([
            (vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]], 1.0),
            (vec![[0.5, 0.5], [0.5, 1.5], [1.5, 1.5], [1.5, 0.5]], -1.0),
        ]);
        assert!((holed.area() - 3.0).abs() < 1e-12);
        let left = [[-1.0, -1.0], [1.0, -1.0], [1.0, 3.0], [-1.0, 3.0]];
        assert!((holed.uncovered(&[left], ok).unwrap() - 1.5).abs() < 1e-12);
    }

    /// A 64-gon of radius 10 (cut into an inner polygon and caps) with a
    /// square hole.
    fn holed_disk() -> ConvexCover {
        let disk: Vec<[f64; 2]> =
            (0..64).map(|k| std::f64::consts::TAU * k as f64 / 64.0).map(|a| [10.0 * a.cos(), 10.0 * a.sin()]).collect();
        let hole = vec![[-1.0, -1.0], [-1.0, 1.0], [1.0, 1.0], [1.0, -1.0]];
        ConvexCover::new([(disk, 1.0), (hole, -1.0)])
    }

    /// 40 skewed footprints of size `w` on a 7-wide grid over the disk.
    fn scattered(w: f64) -> Vec<[[f64; 2]; 4]> {
        let quad = |x: f64, y: f64| [[x, y], [x + w, y + 0.3], [x + w - 0.2, y + w], [x - 0.4, y + w - 0.1]];
        (0..40).map(|k| quad(-11.0 + (k % 7) as f64 * 3.3, -11.0 + (k / 7) as f64 * 3.6)).collect()
    }

    #[test]
    fn a_remainder_leaves_what_the_whole_leaves() {
        // Subtracting the last footprints from what the first left gives
        // the whole's uncovered area.
        let (cover, quads) = (holed_disk(), scattered(3.5));
        let ok = || Ok::<(), ()>(());
        for split in [0, 1, 10, 25, 39, 40] {
            let rest = cover.remainder(&quads[..split], ok).unwrap();
            let whole = cover.uncovered(&quads, ok).unwrap();
            let parts = rest.uncovered(&quads[split..], ok).unwrap();
            assert!((whole - parts).abs() <= 1e-9 * cover.area(), "split {split}: {whole} against {parts}");
            assert!((rest.area() - cover.uncovered(&quads[..split], ok).unwrap()).abs() <= 1e-9 * cover.area());
        }
        // Everything covered: nothing remains, and nothing is uncovered after.
        let all = [[-20.0, -20.0], [20.0, -20.0], [20.0, 20.0], [-20.0, 20.0]];
        let none = cover.remainder(&[all], ok).unwrap();
        assert_eq!((none.area(), none.pieces().len()), (0.0, 0));
        assert_eq!(none.uncovered(&quads, ok).unwrap(), 0.0);
    }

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

    #[test]
    fn a_moved_footprint_changes_only_its_box() {
        // The repair's premise: moving one footprint changes the uncovered
        // area of the whole by exactly what it changes inside the box of
        // its old and new place, counted against the other footprints that
        // meet that box.
        let (cover, quads) = (holed_disk(), scattered(3.2));
        let ok = || Ok::<(), ()>(());
        let whole = cover.uncovered(&quads, ok).unwrap();
        assert!(whole > 0.0, "the footprints leave gaps to move into");
        let mut checked = 0;
        for j in [3, 17, 24, 30] {
            for (dx, dy) in [(0.4, 0.0), (-0.7, 0.3), (0.2, -0.9)] {
                let moved = quads[j].map(|p| [p[0] + dx, p[1] + dy]);
                let (lo, hi) = bbox(quads[j].iter().chain(&moved));
                let others: Vec<_> =
                    quads.iter().enumerate().filter(|&(k, q)| k != j && boxes_meet(bbox(q), (lo, hi))).map(|(_, q)| *q).collect();
                let rest = cover.clipped(lo, hi).remainder(&others, ok).unwrap();
                let local = rest.uncovered(&[moved], ok).unwrap() - rest.uncovered(&[quads[j]], ok).unwrap();
                let mut after = quads.clone();
                after[j] = moved;
                let global = cover.uncovered(&after, ok).unwrap() - whole;
                assert!((local - global).abs() <= 1e-9 * cover.area(), "footprint {j} by ({dx}, {dy}): {local} against {global}");
                checked += usize::from(global != 0.0);
            }
        }
        assert!(checked >= 6, "most moves change the uncovered area ({checked} of 12)");
        // A box with nothing of the ROI in it meets no piece.
        assert!(!cover.meets([30.0, 30.0], [31.0, 31.0]));
        assert!(cover.meets([9.0, -0.5], [12.0, 0.5]));
    }
}
