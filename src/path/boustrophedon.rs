//! Open boustrophedon path (Sec. 4.3): rows of cells in pitch order, the
//! roll direction alternating from row to row.

use super::{CostMatrix, Path, PathKind, path_length};
use crate::coverage::Cell;

/// Rows of equal pitch, in increasing pitch, each sorted by roll. Cells of
/// one zone share a pitch; methods without zones are grouped by pitch too
/// (within 1e-9 rad).
fn rows(cells: &[Cell]) -> Vec<Vec<usize>> {
    let mut idx: Vec<usize> = (0..cells.len()).collect();
    let o = |i: usize| cells[i].orientation;
    idx.sort_by(|&a, &b| o(a).pitch.total_cmp(&o(b).pitch).then(o(a).roll.total_cmp(&o(b).roll)).then(a.cmp(&b)));
    let mut rows: Vec<Vec<usize>> = Vec::new();
    for i in idx {
        match rows.last_mut() {
            Some(r) if (o(r[0]).pitch - o(i).pitch).abs() <= 1e-9 => r.push(i),
            _ => rows.push(vec![i]),
        }
    }
    for r in &mut rows {
        r.sort_by(|&a, &b| o(a).roll.total_cmp(&o(b).roll).then(a.cmp(&b)));
    }
    rows
}

/// The shortest of the four boustrophedon variants: starting at the lowest
/// or the highest pitch row, the first row run west→east or east→west, then
/// alternating. Ties keep the earlier variant in that order, so the answer
/// is deterministic. (With a symmetric metric each variant has the same
/// length as its reverse, which is one of the others; all four are still
/// evaluated so that an asymmetric metric gets the right answer.)
pub fn boustrophedon(cells: &[Cell], costs: &CostMatrix) -> Path {
    let rows = rows(cells);
    let mut best: Option<(f64, Vec<usize>)> = None;
    for from_top in [false, true] {
        for first_east in [true, false] {
            let mut order = Vec::with_capacity(cells.len());
            let ordered: Box<dyn Iterator<Item = &Vec<usize>>> = if from_top { Box::new(rows.iter().rev()) } else { Box::new(rows.iter()) };
            for (k, row) in ordered.enumerate() {
                let eastward = (k % 2 == 0) == first_east;
                if eastward {
                    order.extend(row.iter().copied());
                } else {
                    order.extend(row.iter().rev().copied());
                }
            }
            let len = path_length(costs, &order, false);
            if best.as_ref().is_none_or(|(b, _)| len < *b) {
                best = Some((len, order));
            }
        }
    }
    let (length, order) = best.unwrap_or((0.0, Vec::new()));
    Path { kind: PathKind::Boustrophedon, order, closed: false, length, optimal: false, lower_bound: None }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Orientation;
    use crate::path::Chebyshev;

    fn cell(pitch: f64, roll: f64, zone: usize) -> Cell {
        Cell { orientation: Orientation { pitch, roll }, zone }
    }

    #[test]
    fn visits_every_cell_once_and_alternates() {
        let cells =
            vec![cell(0.0, 0.0, 0), cell(0.0, 0.1, 0), cell(0.0, 0.2, 0), cell(0.1, 0.05, 1), cell(0.1, 0.15, 1), cell(0.2, 0.1, 2)];
        let p = boustrophedon(&cells, &CostMatrix::new(&cells, &Chebyshev));
        let mut seen = p.order.clone();
        seen.sort();
        assert_eq!(seen, (0..cells.len()).collect::<Vec<_>>());
        assert!(!p.closed && !p.optimal);
        assert!((p.length - path_length(&CostMatrix::new(&cells, &Chebyshev), &p.order, false)).abs() < 1e-15);
        // Rows alternate direction.
        let rolls: Vec<f64> = p.order.iter().map(|&i| cells[i].orientation.roll).collect();
        let pitches: Vec<f64> = p.order.iter().map(|&i| cells[i].orientation.pitch).collect();
        let first_row: Vec<f64> = rolls.iter().zip(&pitches).filter(|(_, p)| **p == pitches[0]).map(|(r, _)| *r).collect();
        assert!(first_row.windows(2).all(|w| w[0] < w[1]) || first_row.windows(2).all(|w| w[0] > w[1]));
    }

    #[test]
    fn both_directions_are_evaluated() {
        // Bottom row rolls 0, 0.1, 0.2; one top cell. With the top cell east
        // the path runs the bottom row west→east, with it west, east→west.
        let bottom = [cell(0.0, 0.0, 0), cell(0.0, 0.1, 0), cell(0.0, 0.2, 0)];
        let mut cells = bottom.to_vec();
        cells.push(cell(0.05, 0.3, 1));
        let p = boustrophedon(&cells, &CostMatrix::new(&cells, &Chebyshev));
        assert_eq!(p.order, vec![0, 1, 2, 3]);
        assert!((p.length - 0.3).abs() < 1e-12);
        cells[3] = cell(0.05, -0.1, 1);
        let p = boustrophedon(&cells, &CostMatrix::new(&cells, &Chebyshev));
        assert_eq!(p.order, vec![2, 1, 0, 3]);
        assert!((p.length - 0.3).abs() < 1e-12);
        // Rows are found by pitch even without zone labels.
        let unlabelled: Vec<Cell> = cells.iter().map(|c| Cell { zone: 0, ..*c }).collect();
        let q = boustrophedon(&unlabelled, &CostMatrix::new(&unlabelled, &Chebyshev));
        assert_eq!(q.order, p.order);
    }

    #[test]
    fn empty_and_single() {
        let p = boustrophedon(&[], &CostMatrix::new(&[], &Chebyshev));
        assert!(p.order.is_empty() && p.length == 0.0);
        let one = [cell(0.1, 0.2, 0)];
        let p = boustrophedon(&one, &CostMatrix::new(&one, &Chebyshev));
        assert_eq!(p.order, vec![0]);
        assert_eq!(p.length, 0.0);
    }
}
