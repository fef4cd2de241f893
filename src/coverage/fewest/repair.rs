//! The exact repair of `fewest_cells`: a compass search on the cells'
//! pitch and roll that closes a gap, clipping only where a move can change
//! what is covered.

use super::{Quad, Range, Search};
use crate::coverage::{Cell, PlanError};
use crate::geometry::{ConvexCover, Orientation, bbox, boxes_meet};
use std::f64::consts::FRAC_1_SQRT_2;

/// Smallest compass step, as a fraction of the first one.
const MIN_STEP: f64 = 1.0 / 64.0;

/// The compass's moves in pitch and roll: the four axes and the four
/// diagonals.
const DIRECTIONS: [(f64, f64); 8] = [
    (1.0, 0.0),
    (-1.0, 0.0),
    (0.0, 1.0),
    (0.0, -1.0),
    (FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    (-FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    (FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
    (-FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
];

impl Search<'_> {
    /// Close the gap `gaps` (what `quads` leave of `part`) by moving the
    /// cells `movable` within `range`: a compass search (a step in pitch,
    /// in roll and along the diagonals; each cell near the gap takes the
    /// best of its moves if it shrinks the gap; the step halved when no
    /// cell moves). True when the gap closed; `cells`/`quads` then hold the
    /// moved cells.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn repair(
        &self,
        range: &Range,
        part: &ConvexCover,
        cells: &mut [Cell],
        quads: &mut [Quad],
        movable: &[usize],
        mut gaps: ConvexCover,
        step0: [f64; 2],
    ) -> Result<bool, PlanError> {
        let mut scale = 1.0;
        let mut others: Vec<Quad> = Vec::with_capacity(quads.len());
        // Each movable cell's last visit; and the box of each move made,
        // old and new footprint, in order.
        let mut visits: Vec<Option<Visit>> = vec![None; movable.len()];
        let mut moved_boxes: Vec<([f64; 2], [f64; 2])> = Vec::new();
        // A cell can only shrink the gap where its moves meet one of its
        // pieces.
        while scale >= MIN_STEP && gaps.area() > 0.0 {
            let mut moved = false;
            for (m, &j) in movable.iter().enumerate() {
                if self.spent() {
                    return Ok(false);
                }
                let o = cells[j].orientation;
                // A cell that stayed where it was at this step keeps its
                // moves: the other cells' moves leave them as they were.
                let visit = match &mut visits[m] {
                    Some(v) if v.from == o && v.scale == scale => v,
                    slot => slot.insert(Visit {
                        from: o,
                        scale,
                        moves: DIRECTIONS
                            .iter()
                            .filter_map(|&(dp, dr)| {
                                let to = Orientation { pitch: o.pitch + dp * step0[0] * scale, roll: o.roll + dr * step0[1] * scale };
                                self.quad(to, range).map(|q| (to, q))
                            })
                            .collect(),
                        idle_since: None,
                    }),
                };
                // A move changes what is covered only inside the box of the
                // footprint before and after it.
                let (lo, hi) = bbox(quads[j].iter().chain(visit.moves.iter().flat_map(|(_, q)| q)));
                if visit.moves.is_empty() || !gaps.meets(lo, hi) {
                    continue;
                }
                // The cell found no better place at this step, and no move
                // since reached its box: what the others leave there, and so
                // the answer, is the same (counted as the evaluation it
                // repeats, so the budget runs as it would without this).
                if let Some(since) = visit.idle_since
                    && moved_boxes[since..].iter().all(|&b| !boxes_meet(b, (lo, hi)))
                {
                    self.evaluations.set(self.evaluations.get() + 1);
                    continue;
                }
                visit.idle_since = Some(moved_boxes.len());
                // What the other cells leave of that box, once for all the
                // cell's moves: each move then subtracts one footprint from a
                // few pieces, and the gap changes by what it does there.
                let local = part.clipped(lo, hi);
                others.clear();
                others.extend(quads.iter().enumerate().filter(|&(k, q)| k != j && boxes_meet(bbox(q), (lo, hi))).map(|(_, q)| *q));
                let rest = self.remainder(&local, &others)?;
                let now = rest.uncovered(&[quads[j]], || Ok::<(), PlanError>(()))?;
                if now == 0.0 {
                    // Nothing here is left open for a move to cover.
                    continue;
                }
                let mut best: Option<(f64, Orientation, Quad)> = None;
                for &(to, q) in &visit.moves {
                    let u = rest.uncovered(&[q], || Ok::<(), PlanError>(()))?;
                    if u < best.map_or(now, |b| b.0) {
                        best = Some((u, to, q));
                    }
                }
                if let Some((_, to, q)) = best {
                    moved_boxes.push(bbox(quads[j].iter().chain(&q)));
                    cells[j].orientation = to;
                    quads[j] = q;
                    moved = true;
                    // The gap anew, on the whole part: no drift from adding
                    // local differences, and a sliver at the rounding
                    // threshold cannot pass.
                    gaps = self.remainder(part, quads)?;
                    if gaps.area() == 0.0 {
                        return Ok(true);
                    }
                }
            }
            if !moved {
                scale /= 2.0;
            }
        }
        Ok(false)
    }
}

/// A movable cell's last visit in a repair.
#[derive(Clone)]
struct Visit {
    /// Where the cell was, and the step's scale.
    from: Orientation,
    scale: f64,
    /// Its moves from there, with their footprints.
    moves: Vec<(Orientation, Quad)>,
    /// When its moves were last weighed and none was better, how many
    /// moves had been made by then.
    idle_since: Option<usize>,
}
