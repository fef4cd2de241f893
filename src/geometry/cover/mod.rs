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

mod grid;
mod subtract;

use super::planar::{bbox, boxes_meet, signed_area as area};
use grid::Grid;
use subtract::{BUFFERS, Buffers, POOLED, Quad, Work, subtract};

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
    pub(super) fn holed_disk() -> ConvexCover {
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
