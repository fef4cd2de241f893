//! Coverage planners: which gimbal orientations cover an ROI.
//!
//! All planners take a validated [`Scene`] and return a [`Coverage`]: the
//! cells (orientations) and the zone (row) each belongs to.
//!
//! | method | grid | compression | complete? |
//! | --- | --- | --- | --- |
//! | [`Method::Ahg`] | seamless hyperbolic grid (Sec. 4.1) | dual calipers (Sec. 4.2) | yes |
//! | [`Method::GridDco`] | fixed steps in pitch and roll | dual calipers | yes |
//! | [`Method::ShgFill`] | seamless hyperbolic grid | scanline fill | yes |
//! | [`Method::GridFill`] | fixed steps `(θ_y, θ_x)` | scanline fill | no |
//! | [`Method::FloodFill`] | fixed steps `(θ_y, θ_x)` from the ROI's centre | flood fill, clipping test | no |
//! | [`Method::Pso`] | none: free orientations | particle swarm, `CR ≥ 98 %` | no |
//! | [`Method::Sidewinder`] | nadir-footprint tiles on the ground | replanning sidewinder | yes |
//! | [`Method::FewestCells`] | AHG's cells, then free | remove and repair, exact coverage after every move | yes |
//!
//! Every method also plans regions (concave polygons, holes, several
//! parts; [`crate::geometry::Region`]): AHG and `grid_dco` through the
//! slice components of `region`, the others through their clipping or
//! point tests.

mod ahg;
mod fewest;
mod fill;
mod flood_fill;
mod pso;
mod region;
mod sidewinder;
mod slice;
mod trig;
mod zones;

pub use fewest::{FewestOptions, SHRINK, cell_count_lower_bound};
pub use pso::{PSO_THRESHOLD, PsoOptions};
pub use slice::CIRCLE_MARGIN;

use crate::budget::{Budget, Cancelled};
use crate::geometry::{
    Camera, FieldError, GimbalLimits, MAX_COORDINATE_M, Orientation, Platform, Roi, RoiShape, resolution_radius, validate_roi,
};
use slice::SphereRoi;

/// Extra angle (radians, about 0.5 µm at 5 km) added outward to every
/// caliper result, so that floating-point rounding never opens a gap.
pub(crate) const MARGIN: f64 = 1e-10;

/// A coverage method, selectable by name in requests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Adaptive Hyperbolic Grid: seamless hyperbolic grid + dual-caliper optimisation.
    Ahg,
    /// Ablation: fixed-step grid `(θ_y, θ_x)` + scanline fill (no SHG, no DCO).
    GridFill,
    /// Ablation: seamless hyperbolic grid + scanline fill (SHG, no DCO).
    ShgFill,
    /// Ablation: fixed-step grid + dual calipers (DCO, no SHG).
    GridDco,
    /// Baseline: flood fill on a uniform `(θ_y, θ_x)` grid (Sec. 5.4).
    FloodFill,
    /// Baseline: particle swarm optimisation of free orientations (Sec. 5.4).
    Pso,
    /// Baseline: replanning sidewinder on nadir-footprint tiles (Sec. 5.4).
    Sidewinder,
    /// Beyond the paper: complete coverage with fewer cells than AHG, by a
    /// bounded remove-and-repair search from AHG's plan.
    FewestCells,
}

impl Method {
    /// Every method, in the order the docs list them.
    pub const ALL: [Method; 8] = [
        Method::Ahg,
        Method::GridFill,
        Method::ShgFill,
        Method::GridDco,
        Method::FloodFill,
        Method::Pso,
        Method::Sidewinder,
        Method::FewestCells,
    ];

    /// The request name of the method.
    pub fn name(self) -> &'static str {
        match self {
            Method::Ahg => "ahg",
            Method::GridFill => "grid_fill",
            Method::ShgFill => "shg_fill",
            Method::GridDco => "grid_dco",
            Method::FloodFill => "flood_fill",
            Method::Pso => "pso",
            Method::Sidewinder => "sidewinder",
            Method::FewestCells => "fewest_cells",
        }
    }
}

/// One stare: a gimbal orientation and the zone (row of equal pitch) it belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Gimbal angles.
    pub orientation: Orientation,
    /// Zone index, 0 at the southern (smallest pitch) end.
    pub zone: usize,
}

/// The result of a coverage planner.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Coverage {
    /// Cells in zone order, west to east within a zone.
    pub cells: Vec<Cell>,
    /// Number of zones (rows).
    pub zones: usize,
}

/// Limits a planner respects.
#[derive(Debug, Clone)]
pub struct PlanOptions {
    /// Refuse plans with more cells than this.
    pub max_cells: usize,
    /// Tunables of [`Method::Pso`].
    pub pso: PsoOptions,
    /// Tunables of [`Method::FewestCells`].
    pub fewest: FewestOptions,
    /// Deadline and cancel flag, polled inside every planner.
    pub budget: Budget,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions { max_cells: 5000, pso: PsoOptions::default(), fewest: FewestOptions::default(), budget: Budget::unlimited() }
    }
}

/// Why no plan was produced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// Some input is invalid; each entry names the field.
    #[error("invalid input: {}", .0.iter().map(|e| format!("{}: {}", e.field, e.message)).collect::<Vec<_>>().join("; "))]
    Invalid(Vec<FieldError>),
    /// The plan would need more cells than [`PlanOptions::max_cells`].
    #[error("the plan needs more than {limit} cells")]
    TooManyCells {
        /// The cap in force.
        limit: usize,
    },
    /// The budget ran out (deadline or cancellation) before the plan was done.
    #[error("{0}")]
    Cancelled(#[from] Cancelled),
}

impl PlanError {
    /// The field errors (one synthetic entry for the cell cap).
    pub fn field_errors(&self) -> Vec<FieldError> {
        match self {
            PlanError::Invalid(e) => e.clone(),
            PlanError::TooManyCells { limit } => {
                vec![FieldError::new("roi", format!("covering this ROI needs more than {limit} cells (the configured cap)"))]
            }
            PlanError::Cancelled(_) => vec![],
        }
    }
}

/// A validated planning problem: camera, platform, gimbal and ROI.
#[derive(Debug, Clone)]
pub struct Scene {
    camera: Camera,
    platform: Platform,
    gimbal: GimbalLimits,
    roi: Roi,
    sphere: SphereRoi,
}

fn positive(field: &str, v: f64, errs: &mut Vec<FieldError>) {
    if !v.is_finite() {
        errs.push(FieldError::new(field, "must be a finite number"));
    } else if v <= 0.0 {
        errs.push(FieldError::new(field, format!("must be > 0, got {v}")));
    }
}

fn deg(r: f64) -> f64 {
    r.to_degrees()
}

/// Validate a camera, gimbal limits and resolution threshold on their own
/// (what a stored profile holds). Field names as in [`Scene::new`].
pub fn validate_equipment(camera: &Camera, gimbal: &GimbalLimits, resolution_threshold: Option<f64>) -> Vec<FieldError> {
    let mut errs = Vec::new();
    positive("camera.focal_length_mm", camera.focal_length, &mut errs);
    positive("camera.pixel_size_um", camera.pixel_size, &mut errs);
    // A metre of focal length or pixel pitch is no camera; beyond such sizes
    // the VSS radius (a sum of squares) would overflow.
    if camera.focal_length > 1.0 {
        errs.push(FieldError::new("camera.focal_length_mm", "must be at most 1000 mm"));
    }
    if camera.pixel_size > 1e-2 {
        errs.push(FieldError::new("camera.pixel_size_um", "must be at most 10000 µm"));
    }
    if camera.pixels_x == 0 {
        errs.push(FieldError::new("camera.pixels_x", "must be at least 1"));
    }
    if camera.pixels_y == 0 {
        errs.push(FieldError::new("camera.pixels_y", "must be at least 1"));
    }
    let q = std::f64::consts::FRAC_PI_2;
    for (field, l) in [("gimbal.pitch_limits_deg", gimbal.pitch), ("gimbal.roll_limits_deg", gimbal.roll)] {
        if !(l[0].is_finite() && l[1].is_finite()) {
            errs.push(FieldError::new(field, "limits must be finite numbers"));
        } else if l[0] >= l[1] {
            errs.push(FieldError::new(field, "the minimum must be below the maximum"));
        } else if l[0] < -q - 1e-12 || l[1] > q + 1e-12 {
            errs.push(FieldError::new(field, "limits must lie within [-90, 90] degrees"));
        }
    }
    if let Some(t) = resolution_threshold {
        positive("resolution_threshold_m", t, &mut errs);
    }
    errs
}

impl Scene {
    /// Validate everything a plan depends on. Field names are the API's
    /// (`camera.focal_length_mm`, `gimbal.pitch_limits_deg`, `roi.radius_m`, …).
    ///
    /// `resolution_threshold`, when set, is the largest acceptable ground
    /// sample distance (metres) of the line of sight: the ROI must then lie in
    /// the disk `S_M` of [`resolution_radius`].
    pub fn new(
        camera: Camera,
        platform: Platform,
        gimbal: GimbalLimits,
        resolution_threshold: Option<f64>,
        roi: &RoiShape,
    ) -> Result<Scene, PlanError> {
        let mut errs = validate_equipment(&camera, &gimbal, resolution_threshold);
        positive("platform.altitude_m", platform.altitude, &mut errs);
        if platform.altitude > MAX_COORDINATE_M {
            errs.push(FieldError::new("platform.altitude_m", format!("must be at most {MAX_COORDINATE_M:e} m")));
        }
        if !platform.heading.is_finite() {
            errs.push(FieldError::new("platform.heading_deg", "must be a finite number"));
        }
        if !(platform.position[0].is_finite() && platform.position[1].is_finite()) {
            errs.push(FieldError::new("platform.position_m", "coordinates must be finite numbers"));
        } else if platform.position.iter().any(|v| v.abs() > MAX_COORDINATE_M) {
            errs.push(FieldError::new("platform.position_m", format!("coordinates must lie within ±{MAX_COORDINATE_M:e} m")));
        }
        let roi = match validate_roi(roi) {
            Ok(r) => Some(r),
            Err(e) => {
                errs.extend(e);
                None
            }
        };
        let Some(roi) = roi.filter(|_| errs.is_empty()) else {
            return Err(PlanError::Invalid(errs));
        };
        if let Some(t) = resolution_threshold {
            match resolution_radius(&camera, platform.altitude, t) {
                None => {
                    return Err(PlanError::Invalid(vec![FieldError::new(
                        "resolution_threshold_m",
                        format!("even straight down the ground sample distance exceeds {t} m at this altitude"),
                    )]));
                }
                Some(r_m) => {
                    let d = roi.max_distance_from(platform.position);
                    if d > r_m * (1.0 + 1e-12) {
                        return Err(PlanError::Invalid(vec![FieldError::new(
                            "roi",
                            format!(
                                "part of the ROI is {d:.1} m from the nadir point, outside the resolution disk of radius {r_m:.1} m where the ground sample distance stays within {t} m"
                            ),
                        )]));
                    }
                }
            }
        }
        Scene::reached(camera, platform, gimbal, roi)
    }

    /// The validated ROI seen from `platform` with `camera` (a moving
    /// platform's reference position, a shrunk virtual sensor): the gimbal
    /// reach is checked again, nothing else needs to be. The resolution disk
    /// stays the one checked by [`Scene::new`].
    pub fn seen_from(&self, camera: Camera, platform: Platform) -> Result<Scene, PlanError> {
        Scene::reached(camera, platform, self.gimbal, self.roi.clone())
    }

    fn reached(camera: Camera, platform: Platform, gimbal: GimbalLimits, roi: Roi) -> Result<Scene, PlanError> {
        let sphere = SphereRoi::new(&platform, &roi);
        let mut out = Vec::new();
        let reach = [("pitch", sphere.lat_min, sphere.lat_max, gimbal.pitch), ("roll", sphere.lon_min, sphere.lon_max, gimbal.roll)];
        for (axis, lo, hi, limits) in reach {
            if lo < limits[0] || hi > limits[1] {
                out.push(FieldError::new(
                    "roi",
                    format!(
                        "seeing the ROI needs {axis} from {:.3} to {:.3} degrees, beyond the gimbal's {axis} limits [{:.3}, {:.3}]",
                        deg(lo),
                        deg(hi),
                        deg(limits[0]),
                        deg(limits[1])
                    ),
                ));
            }
        }
        if !out.is_empty() {
            return Err(PlanError::Invalid(out));
        }
        Ok(Scene { camera, platform, gimbal, roi, sphere })
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }
    /// The platform.
    pub fn platform(&self) -> &Platform {
        &self.platform
    }
    /// The gimbal limits.
    pub fn gimbal(&self) -> &GimbalLimits {
        &self.gimbal
    }
    /// The validated ROI (world coordinates, polygons counter-clockwise).
    pub fn roi(&self) -> &Roi {
        &self.roi
    }
}

/// Plan the coverage of `scene` with `method`.
///
/// # Examples
///
/// ```
/// use stepstare::coverage::{plan, Method, PlanOptions, Scene};
/// use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};
///
/// let roi = RoiShape::Circle { center: [1200.0, -300.0], radius: 900.0 };
/// let scene = Scene::new(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), &roi).unwrap();
/// let cov = plan(Method::Ahg, &scene, &PlanOptions::default()).unwrap();
/// assert!(!cov.cells.is_empty() && cov.zones >= 1);
/// assert!(stepstare::metrics::coverage_rate(&scene, &cov) >= 1.0 - 1e-9);
/// ```
///
/// Every returned cell is within the gimbal limits and has a bounded
/// footprint; otherwise the ROI cannot be covered and the answer is a
/// [`PlanError::Invalid`] naming `roi`.
pub fn plan(method: Method, scene: &Scene, opts: &PlanOptions) -> Result<Coverage, PlanError> {
    let cov = match method {
        Method::Ahg => calipers(scene, opts, ahg::Strides::Adaptive),
        Method::GridDco => calipers(scene, opts, ahg::Strides::Fixed),
        Method::ShgFill => fill::plan(scene, opts, fill::Grid::Seamless),
        Method::GridFill => fill::plan(scene, opts, fill::Grid::Fixed),
        Method::FloodFill => flood_fill::plan(scene, opts),
        Method::Pso => pso::plan(scene, opts),
        Method::Sidewinder => sidewinder::plan(scene, opts),
        Method::FewestCells => fewest::plan(scene, opts),
    }?;
    check_cells(scene, &cov)?;
    Ok(cov)
}

/// Estimate the cells of planning `scene` with `method` before doing it,
/// refusing what cannot be planned: the estimate runs AHG's zone stack and
/// calipers (microseconds, bounded by the cell cap), so an ROI whose stack
/// stalls at the horizon, whose cells would leave the gimbal limits or
/// reach the horizon, or whose AHG plan is over the cap is a
/// [`PlanError`] here, in the time AHG takes. `sidewinder` tiles the ground
/// with nadir footprints, so its estimate is also the ROI's area over one
/// tile's.
///
/// The estimate is AHG's count for every method; the other methods differ
/// from it by tens of percent on ordinary ROIs, and refuse during planning
/// (bounded by the same cap and the budget) when they need more.
///
/// # Examples
///
/// ```
/// use stepstare::coverage::{estimate, Method, PlanError, PlanOptions, Scene};
/// use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};
///
/// let scene = |radius| {
///     let roi = RoiShape::Circle { center: [0.0, 0.0], radius };
///     Scene::new(Camera::table1(), Platform::table1(), GimbalLimits::default(), None, &roi).unwrap()
/// };
/// let n = estimate(Method::Ahg, &scene(900.0), &PlanOptions::default()).unwrap();
/// assert!((4..=20).contains(&n), "{n}");
/// // A disk that reaches far past the horizon is refused at once.
/// assert!(matches!(estimate(Method::Ahg, &scene(1e8), &PlanOptions::default()), Err(PlanError::Invalid(_))));
/// ```
pub fn estimate(method: Method, scene: &Scene, opts: &PlanOptions) -> Result<usize, PlanError> {
    let quick = PlanOptions { budget: Budget::unlimited(), ..opts.clone() };
    let ahg = calipers(scene, &quick, ahg::Strides::Adaptive)?;
    check_cells(scene, &ahg)?;
    let mut n = ahg.cells.len();
    if method == Method::Sidewinder {
        let tiles = sidewinder::tile_estimate(scene)?;
        if tiles > opts.max_cells as f64 {
            return Err(PlanError::TooManyCells { limit: opts.max_cells });
        }
        n = n.max(tiles as usize);
    }
    Ok(n)
}

/// The dual-caliper planners: the paper's on circles and convex polygons,
/// their generalisation over slice components on regions.
pub(crate) fn calipers(scene: &Scene, opts: &PlanOptions, strides: ahg::Strides) -> Result<Coverage, PlanError> {
    match scene.roi() {
        Roi::Region(region) => region::plan(scene, region, opts, strides),
        _ => ahg::plan(scene, opts, strides),
    }
}

fn check_cells(scene: &Scene, cov: &Coverage) -> Result<(), PlanError> {
    match cov.cells.iter().find_map(|c| cell_problem(scene, c.orientation)) {
        Some(e) => Err(PlanError::Invalid(vec![e])),
        None => Ok(()),
    }
}

/// Why `o` cannot be a plan's cell: beyond the gimbal limits, or a
/// footprint reaching the horizon.
pub(crate) fn cell_problem(scene: &Scene, o: Orientation) -> Option<FieldError> {
    let why = if !scene.gimbal.contains(o) {
        "beyond the gimbal limits"
    } else {
        let r = o.rotation();
        if scene.camera.sensor_corners().iter().all(|c| crate::geometry::meets_ground(&(r * c))) {
            return None;
        }
        "whose footprint reaches the horizon"
    };
    Some(FieldError::new(
        "roi",
        format!("covering the ROI needs the orientation pitch {:.3}°, roll {:.3}°, {why}", deg(o.pitch), deg(o.roll)),
    ))
}
