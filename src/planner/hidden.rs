//! What of a terrain ROI the camera cannot see (docs/geometry.md,
//! "Terrain"): a point is hidden when its line of sight passes more than
//! [`HIDDEN_BELOW_M`] below the surface. Estimated on a lattice over the
//! ROI's map: the share of lattice points hidden, and the hidden parts as
//! the union of the lattice squares of hidden points, clipped to the ROI.

use super::terrain::OnTerrain;
use geo::{BooleanOps, BoundingRect, Contains, Coord, MultiPolygon, Rect};

/// Most sample points of the occlusion estimate.
pub const OCCLUSION_SAMPLES: usize = 8_192;

/// How far below the surface a line of sight must pass for its point to be
/// hidden, metres (docs/geometry.md).
pub const HIDDEN_BELOW_M: f64 = 0.5;

/// The hidden share of an ROI and where it lies.
#[derive(Debug, Clone, PartialEq)]
pub struct Hidden {
    /// Share of the lattice points inside the ROI that are hidden.
    pub fraction: f64,
    /// Lattice points inside the ROI (with a height).
    pub samples: usize,
    /// The hidden parts in the surface's map coordinates, at the
    /// lattice's resolution: each hidden point stands for its square.
    pub parts: MultiPolygon<f64>,
}

/// The hidden share of the ROI's map area on a regular lattice (at most
/// [`OCCLUSION_SAMPLES`] points over the ROI's bounding box, no finer than
/// half the grid spacing), and the hidden parts.
pub(super) fn hidden(on: &OnTerrain) -> Hidden {
    let s = &on.surface;
    let Some(bb) = on.roi_map.bounding_rect() else { return Hidden { fraction: 0.0, samples: 0, parts: MultiPolygon(vec![]) } };
    let (w, h) = (bb.width(), bb.height());
    let fine = s.spacing()[0].min(s.spacing()[1]) / 2.0;
    let step = fine.max((w * h / OCCLUSION_SAMPLES as f64).sqrt());
    // The highest surface point between the camera and the ROI bounds
    // where a line of sight can pass under it.
    let nadir = on.camera;
    let (nadir_map, _) = s.unlift([nadir[0], nadir[1], 0.0]);
    let lo = s.grid_coords([bb.min().x.min(nadir_map[0]), bb.min().y.min(nadir_map[1])]);
    let hi = s.grid_coords([bb.max().x.max(nadir_map[0]), bb.max().y.max(nadir_map[1])]);
    let top = s.nodes(lo, hi).map(|(_, h)| h).fold(f64::NEG_INFINITY, f64::max) + 1.0;
    let (nx, ny) = ((w / step).ceil().max(1.0) as usize, (h / step).ceil().max(1.0) as usize);
    let (dx, dy) = (w / nx as f64, h / ny as f64);
    let (mut inside, mut hidden) = (0usize, 0usize);
    // Runs of hidden points along each row, as rectangles.
    let mut runs: Vec<geo::Polygon<f64>> = Vec::new();
    for j in 0..ny {
        let y = bb.min().y + j as f64 * dy;
        let mut run: Option<usize> = None;
        for i in 0..=nx {
            let is_hidden = i < nx && {
                let m = [bb.min().x + (i as f64 + 0.5) * dx, y + 0.5 * dy];
                let z = if on.roi_map.contains(&Coord { x: m[0], y: m[1] }) { s.height_at(m) } else { None };
                z.is_some_and(|z| {
                    inside += 1;
                    s.passes_below(on.camera, m, z, top, HIDDEN_BELOW_M)
                })
            };
            match (is_hidden, run) {
                (true, None) => run = Some(i),
                (false, Some(i0)) => {
                    let x = |k: usize| bb.min().x + k as f64 * dx;
                    runs.push(Rect::new(Coord { x: x(i0), y }, Coord { x: x(i), y: y + dy }).to_polygon());
                    run = None;
                }
                _ => {}
            }
            hidden += usize::from(is_hidden);
        }
    }
    let parts = if runs.is_empty() { MultiPolygon(vec![]) } else { geo::unary_union(&runs).intersection(&on.roi_map) };
    Hidden { fraction: if inside == 0 { 0.0 } else { hidden as f64 / inside as f64 }, samples: inside, parts }
}
