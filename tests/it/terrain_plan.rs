//! Plans on a terrain, checked from outside the planner: the surface is
//! evaluated here from the grid's samples (its own triangles), visibility
//! by a fine ray march of our own, and coverage by testing each visible
//! sample's line of sight against each stare's frustum, built from the
//! gimbal angles with the rotation docs/geometry.md writes down, not from
//! the planner's footprints.

use std::sync::Arc;
use stepstare::budget::Budget;
use stepstare::coverage::Method;
use stepstare::geometry::{Platform, RoiShape};
use stepstare::planner::{Equipment, Ground, Limits, Planned, Request, plan};
use stepstare::terrain::{HeightGrid, MapFrame, Surface};

/// A grid in local metres: `f` sampled at `spacing` over `[x0, x0 + w] ×
/// [y0, y0 + h]`.
pub(crate) struct Grid {
    pub(crate) origin: [f64; 2],
    pub(crate) spacing: f64,
    pub(crate) rows: Vec<Vec<f64>>,
}

impl Grid {
    pub(crate) fn new(origin: [f64; 2], size: [f64; 2], spacing: f64, f: impl Fn(f64, f64) -> f64) -> Grid {
        let (nx, ny) = ((size[0] / spacing) as usize + 1, (size[1] / spacing) as usize + 1);
        let rows = (0..ny).map(|j| (0..nx).map(|i| f(origin[0] + i as f64 * spacing, origin[1] + j as f64 * spacing)).collect()).collect();
        Grid { origin, spacing, rows }
    }

    pub(crate) fn surface(&self) -> Arc<Surface> {
        Arc::new(Surface::new(Arc::new(HeightGrid::new(self.origin, [self.spacing; 2], &self.rows).unwrap()), MapFrame::Local))
    }

    /// The height on the two triangles of the cell under `(x, y)`, split
    /// south-west to north-east.
    pub(crate) fn height(&self, x: f64, y: f64) -> f64 {
        let u = (x - self.origin[0]) / self.spacing;
        let v = (y - self.origin[1]) / self.spacing;
        let (i, j) = ((u.floor() as usize).min(self.rows[0].len() - 2), (v.floor() as usize).min(self.rows.len() - 2));
        let (a, b) = (u - i as f64, v - j as f64);
        let z = |di: usize, dj: usize| self.rows[j + dj][i + di];
        if a >= b {
            z(0, 0) + a * (z(1, 0) - z(0, 0)) + b * (z(1, 1) - z(1, 0))
        } else {
            z(0, 0) + b * (z(0, 1) - z(0, 0)) + a * (z(1, 1) - z(0, 1))
        }
    }

    /// Whether the segment from `c` to the surface point over `(x, y)`
    /// passes more than 0.5 m below the surface, marched every 0.5 m.
    pub(crate) fn hidden(&self, c: [f64; 3], p: [f64; 3]) -> bool {
        let len = (p[0] - c[0]).hypot(p[1] - c[1]);
        let steps = (len / 0.5).ceil() as usize;
        (1..steps).any(|k| {
            let t = k as f64 / steps as f64;
            let q = [c[0] + t * (p[0] - c[0]), c[1] + t * (p[1] - c[1]), c[2] + t * (p[2] - c[2])];
            q[2] < 1000.0 && self.height(q[0], q[1]) - q[2] > 0.5
        })
    }
}

/// Whether the direction from the camera `c` to `p` lies in the frustum of
/// `(pitch, roll)` for `heading`, within `tol` radians.
pub(crate) fn in_frustum(eq: &Equipment, heading: f64, pitch: f64, roll: f64, c: [f64; 3], p: [f64; 3], tol: f64) -> bool {
    let (s, co) = heading.sin_cos();
    let (dx, dy, dz) = (p[0] - c[0], p[1] - c[1], p[2] - c[2]);
    // Body frame: forward, right, down.
    let q = [dx * s + dy * co, dx * co - dy * s, -dz];
    let cam = &eq.camera;
    let (hx, hy, f) = (cam.pixels_x as f64 * cam.pixel_size / 2.0, cam.pixels_y as f64 * cam.pixel_size / 2.0, cam.focal_length);
    let (st, ct) = pitch.sin_cos();
    let (sp, cp) = roll.sin_cos();
    // R = R_x(roll) R_y(pitch), geometry.md's matrices.
    let rot = |v: [f64; 3]| {
        let y = [ct * v[0] + st * v[2], v[1], -st * v[0] + ct * v[2]];
        [y[0], cp * y[1] + sp * y[2], -sp * y[1] + cp * y[2]]
    };
    let corners = [[hy, hx, f], [hy, -hx, f], [-hy, -hx, f], [-hy, hx, f]].map(rot);
    let axis = rot([0.0, 0.0, 1.0]);
    let cross = |a: [f64; 3], b: [f64; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let norm = |a: [f64; 3]| dot(a, a).sqrt();
    (0..4).all(|k| {
        let n = cross(corners[k], corners[(k + 1) % 4]);
        let side = dot(n, axis).signum();
        side * dot(n, q) / (norm(n) * norm(q)) >= -tol
    })
}

fn ridge_request(grid: &Grid, roi: RoiShape, method: Method) -> Request {
    let platform = Platform { position: [0.0, 0.0], altitude: 1.0, heading: 20f64.to_radians() };
    Request {
        method,
        ground: Ground::Terrain(grid.surface()),
        altitude_amsl: Some(3000.0),
        ..Request::new(Equipment::camera(stepstare::geometry::Camera::table1()), platform, roi)
    }
}

/// A ridge 300 m high across the line of sight, steeper on its far side
/// than the line of sight: it hides a band of the ROI behind it.
pub(crate) fn ridge(x: f64, y: f64) -> f64 {
    100.0 + 300.0 * (-((x - 1800.0) / 80.0).powi(2)).exp() + 20.0 * (y / 300.0).sin()
}

pub(crate) fn square() -> RoiShape {
    RoiShape::Polygon { vertices: vec![[1200.0, -600.0], [2800.0, -600.0], [2800.0, 900.0], [1200.0, 900.0]], holes: vec![] }
}

/// The ROI's sample points at `step`, with their surface points and
/// whether the camera sees them.
fn samples(grid: &Grid, c: [f64; 3], lo: [f64; 2], hi: [f64; 2], step: f64) -> Vec<([f64; 3], bool)> {
    let mut out = Vec::new();
    let (nx, ny) = (((hi[0] - lo[0]) / step) as usize, ((hi[1] - lo[1]) / step) as usize);
    for j in 0..=ny {
        for i in 0..=nx {
            let (x, y) = (lo[0] + i as f64 * step, lo[1] + j as f64 * step);
            let p = [x, y, grid.height(x, y)];
            out.push((p, !grid.hidden(c, p)));
        }
    }
    out
}

fn check_covered(planned: &Planned, eq: &Equipment, heading: f64, points: &[([f64; 3], bool)]) -> usize {
    let c = planned.terrain.as_ref().unwrap().camera;
    let mut missed = Vec::new();
    for (p, visible) in points {
        if *visible
            && !planned
                .coverage
                .cells
                .iter()
                .any(|cell| in_frustum(eq, heading, cell.orientation.pitch, cell.orientation.roll, c, *p, 1e-5))
        {
            missed.push(*p);
        }
    }
    assert!(missed.is_empty(), "{} visible points outside every frustum, e.g. {:?}", missed.len(), &missed[..missed.len().min(5)]);
    points.iter().filter(|(_, v)| *v).count()
}

#[test]
fn a_ridge_hides_part_of_the_roi_and_every_visible_point_is_covered() {
    let grid = Grid::new([-500.0, -1500.0], [4000.0, 3000.0], 25.0, ridge);
    for method in [Method::Ahg, Method::FewestCells] {
        let req = ridge_request(&grid, square(), method);
        let planned = plan(&req, &Limits::default(), &Budget::unlimited()).unwrap();
        let facts = planned.terrain.as_ref().unwrap();
        assert!(facts.folds, "the ridge's far side faces away");
        assert_eq!(facts.camera, [0.0, 0.0, 3000.0]);
        // Every visible point at a third of the grid spacing.
        let points = samples(&grid, facts.camera, [1200.0, -600.0], [2800.0, 900.0], 25.0 / 3.0);
        let visible = check_covered(&planned, &req.equipment, req.platform.heading, &points);
        let hidden = 1.0 - visible as f64 / points.len() as f64;
        assert!(hidden > 0.02, "the ridge hides a band: {hidden}");
        assert!((facts.occluded_fraction - hidden).abs() < 0.01, "occluded {} vs {hidden} by ray march", facts.occluded_fraction);
        // The hidden parts hold the marched hidden points and leave out the
        // visible ones, but for the lattice's squares along their edges.
        let in_parts = |p: &[f64; 3]| geo::Contains::contains(&facts.hidden, &geo::Point::new(p[0], p[1]));
        let agree = points.iter().filter(|(p, visible)| in_parts(p) != *visible).count() as f64 / points.len() as f64;
        assert!(agree > 0.98, "the hidden parts agree with the ray march on {agree} of the points");
        let share = geo::Area::unsigned_area(&facts.hidden) / (1600.0 * 1500.0);
        assert!((share - facts.occluded_fraction).abs() < 0.005, "hidden parts {share} of the ROI vs {}", facts.occluded_fraction);
        assert!(planned.coverage_rate >= 1.0 - 1e-9, "{}", planned.coverage_rate);
        // Aim points lie on the surface (kept as f32 heights) and on the
        // boresight, and nothing on the boresight before them is ground.
        for (cell, aim) in planned.coverage.cells.iter().zip(&facts.aims) {
            let aim = aim.expect("every boresight meets this grid");
            assert!((aim[2] - grid.height(aim[0], aim[1])).abs() < 1e-3, "{aim:?}");
            let o = cell.orientation;
            assert!(in_frustum(&req.equipment, req.platform.heading, o.pitch, o.roll, facts.camera, aim, 0.0));
            let (sx, cx) = (req.equipment.camera.pixels_x, req.equipment.camera.pixels_y);
            let tiny =
                Equipment { camera: stepstare::geometry::Camera { pixels_x: 1, pixels_y: 1, ..req.equipment.camera }, ..req.equipment };
            assert!(
                sx > 1 && cx > 1 && in_frustum(&tiny, req.platform.heading, o.pitch, o.roll, facts.camera, aim, 1e-7),
                "{aim:?} off the boresight"
            );
            assert!(!grid.hidden(facts.camera, aim), "{aim:?} is behind the ground");
        }
        eprintln!("{method:?}: {} cells, occluded {:.4} (march {hidden:.4})", planned.coverage.cells.len(), facts.occluded_fraction);
    }
}

#[test]
fn a_level_grid_plans_as_the_plane_at_its_height() {
    let grid = Grid::new([-500.0, -1500.0], [4000.0, 3000.0], 25.0, |_, _| 250.0);
    let on_grid = plan(&ridge_request(&grid, square(), Method::Ahg), &Limits::default(), &Budget::unlimited()).unwrap();
    let flat = Request { ground: Ground::Flat { elevation: 250.0 }, ..ridge_request(&grid, square(), Method::Ahg) };
    let on_plane = plan(&flat, &Limits::default(), &Budget::unlimited()).unwrap();
    assert_eq!(on_grid.coverage.cells.len(), on_plane.coverage.cells.len());
    assert!(on_grid.terrain.as_ref().unwrap().occluded_fraction == 0.0);
    assert!(!on_grid.terrain.as_ref().unwrap().folds);
    for (a, b) in on_grid.coverage.cells.iter().zip(&on_plane.coverage.cells) {
        assert!((a.orientation.pitch - b.orientation.pitch).abs() < 1e-9 && (a.orientation.roll - b.orientation.roll).abs() < 1e-9);
    }
}

#[test]
fn hills_without_occlusion_are_covered_with_aims_on_the_surface() {
    let hills = |x: f64, y: f64| 200.0 + 80.0 * (x / 400.0).sin() * (y / 350.0).cos();
    let grid = Grid::new([-500.0, -1500.0], [4000.0, 3000.0], 25.0, hills);
    let roi = RoiShape::Polygon {
        vertices: vec![[1000.0, -800.0], [2600.0, -500.0], [2000.0, 300.0], [2700.0, 1000.0], [1100.0, 900.0]],
        holes: vec![vec![[1500.0, 0.0], [1800.0, 0.0], [1700.0, 300.0]]],
    };
    let req = ridge_request(&grid, roi.clone(), Method::Ahg);
    let planned = plan(&req, &Limits::default(), &Budget::unlimited()).unwrap();
    let facts = planned.terrain.as_ref().unwrap();
    assert_eq!(facts.occluded_fraction, 0.0);
    let region = stepstare::geometry::validate_roi(&roi).unwrap();
    let points: Vec<_> = samples(&grid, facts.camera, [1000.0, -800.0], [2700.0, 1000.0], 25.0 / 3.0)
        .into_iter()
        .filter(|(p, _)| match &region {
            stepstare::geometry::Roi::Region(r) => r.contains([p[0], p[1]]),
            _ => unreachable!(),
        })
        .collect();
    assert!(points.iter().all(|(_, v)| *v));
    check_covered(&planned, &req.equipment, req.platform.heading, &points);
}
