//! Open boustrophedon path (Sec. 4.3): the planner's rows (zones) in pitch
//! order, the roll direction alternating from row to row.

use super::{CostMatrix, Path, PathKind, path_length};
use crate::coverage::Cell;

/// Rows: the planner's zones, in increasing mean pitch, each sorted by
/// roll. Grid methods make a zone of each row of equal pitch; the
/// sidewinder's rows of tiles share a ground line rather than a pitch, so
/// grouping by zone rather than by pitch keeps its rows whole.
fn rows(cells: &[Cell]) -> Vec<Vec<usize>> {
    let o = |i: usize| cells[i].orientation;
    let mut rows: Vec<(usize, Vec<usize>)> = Vec::new();
    let mut idx: Vec<usize> = (0..cells.len()).collect();
    idx.sort_by_key(|&i| (cells[i].zone, i));
    for i in idx {
        match rows.last_mut() {
            Some((z, r)) if *z == cells[i].zone => r.push(i),
            _ => rows.push((cells[i].zone, vec![i])),
        }
    }
    let mean = |r: &[usize]| r.iter().map(|&i| o(i).pitch).sum::<f64>() / r.len() as f64;
    rows.sort_by(|a, b| mean(&a.1).total_cmp(&mean(&b.1)).then(a.0.cmp(&b.0)));
    let mut rows: Vec<Vec<usize>> = rows.into_iter().map(|(_, r)| r).collect();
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
        // Rows are the zones: a row whose pitch varies (sidewinder tiles on
        // one ground line) is still run as one row, in roll order.
        let tilted: Vec<Cell> =
            cells.iter().enumerate().map(|(i, c)| cell(c.orientation.pitch + 0.01 * i as f64, c.orientation.roll, c.zone)).collect();
        let q = boustrophedon(&tilted, &CostMatrix::new(&tilted, &Chebyshev));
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
