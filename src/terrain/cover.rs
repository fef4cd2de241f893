//! Whether stares taken from several camera positions cover an ROI on a
//! terrain, exactly. One image plane charts the directions of one camera
//! only (`seen.rs`); stares from a moving platform are checked on the
//! surface itself instead.
//!
//! Each surface triangle is planar, and a stare's frustum is a convex cone
//! bounded by four planes through the camera, so the part of a triangle
//! inside a frustum is the triangle clipped by four linear functions: a
//! convex polygon, computed in the triangle's own barycentric coordinates
//! (where the functions stay linear and the numbers well scaled). A
//! triangle inside one frustum is covered outright; the others are covered
//! when the clipped polygons leave nothing of the triangle's part in the
//! ROI, by exact polygon differences.

use super::scan::Scanlines;
use super::surface::Surface;
use crate::budget::{Budget, Cancelled};
use geo::{Area, BooleanOps, BoundingRect, Coord, LineString, MultiPolygon, Polygon};
use std::collections::HashSet;

/// A stare's frustum: the pyramid of the sensor's four corner rays from
/// the camera, in ENU metres.
#[derive(Debug, Clone, Copy)]
pub struct Frustum {
    apex: [f64; 3],
    /// Inward normals of the four side planes through the apex.
    normals: [[f64; 3]; 4],
    /// Horizontal ENU box holding the frustum between the mesh's lowest
    /// and highest points.
    bbox: [f64; 4],
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

impl Frustum {
    /// The frustum of the corner rays `corners` (ENU directions, in order
    /// around the sensor) from `apex`, bounded for heights in `z_range`;
    /// `None` when a corner ray does not point down to below `z_range`'s
    /// top (its footprint is unbounded).
    pub fn new(apex: [f64; 3], corners: [[f64; 3]; 4], z_range: [f64; 2]) -> Option<Frustum> {
        let axis = corners.iter().fold([0.0; 3], |s, c| [s[0] + c[0], s[1] + c[1], s[2] + c[2]]);
        let mut normals = [[0.0; 3]; 4];
        for (k, n) in normals.iter_mut().enumerate() {
            let c = cross(corners[k], corners[(k + 1) % 4]);
            *n = if dot(c, axis) >= 0.0 { c } else { [-c[0], -c[1], -c[2]] };
        }
        let mut bbox = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        for d in corners {
            for z in z_range {
                if d[2] >= 0.0 || z >= apex[2] {
                    return None;
                }
                let t = (z - apex[2]) / d[2];
                let (x, y) = (apex[0] + t * d[0], apex[1] + t * d[1]);
                bbox = [bbox[0].min(x), bbox[1].min(y), bbox[2].max(x), bbox[3].max(y)];
            }
        }
        bbox.iter().all(|v| v.is_finite()).then_some(Frustum { apex, normals, bbox })
    }

    /// The four side functions at `p` (all ≥ 0 inside).
    fn sides(&self, p: [f64; 3]) -> [f64; 4] {
        let d = sub(p, self.apex);
        self.normals.map(|n| dot(n, d))
    }
}

/// One surface triangle under the ROI.
#[derive(Debug, Clone)]
struct Piece {
    /// Its corners in ENU.
    enu: [[f64; 3]; 3],
    /// Its horizontal ENU box.
    bbox: [f64; 4],
    /// Its map area.
    area: f64,
    /// Its part in the ROI in barycentric coordinates, when the ROI's
    /// boundary crosses it (`None`: all of it).
    part: Option<MultiPolygon<f64>>,
    /// The part's share of the triangle.
    share: f64,
}

/// The surface triangles under an ROI, ready to be checked against frusta.
#[derive(Debug, Clone)]
pub struct RoiMesh {
    pieces: Vec<Piece>,
    /// The ROI's map area (the sum of its pieces').
    area: f64,
    /// Lowest and highest ENU height of the pieces' corners.
    z_range: [f64; 2],
}

/// The triangle a map point lies on: its cell's column and row, and 0 for
/// the south-east half, 1 for the north-west one (as
/// [`Surface::triangles`] orders them).
fn triangle_of(surface: &Surface, p: [f64; 2]) -> (i64, i64, u8) {
    let [u, v] = surface.grid_coords(p);
    let (i, j) = (u.floor(), v.floor());
    (i as i64, j as i64, u8::from(u - i < v - j))
}

/// Barycentric coordinates of the map point `p` in the triangle `m`.
fn barycentric(m: &[[f64; 2]; 3], p: Coord<f64>) -> Coord<f64> {
    let (e1, e2) = ([m[1][0] - m[0][0], m[1][1] - m[0][1]], [m[2][0] - m[0][0], m[2][1] - m[0][1]]);
    let det = e1[0] * e2[1] - e1[1] * e2[0];
    let (dx, dy) = (p.x - m[0][0], p.y - m[0][1]);
    Coord { x: (dx * e2[1] - dy * e2[0]) / det, y: (e1[0] * dy - e1[1] * dx) / det }
}

fn polygon(points: &[[f64; 2]]) -> Polygon<f64> {
    Polygon::new(LineString(points.iter().map(|p| Coord { x: p[0], y: p[1] }).collect()), vec![])
}

/// Most triangles a mesh holds (about 150 bytes each): a 2 km ROI on a 25
/// m grid has some 13 000, a 15 km one 720 000.
pub const MAX_MESH_TRIANGLES: usize = 1_000_000;

impl RoiMesh {
    /// How many triangles [`RoiMesh::new`] walks for `roi` on `surface`
    /// at most (the grid cells under its bounding box, two each), counted
    /// without walking them.
    pub fn triangles_at_most(surface: &Surface, roi: &MultiPolygon<f64>) -> usize {
        let Some(r) = roi.bounding_rect() else { return 0 };
        let (lo, hi) = (surface.grid_coords([r.min().x, r.min().y]), surface.grid_coords([r.max().x, r.max().y]));
        let cells = |a: f64, b: f64| (b.floor() - a.floor() + 1.0).max(0.0);
        let n = 2.0 * cells(lo[0], hi[0]) * cells(lo[1], hi[1]);
        if n.is_finite() { n.min(usize::MAX as f64) as usize } else { usize::MAX }
    }

    /// The triangles of `surface` under `roi` (map coordinates, as
    /// [`super::seen()`] takes it).
    pub fn new(surface: &Surface, roi: &MultiPolygon<f64>, budget: &Budget) -> Result<RoiMesh, Cancelled> {
        // Triangles the ROI's boundary crosses: between two crossings of
        // a grid line or diagonal an edge stays on one triangle.
        let mut crossed = HashSet::new();
        for poly in &roi.0 {
            for ring in std::iter::once(poly.exterior()).chain(poly.interiors()) {
                for l in ring.lines() {
                    let (a, b) = ([l.start.x, l.start.y], [l.end.x, l.end.y]);
                    let ts = surface.crossings(a, b);
                    for w in ts.windows(2) {
                        let t = 0.5 * (w[0] + w[1]);
                        crossed.insert(triangle_of(surface, [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]));
                    }
                }
            }
        }
        let (lo, hi) = match roi.bounding_rect() {
            Some(r) => (surface.grid_coords([r.min().x, r.min().y]), surface.grid_coords([r.max().x, r.max().y])),
            None => return Ok(RoiMesh { pieces: Vec::new(), area: 0.0, z_range: [0.0, 0.0] }),
        };
        let mut pieces = Vec::new();
        let mut z_range = [f64::INFINITY, f64::NEG_INFINITY];
        // South-east and north-west centroids lie on lines of their own:
        // one scan for each keeps a row's line.
        let mut scans = [Scanlines::new(roi), Scanlines::new(roi)];
        for (n, tri) in surface.triangles(lo, hi).enumerate() {
            budget.check_every(n, 64)?;
            let g = tri.map(|(g, _)| g);
            let m = g.map(|g| surface.map_point(g));
            let centroid = [(m[0][0] + m[1][0] + m[2][0]) / 3.0, (m[0][1] + m[1][1] + m[2][1]) / 3.0];
            let key = (g[0][0] as i64, g[0][1] as i64, u8::from(g[1][1] > g[0][1]));
            let part = if crossed.contains(&key) {
                let tri_map = polygon(&[m[0], m[1], m[2], m[0]]);
                let clipped = MultiPolygon(vec![tri_map]).intersection(roi);
                let uv = MultiPolygon(
                    clipped
                        .0
                        .iter()
                        .map(|p| {
                            let ring = |l: &LineString<f64>| LineString(l.0.iter().map(|&c| barycentric(&m, c)).collect());
                            Polygon::new(ring(p.exterior()), p.interiors().iter().map(ring).collect())
                        })
                        .collect(),
                );
                if uv.unsigned_area() <= 0.0 {
                    continue;
                }
                Some(uv)
            } else if scans[usize::from(key.2)].contains(centroid) {
                None
            } else {
                continue;
            };
            let enu = [0, 1, 2].map(|k| surface.lift(m[k], tri[k].1));
            for q in &enu {
                z_range = [z_range[0].min(q[2]), z_range[1].max(q[2])];
            }
            let bbox = [
                enu.iter().map(|q| q[0]).fold(f64::INFINITY, f64::min),
                enu.iter().map(|q| q[1]).fold(f64::INFINITY, f64::min),
                enu.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max),
                enu.iter().map(|q| q[1]).fold(f64::NEG_INFINITY, f64::max),
            ];
            let area = polygon(&[m[0], m[1], m[2], m[0]]).unsigned_area();
            // The unit triangle's area is 1/2.
            let share = part.as_ref().map_or(1.0, |p| 2.0 * p.unsigned_area());
            pieces.push(Piece { enu, bbox, area, part, share });
        }
        let area = pieces.iter().map(|p| p.area * p.share).sum();
        Ok(RoiMesh { pieces, area, z_range })
    }

    /// Lowest and highest ENU height of the ROI's surface.
    pub fn z_range(&self) -> [f64; 2] {
        self.z_range
    }

    /// The share of the ROI's map area inside some frustum, exactly (to
    /// the polygon engine's rounding); it stops counting, and answers
    /// below `1 − tolerance`, once more than `tolerance` of the area is
    /// left out.
    pub fn coverage_rate(&self, frusta: &[Frustum], tolerance: f64, budget: &Budget) -> Result<f64, Cancelled> {
        if self.area <= 0.0 {
            return Ok(1.0);
        }
        let mut missed = 0.0;
        let mut last = 0;
        let unit = MultiPolygon(vec![polygon(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])]);
        let meets =
            |f: &Frustum, p: &Piece| f.bbox[0] <= p.bbox[2] && p.bbox[0] <= f.bbox[2] && f.bbox[1] <= p.bbox[3] && p.bbox[1] <= f.bbox[3];
        for (n, p) in self.pieces.iter().enumerate() {
            budget.check_every(n, 256)?;
            // Neighbouring triangles mostly lie in the same stare: the last
            // one that held a triangle is tried first.
            let holds = |f: &Frustum| meets(f, p) && p.enu.iter().all(|&q| f.sides(q).iter().all(|&s| s >= 0.0));
            if frusta.get(last).is_some_and(holds) {
                continue;
            }
            if let Some(k) = frusta.iter().position(holds) {
                last = k;
                continue;
            }
            let mut left = p.part.clone().unwrap_or_else(|| unit.clone());
            for f in frusta.iter().filter(|f| meets(f, p)) {
                let values = p.enu.map(|q| f.sides(q));
                if (0..4).any(|k| values.iter().all(|v| v[k] < 0.0)) {
                    continue;
                }
                let clip = clip_unit(&values);
                if clip.len() < 3 {
                    continue;
                }
                let mut ring = clip;
                ring.push(ring[0]);
                left = left.difference(&MultiPolygon(vec![polygon(&ring)]));
                if left.0.is_empty() {
                    break;
                }
            }
            missed += 2.0 * left.unsigned_area() * p.area;
            if missed > tolerance * self.area {
                return Ok((1.0 - missed / self.area).min(1.0 - tolerance));
            }
        }
        Ok(1.0 - missed / self.area)
    }
}

/// The unit triangle `(0,0), (1,0), (0,1)` clipped to where four linear
/// functions, given by their values at its corners, are all ≥ 0.
fn clip_unit(values: &[[f64; 4]; 3]) -> Vec<[f64; 2]> {
    let corners = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    let mut poly: Vec<([f64; 2], [f64; 4])> = corners.iter().zip(values).map(|(&c, &v)| (c, v)).collect();
    for k in 0..4 {
        let mut out = Vec::with_capacity(poly.len() + 1);
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let (fa, fb) = (a.1[k], b.1[k]);
            if fa >= 0.0 {
                out.push(a);
            }
            if (fa >= 0.0) != (fb >= 0.0) {
                let t = fa / (fa - fb);
                let lerp = |x: f64, y: f64| x + t * (y - x);
                out.push(([lerp(a.0[0], b.0[0]), lerp(a.0[1], b.0[1])], [0, 1, 2, 3].map(|j| lerp(a.1[j], b.1[j]))));
            }
        }
        poly = out;
        if poly.is_empty() {
            break;
        }
    }
    poly.into_iter().map(|(p, _)| p).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::{HeightGrid, MapFrame};
    use std::sync::Arc;

    /// A plane `z = 0.1 x + 20` on a 10 m grid (planar, so a frustum's
    /// footprint on it is a quadrilateral computed here independently).
    fn surface() -> Surface {
        let rows: Vec<Vec<f64>> = (0..=40).map(|_| (0..=40).map(|i| 0.1 * f64::from(i) * 10.0 + 20.0).collect()).collect();
        Surface::new(Arc::new(HeightGrid::new([0.0, 0.0], [10.0, 10.0], &rows).unwrap()), MapFrame::Local)
    }

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> LineString<f64> {
        LineString(vec![
            Coord { x: x0, y: y0 },
            Coord { x: x1, y: y0 },
            Coord { x: x1, y: y1 },
            Coord { x: x0, y: y1 },
            Coord { x: x0, y: y0 },
        ])
    }

    #[test]
    fn coverage_by_frusta_is_the_clipped_area_of_their_footprints() {
        let s = surface();
        // An ROI off the grid lines, with a hole.
        let roi = MultiPolygon(vec![Polygon::new(square(33.3, 41.7, 351.1, 288.8), vec![square(150.5, 120.25, 190.0, 170.0)])]);
        let mesh = RoiMesh::new(&s, &roi, &Budget::unlimited()).unwrap();
        // Cameras 1000 m up looking straight down, tilted a little so the
        // side planes are not axis-aligned.
        let camera = |x: f64, y: f64| -> (Frustum, Polygon<f64>) {
            let apex = [x, y, 1000.0];
            let rays = [[0.1, 0.08, -1.0], [0.1, -0.08, -1.0], [-0.12, -0.08, -1.0], [-0.12, 0.08, -1.0]]
                .map(|d: [f64; 3]| [d[0] + 0.02, d[1] + 0.01 * d[0], d[2]]);
            // Where each corner ray meets z = 0.1 x + 20.
            let on_plane: Vec<Coord<f64>> = rays
                .iter()
                .map(|d| {
                    let t = (0.1 * apex[0] + 20.0 - apex[2]) / (d[2] - 0.1 * d[0]);
                    Coord { x: apex[0] + t * d[0], y: apex[1] + t * d[1] }
                })
                .collect();
            let mut ring = on_plane.clone();
            ring.push(on_plane[0]);
            (Frustum::new(apex, rays, mesh.z_range()).unwrap(), Polygon::new(LineString(ring), vec![]))
        };
        let (fa, pa) = camera(120.0, 130.0);
        let (fb, pb) = camera(250.0, 190.0);
        let (fc, pc) = camera(180.0, 330.0);
        let frusta = [fa, fb, fc];
        let union = MultiPolygon(vec![pa]).union(&MultiPolygon(vec![pb])).union(&MultiPolygon(vec![pc]));
        let expected = roi.intersection(&union).unsigned_area() / roi.unsigned_area();
        assert!(expected > 0.3 && expected < 0.95, "a partial cover: {expected}");
        let rate = mesh.coverage_rate(&frusta, 1.0, &Budget::unlimited()).unwrap();
        // Both sides round through the polygon engine's integer snapping.
        assert!((rate - expected).abs() < 1e-8, "{rate} by the mesh, {expected} by clipping the footprints");
        // A big enough frustum covers all of it; the mesh's area is the ROI's.
        let all = Frustum::new(
            [190.0, 160.0, 1000.0],
            [[0.3, 0.3, -1.0], [0.3, -0.3, -1.0], [-0.3, -0.3, -1.0], [-0.3, 0.3, -1.0]],
            mesh.z_range(),
        )
        .unwrap();
        assert_eq!(mesh.coverage_rate(&[all], 1e-9, &Budget::unlimited()).unwrap(), 1.0);
        assert!((mesh.area - roi.unsigned_area()).abs() < 1e-6 * roi.unsigned_area());
        // Stopping early still answers below the tolerance.
        assert!(mesh.coverage_rate(&frusta, 1e-9, &Budget::unlimited()).unwrap() < 1.0 - 1e-9);
    }
}
