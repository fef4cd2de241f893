//! The ROI as the camera sees it: the terrain under the ROI projected from
//! the camera onto a horizontal plane below it (docs/geometry.md,
//! "Terrain"). Central projection maps each planar terrain triangle to a
//! triangle on the plane, so a stare covers a terrain point exactly when
//! its footprint on the plane covers the point's image, and the flat
//! region planners cover the image.
//!
//! Where the surface faces away from the camera (a slope steeper than the
//! line of sight) the projection folds: the image of the ROI is then the
//! union of the images of the part that faces the camera and of the part
//! that faces away, each the non-zero winding region of its projected
//! boundary (a projection that keeps or reverses orientation everywhere
//! covers each image point as often as the winding number says).

use super::surface::Surface;
use crate::geometry::PolygonShape;
use geo::{BooleanOps, Coord, LineString, MultiPolygon, Polygon};
use i_overlay::core::fill_rule::FillRule;
use i_overlay::float::simplify::SimplifyShape;

/// The ROI's image and what planning on it needs to know.
#[derive(Debug, Clone, PartialEq)]
pub struct Seen {
    /// The image on the plane `z = plane_z`, ENU metres: parts, each an
    /// outer ring (counter-clockwise) and holes.
    pub parts: Vec<PolygonShape>,
    /// Height of the image plane in ENU, metres: the lowest ROI point.
    pub plane_z: f64,
    /// Highest ROI point in ENU, metres.
    pub top_z: f64,
    /// Farthest ROI point from the camera, metres (the slant range that
    /// bounds the ground sample distance).
    pub max_range: f64,
    /// Whether part of the ROI faces away from the camera.
    pub folds: bool,
    /// Vertices of the projected boundaries before the union.
    pub boundary_vertices: usize,
}

/// Why the ROI has no image.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SeenError {
    /// An ROI edge leaves the surface (outside the grid or over no-data).
    #[error("the ROI's part {part} runs off the terrain (outside its grid or over samples without data) near {at:?}")]
    OffSurface {
        /// Index of the part in the ROI as planned.
        part: usize,
        /// The map point where it happens.
        at: [f64; 2],
    },
    /// The ROI's boundary crosses more grid lines than a plan lifts.
    #[error("the ROI's boundary crosses about {crossings:.0} lines of the terrain's grid, more than the {limit} a plan follows")]
    TooDetailed {
        /// Grid lines and diagonals the boundary crosses, estimated.
        crossings: f64,
        /// [`MAX_BOUNDARY_CROSSINGS`].
        limit: usize,
    },
    /// The camera is not above every ROI point.
    #[error("the camera at {camera_z:.1} m is not above the ROI's highest point at {top_z:.1} m")]
    CameraBelow {
        /// The camera's ENU height.
        camera_z: f64,
        /// The ROI's highest point's.
        top_z: f64,
    },
}

/// Most grid crossings of the ROI's boundary a plan lifts (each one a
/// point of the ROI's image): a 2 km square on a 25 m grid crosses about
/// 640, a 50 km one on a 1″ grid some 13 000.
pub const MAX_BOUNDARY_CROSSINGS: usize = 1_000_000;

/// A ring's densified and lifted points: every crossing with a grid line
/// or diagonal inserted, so that each edge between two of them lies on one
/// triangle; ENU positions.
fn lifted_ring(surface: &Surface, ring: &[[f64; 2]], part: usize) -> Result<Vec<[f64; 3]>, SeenError> {
    let n = ring.len();
    let mut out = Vec::with_capacity(4 * n);
    for k in 0..n {
        let (a, b) = (ring[k], ring[(k + 1) % n]);
        let ts = surface.crossings(a, b);
        for &t in &ts[..ts.len() - 1] {
            let m = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            let q = surface.ground(m).ok_or(SeenError::OffSurface { part, at: m })?;
            out.push(q);
        }
    }
    Ok(out)
}

fn rings_of(mp: &MultiPolygon<f64>) -> Vec<(usize, Vec<[f64; 2]>, bool)> {
    let open = |l: &LineString<f64>| {
        let mut v: Vec<[f64; 2]> = l.0.iter().map(|c| [c.x, c.y]).collect();
        if v.len() > 1 && v.first() == v.last() {
            v.pop();
        }
        v
    };
    let mut out = Vec::new();
    for (i, p) in mp.0.iter().enumerate() {
        out.push((i, open(p.exterior()), true));
        out.extend(p.interiors().iter().map(|h| (i, open(h), false)));
    }
    out
}

fn signed_area(r: &[[f64; 2]]) -> f64 {
    let n = r.len();
    (0..n).map(|i| r[i][0] * r[(i + 1) % n][1] - r[(i + 1) % n][0] * r[i][1]).sum::<f64>() / 2.0
}

fn to_multipolygon(shapes: Vec<Vec<Vec<[f64; 2]>>>) -> MultiPolygon<f64> {
    let line = |r: &Vec<[f64; 2]>| {
        LineString(r.iter().map(|p| Coord { x: p[0], y: p[1] }).chain(r.first().map(|p| Coord { x: p[0], y: p[1] })).collect())
    };
    MultiPolygon(shapes.iter().filter(|s| !s.is_empty()).map(|s| Polygon::new(line(&s[0]), s[1..].iter().map(line).collect())).collect())
}

/// The image of `roi` (map coordinates, outer rings counter-clockwise and
/// holes clockwise, parts in the order errors name them) on `surface`
/// seen from the ENU point `camera`.
pub fn seen(surface: &Surface, roi: &MultiPolygon<f64>, camera: [f64; 3]) -> Result<Seen, SeenError> {
    // Lift every ring first: the heights bound the image plane. The
    // boundary's crossings are counted before any is made.
    let rings = rings_of(roi);
    let crossings: f64 =
        rings.iter().map(|(_, r, _)| (0..r.len()).map(|k| surface.crossings_at_most(r[k], r[(k + 1) % r.len()])).sum::<f64>()).sum();
    if crossings > MAX_BOUNDARY_CROSSINGS as f64 {
        return Err(SeenError::TooDetailed { crossings, limit: MAX_BOUNDARY_CROSSINGS });
    }
    let mut lifted = Vec::with_capacity(rings.len());
    for (part, ring, _) in &rings {
        lifted.push(lifted_ring(surface, ring, *part)?);
    }
    let (mut lo_z, mut hi_z, mut far) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    let mut note = |q: [f64; 3]| {
        lo_z = lo_z.min(q[2]);
        hi_z = hi_z.max(q[2]);
        far = far.max(((q[0] - camera[0]).powi(2) + (q[1] - camera[1]).powi(2) + (q[2] - camera[2]).powi(2)).sqrt());
    };
    lifted.iter().flatten().for_each(|&q| note(q));
    // The grid nodes inside the ROI are the other corners of its pieces:
    // with the boundary's points they hold its extremes of height and range.
    let grid_box = |mp: &MultiPolygon<f64>| {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for (_, r, _) in rings_of(mp) {
            for p in r {
                let g = surface.grid_coords(p);
                lo = [lo[0].min(g[0]), lo[1].min(g[1])];
                hi = [hi[0].max(g[0]), hi[1].max(g[1])];
            }
        }
        (lo, hi)
    };
    let (glo, ghi) = grid_box(roi);
    // Nodes come row by row: one scan of the ROI's edges per row.
    let mut scan = super::scan::Scanlines::new(roi);
    for (m, h) in surface.nodes(glo, ghi) {
        if scan.contains(m) {
            note(surface.lift(m, h));
        }
    }
    if hi_z >= camera[2] {
        return Err(SeenError::CameraBelow { camera_z: camera[2], top_z: hi_z });
    }
    let plane_z = lo_z;
    let project = |q: [f64; 3]| {
        let s = (camera[2] - plane_z) / (camera[2] - q[2]);
        [camera[0] + s * (q[0] - camera[0]), camera[1] + s * (q[1] - camera[1])]
    };
    // Triangles facing away from the camera: their projection reverses
    // the map's orientation.
    let mut away: Vec<Vec<[f64; 2]>> = Vec::new();
    for tri in surface.triangles(glo, ghi) {
        let map: Vec<[f64; 2]> = tri.iter().map(|(g, _)| surface.map_point(*g)).collect();
        let img: Vec<[f64; 2]> = tri.iter().zip(&map).map(|((_, h), m)| project(surface.lift(*m, *h))).collect();
        if signed_area(&img) < 0.0 {
            away.push(map);
        }
    }
    let mut boundary_vertices = 0;
    let mut image_of = |pieces: Vec<Vec<[f64; 3]>>| -> Vec<Vec<Vec<[f64; 2]>>> {
        let contours: Vec<Vec<[f64; 2]>> = pieces.iter().map(|r| r.iter().map(|&q| project(q)).collect()).collect();
        boundary_vertices += contours.iter().map(Vec::len).sum::<usize>();
        contours.simplify_shape(FillRule::NonZero)
    };
    let folds = !away.is_empty();
    let shapes = if !folds {
        image_of(lifted)
    } else {
        let away = to_multipolygon(away.simplify_shape(FillRule::NonZero));
        let facing = roi.difference(&away);
        let averted = roi.intersection(&away);
        let lift_all = |mp: &MultiPolygon<f64>| -> Result<Vec<Vec<[f64; 3]>>, SeenError> {
            rings_of(mp)
                .iter()
                .map(|(part, r, outer)| {
                    // Outer rings counter-clockwise, holes clockwise, as the
                    // winding count needs.
                    let mut r = r.clone();
                    if (signed_area(&r) > 0.0) != *outer {
                        r.reverse();
                    }
                    lifted_ring(surface, &r, *part)
                })
                .collect()
        };
        let mut all = image_of(lift_all(&facing)?);
        all.extend(image_of(lift_all(&averted)?));
        all.simplify_shape(FillRule::NonZero)
    };
    // Slivers the boolean engine leaves where images meet have no area to
    // cover; the region checks refuse them (a hole dropped only grows the
    // region).
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in shapes.iter().flatten().flatten() {
        lo = [lo[0].min(p[0]), lo[1].min(p[1])];
        hi = [hi[0].max(p[0]), hi[1].max(p[1])];
    }
    let sliver = 1e-9 * ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2));
    let parts = shapes
        .into_iter()
        .filter(|s| s.first().is_some_and(|outer| signed_area(outer).abs() > sliver))
        .map(|mut s| {
            let vertices = s.remove(0);
            PolygonShape { vertices, holes: s.into_iter().filter(|h| signed_area(h).abs() > sliver).collect() }
        })
        .collect();
    Ok(Seen { parts, plane_z, top_z: hi_z, max_range: far, folds, boundary_vertices })
}
