//! Even–odd membership in a set of rings along horizontal lines: the
//! crossings of one line with every edge are found once, then each point
//! on the line costs a binary search. Grid nodes and triangles come row by
//! row, so testing all of them costs one pass over the edges per row
//! instead of one per point.

use geo::MultiPolygon;

/// The rings of a polygon set, scanned one horizontal line at a time.
#[derive(Debug, Clone)]
pub struct Scanlines {
    edges: Vec<([f64; 2], [f64; 2])>,
    /// The line last scanned, and where the edges cross it, sorted.
    y: f64,
    xs: Vec<f64>,
}

impl Scanlines {
    /// The edges of every ring of `rings` (outer rings and holes alike).
    pub fn new(rings: &MultiPolygon<f64>) -> Scanlines {
        let mut edges = Vec::new();
        for p in &rings.0 {
            for ring in std::iter::once(p.exterior()).chain(p.interiors()) {
                edges.extend(ring.lines().map(|l| ([l.start.x, l.start.y], [l.end.x, l.end.y])));
            }
        }
        Scanlines { edges, y: f64::NAN, xs: Vec::new() }
    }

    /// Whether `p` is inside by the even–odd rule: an odd number of edges
    /// cross the ray from `p` towards +x (an edge counts when its ends lie
    /// on either side of the line, the upper end strictly above).
    pub fn contains(&mut self, p: [f64; 2]) -> bool {
        if p[1] != self.y {
            self.y = p[1];
            self.xs.clear();
            let y = p[1];
            self.xs.extend(
                self.edges.iter().filter(|(a, b)| (a[1] > y) != (b[1] > y)).map(|(a, b)| a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0])),
            );
            self.xs.sort_by(f64::total_cmp);
        }
        let right = self.xs.len() - self.xs.partition_point(|&x| x <= p[0]);
        right % 2 == 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geo::{Contains, Coord, LineString, Polygon};

    #[test]
    fn agrees_with_geo_off_the_boundary() {
        let ring = |pts: &[[f64; 2]]| LineString(pts.iter().map(|p| Coord { x: p[0], y: p[1] }).collect());
        let outer = ring(&[[0.0, 0.0], [10.0, 0.0], [10.0, 6.0], [5.0, 3.0], [0.0, 6.0], [0.0, 0.0]]);
        let hole = ring(&[[2.0, 1.0], [3.0, 1.0], [3.0, 2.0], [2.0, 2.0], [2.0, 1.0]]);
        let mp = MultiPolygon(vec![Polygon::new(outer, vec![hole])]);
        let mut scan = Scanlines::new(&mp);
        let mut inside = 0;
        for j in 0..70 {
            for i in 0..120 {
                let p = [-0.55 + f64::from(i) * 0.0973, -0.45 + f64::from(j) * 0.0981];
                let want = mp.contains(&Coord { x: p[0], y: p[1] });
                assert_eq!(scan.contains(p), want, "{p:?}");
                inside += usize::from(want);
            }
        }
        assert!(inside > 2000, "{inside}");
    }
}
