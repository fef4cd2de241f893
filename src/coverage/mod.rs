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
//! A `yaw_pitch` (pan–tilt) scene plans with AHG in rings about the nadir
//! point (`rings/`), `fewest_cells` from those rings and `grid_fill` on
//! fixed pitch and yaw steps (`rings/grid.rs`); the other methods refuse
//! it on `gimbal.kind`.
//!
//! Every method also plans regions (concave polygons, holes, several
//! parts; [`crate::geometry::Region`]): AHG and `grid_dco` through the
//! slice components of `ahg/regions.rs`, the others through their
//! clipping or point tests.
//!
//! Every planner polls its [`Budget`] (passed beside the options, never in
//! them) and gives up with [`PlanError::Cancelled`] when it runs out.

mod ahg;
mod fewest;
mod flood_fill;
mod pso;
mod rings;
mod scanline_fill;
mod scene;
mod sidewinder;
mod slice;
mod trig;
mod zones;

pub use fewest::{FewestOptions, SHRINK, cell_count_lower_bound};
pub use pso::{PSO_THRESHOLD, PsoOptions};
pub use scene::Scene;
pub use sidewinder::nadir_tiles;
pub use slice::CIRCLE_MARGIN;

use crate::budget::{Budget, Cancelled};
use crate::field::{Field, GimbalField, Invalid};
use crate::geometry::{GimbalKind, Orientation, Roi};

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
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlanOptions {
    /// Refuse plans with more cells than this.
    pub max_cells: usize,
    /// Refuse `sidewinder` plans estimated at more cells than this: it
    /// replans after every stare, so its time grows with about the square
    /// of its cells (see `planner::cost`).
    pub sidewinder_max_cells: usize,
    /// Tunables of [`Method::Pso`].
    pub pso: PsoOptions,
    /// Tunables of [`Method::FewestCells`].
    pub fewest: FewestOptions,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions { max_cells: 5000, sidewinder_max_cells: 150, pso: PsoOptions::default(), fewest: FewestOptions::default() }
    }
}

/// Why no plan was produced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// Some input is invalid or cannot be planned; each entry names the
    /// input and says why.
    #[error("invalid input: {}", .0.iter().map(|e| format!("{:?}: {:?}", e.field, e.reason)).collect::<Vec<_>>().join("; "))]
    Invalid(Vec<Invalid>),
    /// The plan would need more cells than [`PlanOptions::max_cells`].
    #[error("the plan needs more than {limit} cells")]
    TooManyCells {
        /// The cap in force.
        limit: usize,
    },
    /// Refused by the estimate: planning would need more cells than a
    /// limit allows.
    #[error("the plan needs {} cells, over the limit of {}", .0.needed, .0.limit)]
    Oversized(Oversize),
    /// The budget ran out (deadline or cancellation) before the plan was done.
    #[error("{0}")]
    Cancelled(#[from] Cancelled),
    /// A bug: a plan that breaks what the planners promise (the text says what).
    #[error("{0}")]
    Bug(&'static str),
}

/// What the estimate refused: how many cells a plan needs, and which
/// limit it is over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Oversize {
    /// The cells the plan needs, as far as the estimate counted.
    pub needed: Needed,
    /// The limit in force.
    pub limit: usize,
    /// Which limit that is.
    pub cap: Cap,
}

/// A cell count from the estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Needed {
    /// About this many (AHG's count; other methods differ by tens of percent).
    About(usize),
    /// More than this many (the estimate stopped counting).
    MoreThan(usize),
}

impl std::fmt::Display for Needed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Needed::About(n) => write!(f, "about {n}"),
            Needed::MoreThan(n) => write!(f, "more than {n}"),
        }
    }
}

/// The limit a plan is over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cap {
    /// The cell cap ([`PlanOptions::max_cells`]).
    MaxCells,
    /// What a method can plan within a request's deadline (the method
    /// named grows faster than its cells).
    Method(Method),
}

impl From<Vec<Invalid>> for PlanError {
    fn from(e: Vec<Invalid>) -> Self {
        PlanError::Invalid(e)
    }
}

impl From<Invalid> for PlanError {
    fn from(e: Invalid) -> Self {
        PlanError::Invalid(vec![e])
    }
}

/// Plan the coverage of `scene` with `method`, with no deadline:
/// [`plan_within`] an unlimited budget.
///
/// # Examples
///
/// ```
/// use stepstare::coverage::{plan, Method, PlanOptions};
/// use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};
///
/// let roi = RoiShape::Circle { center: [1200.0, -300.0], radius: 900.0 };
/// let scene = stepstare::planner::scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), &roi).unwrap();
/// let cov = plan(Method::Ahg, &scene, &PlanOptions::default()).unwrap();
/// assert!(!cov.cells.is_empty() && cov.zones >= 1);
/// assert!(stepstare::metrics::coverage_rate(&scene, &cov) >= 1.0 - 1e-9);
/// ```
///
/// Every returned cell is within the gimbal limits and has a bounded
/// footprint; otherwise the ROI cannot be covered and the answer is a
/// [`PlanError::Invalid`] naming the ROI.
pub fn plan(method: Method, scene: &Scene, opts: &PlanOptions) -> Result<Coverage, PlanError> {
    plan_within(method, scene, opts, &Budget::unlimited())
}

/// [`plan`] that gives up with [`PlanError::Cancelled`] when `budget` runs
/// out.
pub fn plan_within(method: Method, scene: &Scene, opts: &PlanOptions, budget: &Budget) -> Result<Coverage, PlanError> {
    if scene.kind() == GimbalKind::YawPitch {
        let cov = match method {
            Method::Ahg => rings::plan(scene, opts, budget)?,
            Method::GridFill => rings::grid::plan(scene, opts, budget)?,
            Method::FewestCells => fewest::plan(scene, opts, budget)?,
            other => {
                return Err(Invalid::says(
                    Field::Gimbal(GimbalField::Kind),
                    format!(
                        "{} plans for the roll/pitch kinds only; use \"ahg\", \"fewest_cells\" or \"grid_fill\" with a yaw_pitch gimbal",
                        other.name()
                    ),
                )
                .into());
            }
        };
        check_cells(scene, &cov)?;
        return Ok(cov);
    }
    let cov = match method {
        Method::Ahg => calipers(scene, opts, ahg::Strides::Adaptive, budget),
        Method::GridDco => calipers(scene, opts, ahg::Strides::Fixed, budget),
        Method::ShgFill => scanline_fill::plan(scene, opts, scanline_fill::Grid::Seamless, budget),
        Method::GridFill => scanline_fill::plan(scene, opts, scanline_fill::Grid::Fixed, budget),
        Method::FloodFill => flood_fill::plan(scene, opts, budget),
        Method::Pso => pso::plan(scene, opts, budget),
        Method::Sidewinder => sidewinder::plan(scene, opts, budget),
        Method::FewestCells => fewest::plan(scene, opts, budget),
    }?;
    check_cells(scene, &cov)?;
    Ok(cov)
}

/// The dual-caliper planners: the paper's on circles and convex polygons,
/// their generalisation over slice components on regions.
pub(crate) fn calipers(scene: &Scene, opts: &PlanOptions, strides: ahg::Strides, budget: &Budget) -> Result<Coverage, PlanError> {
    match scene.roi() {
        Roi::Region(region) => ahg::regions::plan(scene, region, opts, strides, budget),
        _ => ahg::plan(scene, opts, strides, budget),
    }
}

fn check_cells(scene: &Scene, cov: &Coverage) -> Result<(), PlanError> {
    match cov.cells.iter().find_map(|c| scene.cell_problem(c.orientation)) {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}

/// The one refusal of the ROI as a whole for a reason in words.
pub(crate) fn roi_refused(text: &str) -> PlanError {
    Invalid::says(Field::ROI, text).into()
}
