//! A region (concave rings, holes, several parts) seen on the VSS, and the
//! connected components of its zonal slices.
//!
//! Every edge is a great-circle arc on the VSS whose latitude peaks at most
//! once inside it (Theorem 3, the tangent case), so splitting each edge
//! there leaves pieces along which latitude is monotone: a piece meets a
//! parallel at most once, exactly when its ends lie on either side. A band
//! `[lo, hi]` then cuts every ring into arcs inside the band, and every
//! parallel into intervals inside the region; arcs and intervals join at
//! the crossings, and the closed curves they form are the outer boundaries
//! of the slice's components (a ring lying wholly inside the band is a
//! component of its own when it is an outer ring, and a hole of one that
//! cannot hold an extreme when it is a hole).
//!
//! On a component's boundary the caliper functions `lon ± g(lat)/2` are
//! extreme at the ends of its arcs and intervals or at vertices (their
//! level sets are straight ground lines), so the component's support
//! points are its crossings and the vertices on its arcs.

use super::{Shape, SphereRoi, sphere};
use crate::geometry::{signed_area, split_by_line};

/// One ring in local offsets, its edges split where their latitude peaks.
#[derive(Debug, Clone)]
pub(crate) struct SphereRing {
    pts: Vec<[f64; 2]>,
    lat: Vec<f64>,
    hole: bool,
}

/// The point inside the segment `p0 → p1` where its latitude is
/// stationary, if there is one: the stationary point of `a/|(a, b, h)|`
/// along `a + τ da, b + τ db` is linear in `τ`.
pub(super) fn edge_peak(p0: [f64; 2], p1: [f64; 2], h: f64) -> Option<[f64; 2]> {
    let (da, db) = (p1[0] - p0[0], p1[1] - p0[1]);
    let den = db * (da * p0[1] - p0[0] * db);
    if den == 0.0 {
        return None;
    }
    let tau = -(da * (p0[1] * p0[1] + h * h) - p0[0] * p0[1] * db) / den;
    (tau > 0.0 && tau < 1.0).then(|| [p0[0] + tau * da, p0[1] + tau * db])
}

/// The region of local rings `(points, is_hole)` at altitude `h`.
pub(super) fn prepare(h: f64, rings: Vec<(Vec<[f64; 2]>, bool)>) -> SphereRoi {
    let mut out = Vec::with_capacity(rings.len());
    let mut lo = (f64::INFINITY, [0.0; 2]);
    let mut hi = (f64::NEG_INFINITY, [0.0; 2]);
    let (mut lon_min, mut lon_max) = (f64::INFINITY, f64::NEG_INFINITY);
    for (ring, hole) in rings {
        let n = ring.len();
        let mut pts = Vec::with_capacity(n + 4);
        for i in 0..n {
            pts.push(ring[i]);
            if let Some(p) = edge_peak(ring[i], ring[(i + 1) % n], h) {
                pts.push(p);
            }
        }
        let lat: Vec<f64> = pts.iter().map(|&p| sphere(h, p).0).collect();
        for (&l, &p) in lat.iter().zip(&pts) {
            if l < lo.0 {
                lo = (l, p);
            }
            if l > hi.0 {
                hi = (l, p);
            }
            let lon = p[1].atan2(h);
            lon_min = lon_min.min(lon);
            lon_max = lon_max.max(lon);
        }
        out.push(SphereRing { pts, lat, hole });
    }
    SphereRoi { shape: Shape::Region { rings: out }, h, lat_min: lo.0, lat_max: hi.0, lon_min, lon_max, extreme_pts: [lo.1, hi.1] }
}

/// Where a latitude lies relative to the closed band `[lo, hi]`.
fn class(l: f64, lo: f64, hi: f64) -> u8 {
    if l < lo {
        0
    } else if l > hi {
        2
    } else {
        1
    }
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra.max(rb)] = ra.min(rb);
    }
}

/// The crossing of a monotone piece with the parallel `c`, bracketed by its
/// end `inside` (on the band's side of the parallel: above it when
/// `below`, the parallel being the band's lower edge) and its end
/// `outside`. The point returned is on the band's side. Returns its `b`.
fn crossing(h: f64, inside: [f64; 2], outside: [f64; 2], c: f64, below: bool) -> f64 {
    let sc = c.sin();
    let d = [outside[0] - inside[0], outside[1] - inside[1]];
    let at = |t: f64| [inside[0] + t * d[0], inside[1] + t * d[1]];
    // sin(lat) = a / |(a, b, h)|, monotone along the piece; ≥ 0 inside.
    let f = |t: f64| {
        let p = at(t);
        let s = p[0] / (p[0] * p[0] + p[1] * p[1] + h * h).sqrt();
        if below { s - sc } else { sc - s }
    };
    let (f0, f1) = (f(0.0), f(1.0));
    if f0 <= 0.0 {
        return inside[1];
    }
    if f1 >= 0.0 {
        return outside[1];
    }
    let t = crate::numerics::illinois(f, (0.0, f0), (1.0, f1), 100, Some(1e-15), |fx, _| (0.0..=1e-16).contains(&fx));
    at(t)[1]
}

impl SphereRing {
    /// Walk the ring through the band: crossings become nodes (pushed on
    /// `nodes` with the parallel they lie on), each arc inside the band
    /// joins its two end nodes, and the arc's vertices are support points
    /// of the component its first node ends up in.
    fn walk(&self, h: f64, lo: f64, hi: f64, nodes: &mut Nodes) {
        let n = self.pts.len();
        let cls: Vec<u8> = self.lat.iter().map(|&l| class(l, lo, hi)).collect();
        let Some(start) = cls.iter().position(|&c| c != 1) else {
            if !self.hole {
                let id = nodes.isolated();
                for (i, p) in self.pts.iter().enumerate() {
                    nodes.support.push((id, self.lat[i], p[1]));
                }
            }
            return;
        };
        let mut open: Option<usize> = None;
        for k in 0..n {
            let i = (start + k) % n;
            let j = (i + 1) % n;
            let (ci, cj) = (cls[i], cls[j]);
            let (p, q) = (self.pts[i], self.pts[j]);
            if ci != cj {
                // Crossings along the piece in order from p to q: `true`
                // for the parallel `lo`, `false` for `hi`.
                let events: &[bool] = match (ci, cj) {
                    (0, 1) | (1, 0) => &[true],
                    (1, 2) | (2, 1) => &[false],
                    (0, 2) => &[true, false],
                    _ => &[false, true],
                };
                for &below in events {
                    let c = if below { lo } else { hi };
                    // The end on the band's side of this parallel brackets
                    // the crossing with the other end.
                    let p_inside = if below { ci >= 1 } else { ci <= 1 };
                    let (inside, outside) = if p_inside { (p, q) } else { (q, p) };
                    let b = crossing(h, inside, outside, c, below);
                    let id = nodes.push(below, b);
                    nodes.support.push((id, c, b));
                    match open.take() {
                        None => open = Some(id),
                        Some(first) => nodes.join(first, id),
                    }
                }
            }
            if cj == 1
                && let Some(first) = open
            {
                nodes.support.push((first, self.lat[j], q[1]));
            }
        }
    }
}

/// The crossings and support points of one band, and how they join.
#[derive(Debug, Default)]
struct Nodes {
    /// `(below, b)` of each node: on the parallel `lo` (below) or `hi`.
    at: Vec<(bool, f64)>,
    parent: Vec<usize>,
    /// `(node, lat, b)`.
    support: Vec<(usize, f64, f64)>,
}

impl Nodes {
    fn push(&mut self, below: bool, b: f64) -> usize {
        let id = self.parent.len();
        self.at.push((below, b));
        self.parent.push(id);
        id
    }

    fn isolated(&mut self) -> usize {
        let id = self.parent.len();
        self.at.push((false, f64::NAN));
        self.parent.push(id);
        id
    }

    fn join(&mut self, a: usize, b: usize) {
        union(&mut self.parent, a, b);
    }
}

impl SphereRoi {
    /// The connected components of the zonal slice between the parallels
    /// `lo` and `hi`: calls `add(component, lat, b)` for every support
    /// point and returns the number of components (numbered from 0).
    pub(crate) fn slice_components(&self, lo: f64, hi: f64, mut add: impl FnMut(usize, f64, f64)) -> usize {
        let Shape::Region { rings } = &self.shape else {
            // Circles and convex polygons go through `zonal_caliper`.
            return 0;
        };
        if hi < self.lat_min || lo > self.lat_max {
            return 0;
        }
        let mut nodes = Nodes::default();
        for ring in rings {
            ring.walk(self.h, lo, hi, &mut nodes);
        }
        for below in [true, false] {
            let mut on: Vec<(f64, usize)> =
                nodes.at.iter().enumerate().filter(|(_, (bl, b))| *bl == below && !b.is_nan()).map(|(i, &(_, b))| (b, i)).collect();
            on.sort_by(|x, y| x.0.total_cmp(&y.0));
            if on.len() % 2 == 1 {
                // Only rounding can make the count odd: joining everything
                // on the parallel is still a cover.
                for w in on.windows(2) {
                    nodes.join(w[0].1, w[1].1);
                }
                continue;
            }
            for pair in on.chunks(2) {
                nodes.join(pair[0].1, pair[1].1);
            }
        }
        let mut label = vec![usize::MAX; nodes.parent.len()];
        let mut count = 0;
        for &(node, lat, b) in &nodes.support {
            let root = find(&mut nodes.parent, node);
            if label[root] == usize::MAX {
                label[root] = count;
                count += 1;
            }
            add(label[root], lat, b);
        }
        count
    }

    /// Area of the region inside the convex quadrilateral `quad` (local
    /// offsets): each ring clipped by the quadrilateral's half-planes in turn
    /// (Sutherland–Hodgman), their signed areas summed (outer rings and holes
    /// wind opposite ways). A concave ring's clipped ring may run along the
    /// quadrilateral's edges both ways, which adds nothing to its signed
    /// area, so the sum is exact.
    pub(super) fn region_overlap(&self, quad: &[[f64; 2]; 4]) -> f64 {
        let Shape::Region { rings } = &self.shape else { return 0.0 };
        let mut q = *quad;
        if signed_area(&q) < 0.0 {
            q.reverse();
        }
        let mut total = 0.0;
        let (mut buf, mut inside, mut outside) = (Vec::new(), Vec::new(), Vec::new());
        for ring in rings {
            buf.clear();
            buf.extend_from_slice(&ring.pts);
            for e in 0..4 {
                split_by_line(&buf, q[e], q[(e + 1) % 4], &mut inside, &mut outside);
                std::mem::swap(&mut buf, &mut inside);
                if buf.is_empty() {
                    break;
                }
            }
            total += signed_area(&buf);
        }
        total.abs()
    }
}
