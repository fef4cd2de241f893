//! The checks that make polygons a region (docs/geometry.md, "Regions beyond
//! the paper"): distinct vertices, finite numbers, simple rings that meet
//! at most in isolated points, holes inside their own outer ring, no
//! overlapping holes or parts. Refusals name the part, ring and vertex
//! ([`RoiField`]), with indices into the input lists.

use super::{Part, PolygonShape, Region};
use crate::field::{Field, Invalid, Reason, Ring as RingField, RoiField};
use crate::geometry::planar::{MAX_COORDINATE_M, REL_TOL, signed_area};

/// Most vertices a region may have over all its rings. The simplicity check
/// compares edges pairwise within a sweep, so its worst case is quadratic;
/// ten thousand vertices keep that within tens of milliseconds.
pub const MAX_REGION_VERTICES: usize = 10_000;

/// Where a ring sits in the input.
struct RingName {
    /// The ring as refusals name it.
    at: RingField,
    part: usize,
    hole: Option<usize>,
}

impl RingName {
    fn field(&self) -> Field {
        Field::Roi(RoiField::Ring(self.at))
    }

    fn vertex(&self, i: usize) -> Field {
        Field::Roi(RoiField::Vertex(self.at, i))
    }
}

/// A ring after the per-ring checks: distinct vertices with their input
/// indices.
struct Ring {
    name: RingName,
    pts: Vec<[f64; 2]>,
    index: Vec<usize>,
}

impl Ring {
    fn vertex_field(&self, i: usize) -> Field {
        self.name.vertex(self.index[i])
    }
}

/// Validate polygons as the parts of one region; `multi` when they are the
/// parts of a multipolygon (refusals then name the part).
pub(crate) fn validate_region(polygons: &[PolygonShape], multi: bool) -> Result<Region, Vec<Invalid>> {
    let mut names = Vec::new();
    for (p, poly) in polygons.iter().enumerate() {
        let part = multi.then_some(p);
        names.push((RingName { at: RingField { part, hole: None }, part: p, hole: None }, &poly.vertices));
        for (k, h) in poly.holes.iter().enumerate() {
            names.push((RingName { at: RingField { part, hole: Some(k) }, part: p, hole: Some(k) }, h));
        }
    }
    let total: usize = names.iter().map(|(_, r)| r.len()).sum();
    if total > MAX_REGION_VERTICES {
        return Err(vec![Invalid::says(
            Field::ROI,
            format!("the region has {total} vertices, more than the {MAX_REGION_VERTICES} accepted: simplify it first"),
        )]);
    }
    // Numbers first: nothing else can be judged with a non-finite vertex.
    let mut errs = Vec::new();
    for (name, ring) in &names {
        for (i, p) in ring.iter().enumerate() {
            if !(p[0].is_finite() && p[1].is_finite()) {
                errs.push(Invalid::says(name.vertex(i), "coordinates must be finite numbers"));
            } else if p[0].abs() > MAX_COORDINATE_M || p[1].abs() > MAX_COORDINATE_M {
                errs.push(Invalid::says(name.vertex(i), format!("coordinates must lie within ±{MAX_COORDINATE_M:e} m")));
            }
        }
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for p in names.iter().flat_map(|(_, r)| r.iter()) {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let diam = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
    let tol = REL_TOL * diam;
    let mut rings = Vec::with_capacity(names.len());
    for (name, input) in names {
        match distinct_ring(name, input, diam) {
            Ok(r) => rings.push(r),
            Err(e) => errs.push(e),
        }
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    if let Some(e) = crossing_edges(&rings, tol) {
        return Err(vec![e]);
    }
    // Simple rings of zero area are slivers below the tolerance.
    if let Some(r) = rings.iter().find(|r| signed_area(&r.pts).abs() <= REL_TOL * diam * diam) {
        return Err(vec![Invalid::says(r.name.field(), "the ring has zero area")]);
    }
    // Rings are simple and meet at most in points: orient them, then the
    // containment tests need only one point of each ring off the other.
    for r in &mut rings {
        let ccw = signed_area(&r.pts) > 0.0;
        if ccw == r.name.hole.is_some() {
            r.pts.reverse();
            r.index.reverse();
        }
    }
    let outer_of =
        |part: usize| rings.iter().position(|r| r.name.part == part && r.name.hole.is_none()).expect("every part has an outer ring");
    for (i, r) in rings.iter().enumerate() {
        let Some(_) = r.name.hole else { continue };
        let outer = &rings[outer_of(r.name.part)];
        if !ring_inside(r, &outer.pts, tol) {
            return Err(vec![mentions(r.name.field(), "the hole is not inside its outer ring ", outer.name.field())]);
        }
        for (j, other) in rings.iter().enumerate().take(i) {
            if other.name.part == r.name.part
                && other.name.hole.is_some()
                && (ring_inside(r, &other.pts, tol) || ring_inside(other, &r.pts, tol))
            {
                return Err(vec![mentions(r.name.field(), "the hole overlaps the hole ", rings[j].name.field())]);
            }
        }
    }
    for (i, r) in rings.iter().enumerate() {
        if r.name.hole.is_some() {
            continue;
        }
        for other in rings.iter().take(i).filter(|o| o.name.hole.is_none()) {
            let in_part = |a: &Ring, b: &Ring| {
                ring_inside(a, &b.pts, tol)
                    && !rings.iter().any(|h| h.name.part == b.name.part && h.name.hole.is_some() && ring_inside(a, &h.pts, tol))
            };
            if in_part(r, other) || in_part(other, r) {
                return Err(vec![mentions(r.name.field(), "the polygon overlaps the polygon ", other.name.field())]);
            }
        }
    }
    let mut parts: Vec<Part> = (0..polygons.len()).map(|_| Part { outer: Vec::new(), holes: Vec::new() }).collect();
    for r in rings {
        match r.name.hole {
            None => parts[r.name.part].outer = r.pts,
            Some(_) => parts[r.name.part].holes.push(r.pts),
        }
    }
    Ok(Region::from_parts(parts))
}

fn mentions(field: Field, before: &str, other: Field) -> Invalid {
    Invalid::new(field, Reason::mentions(before, other, ""))
}

/// Drop repeated and closing vertices; refuse rings of fewer than three
/// distinct vertices.
fn distinct_ring(name: RingName, input: &[[f64; 2]], diam: f64) -> Result<Ring, Invalid> {
    let same = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]) <= REL_TOL * diam;
    let mut pts: Vec<[f64; 2]> = Vec::with_capacity(input.len());
    let mut index = Vec::with_capacity(input.len());
    for (i, &p) in input.iter().enumerate() {
        if pts.last().is_none_or(|&q| !same(p, q)) {
            pts.push(p);
            index.push(i);
        }
    }
    while pts.len() > 1 && same(pts[0], pts[pts.len() - 1]) {
        pts.pop();
        index.pop();
    }
    if pts.len() < 3 || diam == 0.0 {
        let n = if diam == 0.0 { input.len().min(1) } else { pts.len() };
        return Err(Invalid::says(name.field(), format!("a ring needs at least 3 distinct vertices, got {n}")));
    }
    // All on one line: the line through the first vertex and the farthest.
    let o = pts[0];
    let dist = |p: &[f64; 2]| (p[0] - o[0]).hypot(p[1] - o[1]);
    let far = pts.iter().copied().max_by(|a, b| dist(a).total_cmp(&dist(b))).unwrap_or(o);
    let d = [far[0] - o[0], far[1] - o[1]];
    let len = d[0].hypot(d[1]);
    if pts.iter().all(|p| ((p[0] - o[0]) * d[1] - (p[1] - o[1]) * d[0]).abs() <= REL_TOL * diam * len) {
        return Err(Invalid::says(name.field(), "the ring has zero area (its vertices are collinear)"));
    }
    Ok(Ring { name, pts, index })
}

/// How two segments meet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Meet {
    Apart,
    /// In one point (within the tolerance).
    Touch,
    /// Crossing each other, or overlapping along a piece of positive length.
    Cross,
}

fn meet(a0: [f64; 2], a1: [f64; 2], b0: [f64; 2], b1: [f64; 2], tol: f64) -> Meet {
    let side = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        let d = [q[0] - p[0], q[1] - p[1]];
        ((r[1] - p[1]) * d[0] - (r[0] - p[0]) * d[1]) / d[0].hypot(d[1])
    };
    let (d1, d2) = (side(a0, a1, b0), side(a0, a1, b1));
    let (d3, d4) = (side(b0, b1, a0), side(b0, b1, a1));
    if d1.abs() <= tol && d2.abs() <= tol {
        // Collinear: overlap of the projections on a's direction.
        let d = [a1[0] - a0[0], a1[1] - a0[1]];
        let len = d[0].hypot(d[1]);
        let t = |p: [f64; 2]| ((p[0] - a0[0]) * d[0] + (p[1] - a0[1]) * d[1]) / len;
        let (s0, s1) = (t(b0).min(t(b1)), t(b0).max(t(b1)));
        let overlap = s1.min(len) - s0.max(0.0);
        return if overlap > tol {
            Meet::Cross
        } else if overlap >= -tol {
            Meet::Touch
        } else {
            Meet::Apart
        };
    }
    let opposite = |x: f64, y: f64| (x > tol && y < -tol) || (x < -tol && y > tol);
    if opposite(d1, d2) && opposite(d3, d4) {
        return Meet::Cross;
    }
    let on = |p: [f64; 2], q0: [f64; 2], q1: [f64; 2]| {
        let d = [q1[0] - q0[0], q1[1] - q0[1]];
        let t = (((p[0] - q0[0]) * d[0] + (p[1] - q0[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1])).clamp(0.0, 1.0);
        (q0[0] + t * d[0] - p[0]).hypot(q0[1] + t * d[1] - p[1]) <= tol
    };
    if on(b0, a0, a1) || on(b1, a0, a1) || on(a0, b0, b1) || on(a1, b0, b1) { Meet::Touch } else { Meet::Apart }
}

/// The first pair of edges that make a ring non-simple or two rings cross:
/// within a ring any meeting of edges that are not neighbours (and a
/// neighbour folding back over the other); between rings a crossing or a
/// shared piece of edge (rings may touch in isolated points). Edges are
/// compared within a sweep over `x`.
fn crossing_edges(rings: &[Ring], tol: f64) -> Option<Invalid> {
    struct Edge {
        ring: usize,
        i: usize,
        x: [f64; 2],
        y: [f64; 2],
    }
    let mut edges = Vec::new();
    for (r, ring) in rings.iter().enumerate() {
        let n = ring.pts.len();
        for i in 0..n {
            let (p, q) = (ring.pts[i], ring.pts[(i + 1) % n]);
            edges.push(Edge {
                ring: r,
                i,
                x: [p[0].min(q[0]) - tol, p[0].max(q[0]) + tol],
                y: [p[1].min(q[1]) - tol, p[1].max(q[1]) + tol],
            });
        }
    }
    edges.sort_by(|a, b| a.x[0].total_cmp(&b.x[0]));
    let seg = |e: &Edge| {
        let pts = &rings[e.ring].pts;
        (pts[e.i], pts[(e.i + 1) % pts.len()])
    };
    let mut active: Vec<usize> = Vec::new();
    for k in 0..edges.len() {
        let e = &edges[k];
        active.retain(|&j| edges[j].x[1] >= e.x[0]);
        for &j in &active {
            let f = &edges[j];
            if f.y[1] < e.y[0] || e.y[1] < f.y[0] {
                continue;
            }
            let (a0, a1) = seg(e);
            let (b0, b1) = seg(f);
            let m = meet(a0, a1, b0, b1, tol);
            if m == Meet::Apart {
                continue;
            }
            let (lo, hi) = if (e.ring, e.i) < (f.ring, f.i) { (e, f) } else { (f, e) };
            let ring = &rings[lo.ring];
            let n = ring.pts.len();
            let edge = |r: &Ring, i: usize| format!("the edge from vertex {} to {}", r.index[i], r.index[(i + 1) % r.pts.len()]);
            if lo.ring == hi.ring {
                let neighbours = hi.i == lo.i + 1 || (lo.i == 0 && hi.i == n - 1);
                if neighbours {
                    // Neighbours share a vertex; they fail only by folding back.
                    if m == Meet::Cross {
                        let shared = if hi.i == lo.i + 1 { hi.i } else { 0 };
                        return Some(Invalid::says(
                            ring.vertex_field(shared),
                            "the ring folds back on itself at this vertex (its two edges overlap)",
                        ));
                    }
                    continue;
                }
                return Some(Invalid::says(
                    ring.vertex_field(lo.i),
                    format!(
                        "the ring intersects itself: {} {} {}",
                        edge(ring, lo.i),
                        if m == Meet::Cross { "crosses" } else { "touches" },
                        edge(ring, hi.i)
                    ),
                ));
            }
            if m == Meet::Cross {
                // The later ring is named: a hole or part crossing what came before it.
                let other = &rings[hi.ring];
                return Some(Invalid::new(
                    other.vertex_field(hi.i),
                    Reason::mentions(format!("{} of this ring crosses {} of ", edge(other, hi.i), edge(ring, lo.i)), ring.name.field(), ""),
                ));
            }
        }
        active.push(k);
    }
    None
}

/// Winding number of the closed ring `pts` around `p`, or `None` when `p`
/// is on the ring (within `tol`).
fn winding(pts: &[[f64; 2]], p: [f64; 2], tol: f64) -> Option<i32> {
    let n = pts.len();
    let mut w = 0;
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let t = (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1])).clamp(0.0, 1.0);
        if (a[0] + t * d[0] - p[0]).hypot(a[1] + t * d[1] - p[1]) <= tol {
            return None;
        }
        let cross = d[0] * (p[1] - a[1]) - d[1] * (p[0] - a[0]);
        if a[1] <= p[1] {
            if b[1] > p[1] && cross > 0.0 {
                w += 1;
            }
        } else if b[1] <= p[1] && cross < 0.0 {
            w -= 1;
        }
    }
    Some(w)
}

/// Whether the ring `r` lies inside the closed ring `pts`, knowing that the
/// two do not cross: decided by the first vertex or edge midpoint of `r`
/// that is not on `pts`. A ring lying wholly on `pts` is inside it.
fn ring_inside(r: &Ring, pts: &[[f64; 2]], tol: f64) -> bool {
    let n = r.pts.len();
    let probes = (0..n).map(|i| r.pts[i]).chain((0..n).map(|i| {
        let (a, b) = (r.pts[i], r.pts[(i + 1) % n]);
        [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
    }));
    for p in probes {
        if let Some(w) = winding(pts, p, tol) {
            return w != 0;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn region(outer: &[[f64; 2]], holes: &[&[[f64; 2]]]) -> Result<Region, Vec<Invalid>> {
        let shape = PolygonShape { vertices: outer.to_vec(), holes: holes.iter().map(|h| h.to_vec()).collect() };
        validate_region(&[shape], false)
    }

    const OUTER: RingField = RingField { part: None, hole: None };

    fn hole(k: usize) -> RingField {
        RingField { part: None, hole: Some(k) }
    }

    fn ring(r: RingField) -> Field {
        Field::Roi(RoiField::Ring(r))
    }

    fn vertex(r: RingField, i: usize) -> Field {
        Field::Roi(RoiField::Vertex(r, i))
    }

    fn says(e: &Invalid) -> &str {
        match &e.reason {
            Reason::Says(s) => s,
            Reason::Mentions(m) => &m.before,
            other => panic!("{other:?}"),
        }
    }

    const SQUARE: [[f64; 2]; 4] = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];

    #[test]
    fn orients_rings_and_subtracts_holes() {
        let hole = [[2.0, 2.0], [4.0, 2.0], [4.0, 4.0], [2.0, 4.0]];
        let r = region(&SQUARE, &[&hole]).unwrap();
        assert!((r.area() - 96.0).abs() < 1e-9);
        assert!(signed_area(&r.parts()[0].outer) > 0.0 && signed_area(&r.parts()[0].holes[0]) < 0.0);
        assert_eq!(r.hull().len(), 4);
    }

    #[test]
    fn a_hole_may_touch_its_outer_ring_in_a_point() {
        let hole = [[0.0, 5.0], [3.0, 4.0], [3.0, 6.0]];
        assert!(region(&SQUARE, &[&hole]).is_ok());
    }

    #[test]
    fn names_the_ring_and_vertex_of_each_defect() {
        let f = |r: Result<Region, Vec<Invalid>>| r.unwrap_err()[0].field;
        let bow = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [10.0, 10.0]];
        let e = region(&bow, &[]).unwrap_err();
        assert_eq!(e[0].field, vertex(OUTER, 1));
        assert!(says(&e[0]).contains("from vertex 1 to 2 crosses the edge from vertex 3 to 0"), "{:?}", e[0]);
        let outside = [[20.0, 20.0], [30.0, 20.0], [30.0, 30.0]];
        assert_eq!(f(region(&SQUARE, &[&outside])), ring(hole(0)));
        let crossing = [[5.0, 5.0], [15.0, 5.0], [15.0, 6.0]];
        let e = region(&SQUARE, &[&crossing]).unwrap_err();
        assert_eq!(e[0].field, vertex(hole(0), 0));
        assert!(says(&e[0]).contains("crosses the edge from vertex 1 to 2 of "), "{:?}", e[0]);
        assert!(matches!(&e[0].reason, Reason::Mentions(m) if m.other == ring(OUTER)), "{:?}", e[0]);
        let a = [[1.0, 1.0], [5.0, 1.0], [5.0, 5.0], [1.0, 5.0]];
        let b = [[2.0, 2.0], [3.0, 2.0], [3.0, 3.0]];
        assert_eq!(f(region(&SQUARE, &[&a, &b])), ring(hole(1)));
        assert_eq!(f(region(&SQUARE, &[&[[1.0, 1.0], [2.0, 2.0]]])), ring(hole(0)));
        let spike = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [12.0, 10.0], [0.0, 10.0]];
        assert!(matches!(f(region(&spike, &[])), Field::Roi(RoiField::Vertex(OUTER, _))));
        let parts = [PolygonShape { vertices: SQUARE.to_vec(), holes: vec![] }, PolygonShape { vertices: a.to_vec(), holes: vec![] }];
        assert_eq!(validate_region(&parts, true).unwrap_err()[0].field, ring(RingField { part: Some(1), hole: None }));
        let nan = [[0.0, 0.0], [f64::NAN, 0.0], [1.0, 1.0]];
        assert_eq!(f(region(&SQUARE, &[&nan])), vertex(hole(0), 1));
    }

    #[test]
    fn an_island_in_a_lake_is_not_an_overlap() {
        let lake = [[2.0, 2.0], [8.0, 2.0], [8.0, 8.0], [2.0, 8.0]];
        let island = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]];
        let parts = [
            PolygonShape { vertices: SQUARE.to_vec(), holes: vec![lake.to_vec()] },
            PolygonShape { vertices: island.to_vec(), holes: vec![] },
        ];
        let r = validate_region(&parts, true).unwrap();
        assert!((r.area() - (100.0 - 36.0 + 4.0)).abs() < 1e-9);
    }
}
