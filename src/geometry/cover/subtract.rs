//! Subtracting one footprint from the pieces it meets, and the pieces'
//! working state: borrowed from the ROI until cut, their point buffers
//! reused within a call and between calls on a thread.

use super::{Piece, area, bbox, split};
use std::borrow::Cow;

/// A footprint ready to subtract: counter-clockwise, with its box.
#[derive(Debug, Clone, Copy)]
pub(super) struct Quad {
    pub(super) pts: [[f64; 2]; 4],
    pub(super) lo: [f64; 2],
    pub(super) hi: [f64; 2],
}

impl Quad {
    pub(super) fn new(quad: &[[f64; 2]; 4]) -> Self {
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
    pub(super) fn x_range(&self, y0: f64, y1: f64) -> Option<(f64, f64)> {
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

/// Subtract the footprint `q` from `pieces` (`next` is scratch): each
/// piece it meets is split along its edges, the parts outside kept and
/// the part inside every edge dropped as covered.
#[inline]
pub(super) fn subtract<'a>(q: &Quad, pieces: &mut Vec<Work<'a>>, next: &mut Vec<Work<'a>>, bufs: &mut Buffers, sliver: f64) {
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
pub(super) struct Buffers {
    pub(super) inside: Vec<[f64; 2]>,
    pub(super) outside: Vec<[f64; 2]>,
    pub(super) pool: Vec<Vec<[f64; 2]>>,
}

/// Most spare buffers kept between calls.
pub(super) const POOLED: usize = 64;

thread_local! {
    pub(super) static BUFFERS: std::cell::Cell<Buffers> = std::cell::Cell::new(Buffers::default());
}

/// A piece while footprints are subtracted: the ROI's own points until a
/// footprint cuts it.
pub(super) struct Work<'a> {
    pub(super) pts: Cow<'a, [[f64; 2]]>,
    pub(super) lo: [f64; 2],
    pub(super) hi: [f64; 2],
    pub(super) sign: f64,
    pub(super) area: f64,
}

impl<'a> Work<'a> {
    pub(super) fn of(p: &'a Piece) -> Self {
        Work { pts: Cow::Borrowed(&p.pts), lo: p.lo, hi: p.hi, sign: p.sign, area: p.area }
    }

    pub(super) fn new(pts: Cow<'a, [[f64; 2]]>, sign: f64, area: f64) -> Self {
        let mut w = Work { pts, lo: [0.0; 2], hi: [0.0; 2], sign, area };
        w.fit();
        w
    }

    /// Its bounding box, anew.
    pub(super) fn fit(&mut self) {
        (self.lo, self.hi) = bbox(self.pts.iter());
    }

    pub(super) fn recycle(self, pool: &mut Vec<Vec<[f64; 2]>>) {
        if let Cow::Owned(v) = self.pts {
            pool.push(v);
        }
    }
}
