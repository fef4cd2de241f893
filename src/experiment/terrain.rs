//! The reproduction's terrain table (beyond the paper, whose ground is a
//! plane: its assumption f): on a DEM, square ROIs north-east of the
//! platform's nadir planned on the terrain and on the plane at the ROI's
//! mean height, both flown over the terrain, and on the terrain for a
//! platform flying at [`SPEED_M_S`] along its heading. Each plan's stares are tested
//! on the ROI's visible points against their frusta, independently of the
//! planner's own image of the ROI; `benches/terrain.rs` times the same
//! cases on a synthetic DEM.

use crate::budget::Budget;
use crate::coverage::Cell;
use crate::geometry::{Camera, LocalPlane, Platform, RoiShape};
use crate::path::PathKind;
use crate::planner::{Equipment, Ground, Limits, Request, plan};
use crate::terrain::{HeightGrid, MapFrame, Surface};
use std::fmt::Write as _;
use std::sync::Arc;

/// The moving platform's ground speed, along its heading, m/s.
pub const SPEED_M_S: f64 = 60.0;

/// One ROI of the table: a square of `side` metres centred at `centre`
/// (world metres, the platform at the origin).
#[derive(Debug, Clone)]
pub struct Case {
    /// `1km_3km_off_4000m` and the like.
    pub name: String,
    /// The square's centre, world metres.
    pub centre: [f64; 2],
    /// Its side, metres.
    pub side: f64,
    /// The plan on the terrain.
    pub terrain: Request,
    /// The plan on the plane at the ROI's mean terrain height.
    pub flat: Request,
    /// The plan on the terrain for a platform moving at [`SPEED_M_S`]
    /// with a 60 deg/s, 200 deg/s² gimbal settling 20 ms and 10 ms stares
    /// (the reproduction's moving table's).
    pub moving: Request,
}

/// The 12 cases on `grid` (a DEM in longitude and latitude) seen from
/// `origin_deg`: squares of 1 and 2 km whose near corner is 1.5 and 3 km
/// from nadir towards 40° east of north, from 2.5, 4 and 6 km above the
/// datum; Table 1's camera, heading 20°, AHG and a tour. `None` when a
/// square leaves the grid's data.
pub fn cases(grid: &Arc<HeightGrid>, origin_deg: [f64; 2]) -> Option<Vec<Case>> {
    let surface = Arc::new(Surface::new(Arc::clone(grid), MapFrame::Geodetic { origin_deg }));
    let plane = LocalPlane::new(origin_deg).ok()?;
    let mut out = Vec::new();
    for amsl in [2500.0, 4000.0, 6000.0] {
        for off in [1500.0, 3000.0] {
            for side in [1000.0, 2000.0] {
                let a = 40f64.to_radians();
                let c = [(off + side / 2.0) * a.sin(), (off + side / 2.0) * a.cos()];
                let h = side / 2.0;
                let roi = RoiShape::Polygon {
                    vertices: vec![[c[0] - h, c[1] - h], [c[0] + h, c[1] - h], [c[0] + h, c[1] + h], [c[0] - h, c[1] + h]],
                    holes: vec![],
                };
                let platform = Platform { position: [0.0, 0.0], altitude: 1.0, heading: 20f64.to_radians() };
                let terrain = Request {
                    path: PathKind::Tour,
                    ground: Ground::Terrain(Arc::clone(&surface)),
                    altitude_amsl: Some(amsl),
                    ..Request::new(Equipment::camera(Camera::table1()), platform, roi)
                };
                // The paper's ground: the plane at the mean height under the ROI.
                let n = 20;
                let mut sum = 0.0;
                for j in 0..n {
                    for i in 0..n {
                        let p = [c[0] - h + side * (i as f64 + 0.5) / n as f64, c[1] - h + side * (j as f64 + 0.5) / n as f64];
                        sum += surface.height_at(plane.to_wgs84(p))?;
                    }
                }
                let flat = Request { ground: Ground::Flat { elevation: sum / (n * n) as f64 }, ..terrain.clone() };
                let (vs, vc) = platform.heading.sin_cos();
                let equipment = Equipment {
                    max_rate: Some([60f64.to_radians(); 2]),
                    max_accel: Some([200f64.to_radians(); 2]),
                    settle: Some(0.02),
                    exposure: Some(0.01),
                    ..terrain.equipment
                };
                let moving = Request { equipment, velocity: [SPEED_M_S * vs, SPEED_M_S * vc], ..terrain.clone() };
                let name = format!("{}km_{}km_off_{}m", side / 1000.0, off / 1000.0, amsl);
                out.push(Case { name, centre: c, side, terrain, flat, moving });
            }
        }
    }
    Some(out)
}

/// The share of the case's visible ROI points (every `step` metres) whose
/// line of sight lies in the frustum of one of the stares `(cell, its
/// camera)` (within 1e-5), visibility from `camera` (the platform at time
/// 0) by the surface's hidden test.
pub fn seen_share(case: &Case, camera: [f64; 3], stares: &[(Cell, [f64; 3])], step: f64) -> f64 {
    let Ground::Terrain(surface) = &case.terrain.ground else { return 1.0 };
    let MapFrame::Geodetic { origin_deg } = surface.frame() else { return 1.0 };
    let Ok(plane) = LocalPlane::new(origin_deg) else { return 1.0 };
    let top = surface.height_range()[1] + 1.0;
    let (s, c) = case.terrain.platform.heading.sin_cos();
    let cam = &case.terrain.equipment.camera;
    // Each cell's four side-plane normals (body frame), pointing inwards.
    let frusta: Vec<([nalgebra::Vector3<f64>; 4], [f64; 3])> = stares
        .iter()
        .map(|(cell, eye)| {
            let r = cell.orientation.rotation();
            let k = cam.sensor_corners().map(|v| r * v);
            let axis = r * nalgebra::Vector3::new(0.0, 0.0, 1.0);
            let normals = std::array::from_fn(|i| {
                let n = k[i].cross(&k[(i + 1) % 4]);
                let n = if n.dot(&axis) < 0.0 { -n } else { n };
                n.normalize()
            });
            (normals, *eye)
        })
        .collect();
    let n = (case.side / step) as usize;
    let (mut visible, mut seen) = (0usize, 0usize);
    for j in 0..n {
        for i in 0..n {
            let p =
                [case.centre[0] - case.side / 2.0 + (i as f64 + 0.5) * step, case.centre[1] - case.side / 2.0 + (j as f64 + 0.5) * step];
            let m = plane.to_wgs84(p);
            let Some(h) = surface.height_at(m) else { continue };
            if surface.passes_below(camera, m, h, top, crate::planner::hidden::HIDDEN_BELOW_M) {
                continue;
            }
            visible += 1;
            let q = surface.lift(m, h);
            let sees = |(f, eye): &([nalgebra::Vector3<f64>; 4], [f64; 3])| {
                let (dx, dy, dz) = (q[0] - eye[0], q[1] - eye[1], q[2] - eye[2]);
                let b = nalgebra::Vector3::new(dx * s + dy * c, dx * c - dy * s, -dz).normalize();
                f.iter().all(|n| n.dot(&b) >= -1e-5)
            };
            if frusta.iter().any(sees) {
                seen += 1;
            }
        }
    }
    seen as f64 / visible.max(1) as f64
}

/// One case's outcome.
#[derive(Debug, Clone)]
pub struct Row {
    /// The case's name.
    pub name: String,
    /// Cells of the plan on the terrain, of the flat plan, and of the
    /// moving plan on the terrain.
    pub cells: [usize; 3],
    /// The hidden share of the ROI (the planner's estimate).
    pub occluded: f64,
    /// Share of the visible ROI the flat plan's, the terrain plan's and
    /// the moving plan's stares see (each from where it is taken).
    pub seen: [f64; 3],
}

/// Each cell of `planned` with the camera it is stared from: ENU on a
/// terrain; on flat ground the platform's altitude above the plane.
pub fn stares(planned: &crate::planner::Planned) -> Vec<(Cell, [f64; 3])> {
    let z = planned.terrain.as_ref().map_or(planned.scene.platform().altitude, |t| t.camera[2]);
    planned
        .coverage
        .cells
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let p = planned.platform_at(i).position;
            (*c, [p[0], p[1], z])
        })
        .collect()
}

/// Plan every case both ways and test both plans; `step` is the sampling
/// of the visible ROI, metres. A refused case is an error naming it.
pub fn run(cases: &[Case], limits: &Limits, step: f64) -> Result<Vec<Row>, String> {
    let budget = Budget::unlimited();
    cases
        .iter()
        .map(|case| {
            let t = plan(&case.terrain, limits, &budget).map_err(|e| format!("{}: {e:?}", case.name))?;
            let f = plan(&case.flat, limits, &budget).map_err(|e| format!("{} (flat): {e:?}", case.name))?;
            let m = plan(&case.moving, limits, &budget).map_err(|e| format!("{} (moving): {e:?}", case.name))?;
            let facts = t.terrain.as_ref().ok_or("a terrain plan without its facts")?;
            // The flat plan's stares flown over the terrain from the terrain plan's camera.
            let flown: Vec<(Cell, [f64; 3])> = f.coverage.cells.iter().map(|&c| (c, facts.camera)).collect();
            let seen = [
                seen_share(case, facts.camera, &flown, step),
                seen_share(case, facts.camera, &stares(&t), step),
                seen_share(case, facts.camera, &stares(&m), step),
            ];
            Ok(Row {
                name: case.name.clone(),
                cells: [t.coverage.cells.len(), f.coverage.cells.len(), m.coverage.cells.len()],
                occluded: facts.occluded_fraction,
                seen,
            })
        })
        .collect()
}

/// The table of `rows` under a heading that names `source`.
pub fn table(rows: &[Row], source: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Beyond the paper: a terrain\n");
    let _ = writeln!(
        s,
        "{source}. Square ROIs north-east of nadir, planned on the terrain and on the plane at the ROI's mean height (the paper's \
         ground); both flown over the terrain; and on the terrain for a platform flying at {SPEED_M_S} m/s along its heading. \
         \"Sees\" is the share of the ROI's visible points (from the platform at time 0) whose line of sight from where a stare is \
         taken lies in that stare's frustum (tolerance 1e-5 rad).\n"
    );
    let _ = writeln!(
        s,
        "| case | cells on terrain | cells flat | ratio | hidden | flat plan sees | terrain plan sees | cells moving | moving plan sees |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let ratio = r.cells[0] as f64 / r.cells[1] as f64;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {ratio:.3} | {:.4} | {:.4} | {:.4} | {} | {:.4} |",
            r.name, r.cells[0], r.cells[1], r.occluded, r.seen[0], r.seen[1], r.cells[2], r.seen[2]
        );
    }
    if !rows.is_empty() {
        let n = rows.len() as f64;
        let mean_ratio = rows.iter().map(|r| r.cells[0] as f64 / r.cells[1] as f64).sum::<f64>() / n;
        let flat_mean = rows.iter().map(|r| r.seen[0]).sum::<f64>() / n;
        let flat_worst = rows.iter().map(|r| r.seen[0]).fold(1.0, f64::min);
        let terrain_worst = rows.iter().map(|r| r.seen[1]).fold(1.0, f64::min);
        let moving_worst = rows.iter().map(|r| r.seen[2]).fold(1.0, f64::min);
        let moving_ratio = rows.iter().map(|r| r.cells[2] as f64 / r.cells[0] as f64).sum::<f64>() / n;
        let _ = writeln!(
            s,
            "\nCells on the terrain / flat: {mean_ratio:.3} on average. The flat plans see {flat_mean:.4} of the visible ROI on \
             average and {flat_worst:.4} at worst; the terrain plans {terrain_worst:.4} at worst. Moving: {moving_ratio:.3} × the \
             terrain plan's cells on average, {moving_worst:.4} seen at worst."
        );
    }
    s
}
