//! Planning from a moving platform (docs/geometry.md, "Time"): AHG plans on a
//! virtual sensor shrunk by a factor `s`, at the platform's mid-scan
//! position; the cells are ordered, scheduled, and each is re-aimed at its
//! ground target from where the platform is at its stare (a fixed point:
//! the times depend on the angles); the plan is accepted when the real
//! sensor's footprints, seen from those positions, cover the ROI by exact
//! clipping. `s` goes down from 1 in steps of 0.01 until a plan verifies.
//!
//! On a terrain the same loop plans on the ROI's image from the
//! reference position ([`MovingTerrain`]), aims each cell at the terrain
//! point its line of sight meets from there, and accepts the plan when the
//! real frusta from the stares' own positions cover the ROI's surface,
//! clipped triangle by triangle.

use super::terrain::MovingTerrain;
use crate::budget::Budget;
use crate::coverage::{self, Cell, Coverage, Method, PlanError, PlanOptions, Scene};
use crate::field::{Field, Invalid, PlatformField, Reason};
use crate::geometry::{GimbalKind, Orientation, Platform};
use crate::path::{self, Path, PathCost, PathKind, Schedule, Timing, TourOptions};
use nalgebra::Vector3;
use std::f64::consts::{PI, TAU};
use std::time::{Duration, Instant};

/// Smallest shrink factor tried before giving up.
const MIN_SHRINK: f64 = 0.6;
/// Fixed-point iterations of the schedule and the aiming.
const AIM_ITERATIONS: usize = 50;

/// A plan flown while the platform moves.
#[derive(Debug, Clone)]
pub struct MovingPlan {
    /// The re-aimed cells, in the planner's zone order.
    pub coverage: Coverage,
    /// The path through them (`optimal` is not claimed: the order was
    /// optimised for the reference angles).
    pub path: Option<Path>,
    /// When each cell is stared at.
    pub schedule: Schedule,
    /// The real sensor's footprint of each cell from its position (on a
    /// terrain: on the image plane of the scene at time 0).
    pub footprints: Vec<[[f64; 2]; 4]>,
    /// The platform's position at each cell's stare, world metres.
    pub positions: Vec<[f64; 2]>,
    /// Their coverage rate by exact clipping (≥ 1 − 1e-9: the acceptance test).
    pub coverage_rate: f64,
    /// The shrink factor that verified.
    pub shrink: f64,
    /// Time spent solving paths, over every round tried.
    pub path_time: Duration,
    /// Time spent measuring coverage rates, over every round tried.
    pub rate_time: Duration,
}

/// What a moving plan needs besides the scene.
#[derive(Debug, Clone)]
pub struct Motion {
    /// Ground velocity `[v_east, v_north]`, m/s.
    pub velocity: [f64; 2],
    /// The gimbal's timing model.
    pub timing: Timing,
    /// The path to fly.
    pub path: PathKind,
    /// What the path minimises.
    pub path_cost: PathCost,
    /// Whether the outer axis turns without end (a continuous yaw): the
    /// path's cost wraps it.
    pub wraps: bool,
}

/// How a round's stares are checked.
enum Check<'a> {
    /// Their footprints on the plane, clipped against the ROI.
    Flat(crate::geometry::RoiClipper<'a>),
    /// Their frusta against the terrain under the ROI.
    Terrain(&'a MovingTerrain),
}

/// Plan `scene` (AHG) for a platform moving as `motion` says, within `opts`
/// and `budget`; see the module docs.
pub fn plan_moving(
    scene: &Scene,
    motion: &Motion,
    terrain: Option<&MovingTerrain>,
    opts: &PlanOptions,
    tour: &TourOptions,
    budget: &Budget,
) -> Result<MovingPlan, PlanError> {
    let start = *scene.platform();
    let camera = *scene.camera();
    // Flat ground checks footprints on it; a terrain its own surface.
    let check = match terrain {
        Some(t) => Check::Terrain(t),
        None => Check::Flat(crate::geometry::RoiClipper::new(scene.roi())),
    };
    let metric = motion.path_cost.metric(Some(&motion.timing), motion.wraps);
    let kind = scene.kind();
    let mut last_reason = Reason::Says("no shrink factor verified".into());
    let mut path_time = Duration::ZERO;
    let mut rate_time = Duration::ZERO;
    let mut k = 0;
    loop {
        let shrink = 1.0 - 0.01 * f64::from(k);
        if shrink < MIN_SHRINK - 1e-12 {
            break;
        }
        k += 1;
        budget.check()?;
        let virt = crate::geometry::Camera { pixel_size: camera.pixel_size * shrink, ..camera };
        let mut scan = 0.0;
        let mut result = None;
        // The reference position: mid-scan, from the previous round's scan time.
        for _ in 0..3 {
            let reference = start.moved(motion.velocity, scan / 2.0);
            let (virt_scene, on) = match terrain {
                None => (scene.seen_from(virt, reference)?, None),
                Some(t) => t.scene(scene, virt, &reference).map(|(s, on)| (s, Some(on)))?,
            };
            let cov = match coverage::plan_within(Method::Ahg, &virt_scene, opts, budget) {
                Ok(c) => c,
                Err(PlanError::Invalid(e)) => {
                    last_reason = e.into_iter().next().map_or(Reason::Says(String::new()), |f| f.reason);
                    break;
                }
                Err(e) => return Err(e),
            };
            let solving = Instant::now();
            let path = path::solve(motion.path, &cov.cells, metric, tour, budget)?;
            path_time += solving.elapsed();
            let order = path::visiting_order(path.as_ref(), cov.cells.len());
            let closed = path.as_ref().is_some_and(|p| p.closed);
            // Ground targets: where each cell's line of sight meets the ground
            // from the reference position, with their height above it.
            let targets: Vec<[f64; 3]> = cov
                .cells
                .iter()
                .map(|c| match (terrain, &on) {
                    (Some(t), Some(on)) => Ok(t.target(on, kind, c.orientation, start.heading)),
                    _ => reference
                        .sight_point(&kind.rotation(c.orientation))
                        .map(|[x, y]| [x, y, 0.0])
                        .ok_or_else(|| Invalid::says(Field::ROI, "a cell's line of sight misses the ground")),
                })
                .collect::<Result<_, _>>()?;
            let Some((cells, schedule, positions)) = aim(&start, motion, kind, &cov.cells, &targets, &order, closed) else {
                last_reason = Reason::Says("the schedule and the aiming do not settle".into());
                break;
            };
            scan = schedule.scan_time;
            result = Some((cells, schedule, positions, path, order, closed, cov.zones));
        }
        let Some((cells, schedule, positions, path, order, closed, zones)) = result else { continue };
        // Every cell within the gimbal limits and below the horizon, as seen
        // with the real sensor from where the platform is at its stare.
        let mut footprints = Vec::with_capacity(cells.len());
        let mut ok = true;
        for (c, p) in cells.iter().zip(&positions) {
            let pf = Platform { position: *p, ..start };
            match pf.footprint_rotated(&camera, &kind.rotation(c.orientation)).filter(|_| scene.cell_problem(c.orientation).is_none()) {
                Some(fp) => footprints.push(fp),
                None => {
                    ok = false;
                    last_reason = Reason::LeavesReach(c.orientation);
                    break;
                }
            }
        }
        if !ok {
            continue;
        }
        let rating = Instant::now();
        let cr = match &check {
            Check::Terrain(t) => {
                let stares = cells.iter().map(|c| c.orientation).zip(positions.iter().copied());
                t.coverage_rate(kind, &camera, start.heading, stares, budget)?
            }
            Check::Flat(clipper) => Some(clipper.coverage_rate_within(&footprints, budget)?),
        };
        rate_time += rating.elapsed();
        let Some(cr) = cr else {
            last_reason = Reason::Says("a stare's footprint on the terrain is unbounded".into());
            continue;
        };
        if cr < 1.0 - 1e-9 {
            continue;
        }
        let path =
            path.map(|p| Path { length: path::length_along(metric, &cells, &order, closed), optimal: false, lower_bound: None, ..p });
        return Ok(MovingPlan {
            coverage: Coverage { cells, zones },
            path,
            schedule,
            footprints,
            positions,
            coverage_rate: cr,
            shrink,
            path_time,
            rate_time,
        });
    }
    Err(Invalid::new(Field::Platform(PlatformField::Velocity), Reason::NoMovingPlan { shrink: MIN_SHRINK, last: Box::new(last_reason) })
        .into())
}

/// Re-aim every cell at its target (world metres, height above the
/// ground) from the platform's position at its stare, rescheduling until
/// the times settle (to 1e-12 s). A yaw keeps to
/// the turn of the cell's own (the limits may not hold the other).
fn aim(
    start: &Platform,
    motion: &Motion,
    kind: GimbalKind,
    cells: &[Cell],
    targets: &[[f64; 3]],
    order: &[usize],
    closed: bool,
) -> Option<(Vec<Cell>, Schedule, Vec<[f64; 2]>)> {
    let mut orientations: Vec<Orientation> = cells.iter().map(|c| c.orientation).collect();
    let mut schedule = path::schedule(&orientations, order, &motion.timing, closed);
    for _ in 0..AIM_ITERATIONS {
        for (i, o) in orientations.iter_mut().enumerate() {
            let pf = start.moved(motion.velocity, schedule.time[i]);
            let l = pf.to_local([targets[i][0], targets[i][1]]);
            let mut to = kind.pointing_along(&Vector3::new(l[0], l[1], pf.altitude - targets[i][2]));
            if kind == GimbalKind::YawPitch {
                to.roll = o.roll + (to.roll - o.roll + PI).rem_euclid(TAU) - PI;
            }
            *o = to;
        }
        let next = path::schedule(&orientations, order, &motion.timing, closed);
        let moved = next.time.iter().zip(&schedule.time).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        schedule = next;
        if moved <= 1e-12 {
            let positions = schedule.time.iter().map(|&t| start.moved(motion.velocity, t).position).collect();
            if motion.wraps {
                for o in &mut orientations {
                    o.roll = (o.roll + PI).rem_euclid(TAU) - PI;
                }
            }
            let cells = cells.iter().zip(&orientations).map(|(c, &orientation)| Cell { orientation, zone: c.zone }).collect();
            return Some((cells, schedule, positions));
        }
    }
    None
}
