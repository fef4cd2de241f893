//! Planning on the ground a request names (docs/geometry.md, "Terrain"): a
//! plane at some elevation, or a terrain surface. On a terrain the ROI is
//! planned as the camera sees it ([`mod@crate::terrain::seen`]): its image on
//! a plane below the camera is a polygon region that the region planners
//! cover exactly, and whatever covers the image covers the terrain. The
//! answer then says where each stare meets the terrain, which share of the
//! ROI is hidden behind it, and the finest detail it resolves.

use super::Request;
use crate::budget::Budget;
use crate::coverage::{Coverage, PlanError, Scene};
use crate::field::{Field, Invalid, PlatformField, RoiField};
use crate::geometry::{Camera, GimbalKind, GimbalLimits, LocalPlane, Orientation, Platform, Roi, RoiShape, circumscribed, roi_polygon};
use crate::terrain::{EnuFrame, Frustum, MapFrame, RoiMesh, Seen, SeenError, Surface, seen};
use geo::{Coord, MapCoords, MultiPolygon};
use nalgebra::Vector3;
use std::sync::Arc;

/// Vertices of the circumscribed polygon that stands for a circle ROI on
/// a terrain (each of its edges is then split at every grid line it
/// crosses).
pub const TERRAIN_CIRCLE_SEGMENTS: usize = 128;

/// Points sampled on each side of a footprint on the terrain.
pub const FOOTPRINT_SIDE_POINTS: usize = 8;

/// The ground a request's ROI lies on.
#[derive(Debug, Clone, PartialEq)]
pub enum Ground {
    /// A horizontal plane `elevation` metres up (the paper's ground at 0).
    Flat {
        /// Height of the plane on the datum of `altitude_amsl`, metres.
        elevation: f64,
    },
    /// A terrain surface; world metres are its ENU frame.
    Terrain(Arc<Surface>),
}

impl Default for Ground {
    fn default() -> Self {
        Ground::Flat { elevation: 0.0 }
    }
}

/// A request's scene on a terrain, with what the answer needs of it.
#[derive(Debug, Clone)]
pub struct OnTerrain {
    /// The surface.
    pub surface: Arc<Surface>,
    /// The camera in ENU metres at time 0.
    pub camera: [f64; 3],
    /// The ROI's image and its extremes.
    pub seen: Seen,
    /// The ROI in the surface's map coordinates.
    pub roi_map: MultiPolygon<f64>,
}

/// What a plan on a terrain adds to its answer.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainFacts {
    /// The camera in ENU metres.
    pub camera: [f64; 3],
    /// Share of the ROI's map area hidden from the camera, estimated on a
    /// lattice of [`TerrainFacts::samples`] points.
    pub occluded_fraction: f64,
    /// Lattice points of the estimate inside the ROI.
    pub samples: usize,
    /// Largest line-of-sight ground sample distance over the ROI, metres.
    pub max_gsd: f64,
    /// Where each cell's line of sight meets the terrain (ENU), `None`
    /// when it leaves the grid first.
    pub aims: Vec<Option<[f64; 3]>>,
    /// A point on each cell's line of sight (ENU): its aim, or where a
    /// sight that leaves the grid crosses the image plane (a gimbal pointed
    /// at either looks the same way).
    pub sights: Vec<[f64; 3]>,
    /// The ENU frame of a DEM's longitude and latitude (`None`: the map is
    /// ENU metres), for answers in WGS84.
    pub enu_frame: Option<EnuFrame>,
    /// Each cell's footprint on the terrain (ENU), its sides sampled.
    pub footprints: Vec<Vec<[f64; 3]>>,
    /// The terrain's height under the platform, when the grid has one.
    pub nadir_ground: Option<f64>,
    /// The hidden parts of the ROI in map coordinates, at the resolution
    /// of the occlusion estimate ([`super::hidden`]).
    pub hidden: MultiPolygon<f64>,
    /// Whether part of the ROI faces away from the camera.
    pub folds: bool,
    /// The surface planned on (for pictures: its heights under the plan).
    pub surface: Arc<Surface>,
    /// The ROI in the surface's map coordinates.
    pub roi_map: MultiPolygon<f64>,
}

/// The camera's height in the ground's frame: `amsl` when given, else the
/// platform's altitude above the ground under it.
pub(super) fn camera_height(req: &Request) -> Result<f64, PlanError> {
    let p = &req.platform;
    let above = |ground: f64| req.altitude_amsl.unwrap_or(ground + p.altitude);
    match &req.ground {
        Ground::Flat { elevation } => {
            if !elevation.is_finite() || elevation.abs() > 1e5 {
                return Err(Invalid::says(Field::Terrain, "elevation_m must be a finite number within ±100 km").into());
            }
            Ok(above(*elevation))
        }
        Ground::Terrain(s) => {
            if req.altitude_amsl.is_some() {
                return Ok(above(0.0));
            }
            let nadir = map_point(s, p.position);
            match s.height_at(nadir) {
                Some(h) => Ok(h + p.altitude),
                None => Err(Invalid::says(
                    Field::Platform(PlatformField::Altitude),
                    "the terrain has no height under the platform to count the altitude from: give altitude_amsl_m instead",
                )
                .into()),
            }
        }
    }
}

/// The map point of world point `p` on `s`.
fn map_point(s: &Surface, p: [f64; 2]) -> [f64; 2] {
    match s.frame() {
        MapFrame::Local => p,
        MapFrame::Geodetic { origin_deg } => LocalPlane::new(origin_deg).map_or(p, |plane| plane.to_wgs84(p)),
    }
}

/// The ROI in `s`'s map coordinates: outer rings counter-clockwise, holes
/// clockwise, a circle as its circumscribed polygon.
fn roi_on(s: &Surface, roi: &Roi) -> MultiPolygon<f64> {
    let mp = match roi {
        Roi::Circle { center, radius } => {
            MultiPolygon(vec![crate::geometry::ring(circumscribed(*center, *radius, TERRAIN_CIRCLE_SEGMENTS))])
        }
        _ => roi_polygon(roi),
    };
    match s.frame() {
        MapFrame::Local => mp,
        MapFrame::Geodetic { origin_deg } => match LocalPlane::new(origin_deg) {
            Ok(plane) => mp.map_coords(|c| {
                let [x, y] = plane.to_wgs84([c.x, c.y]);
                Coord { x, y }
            }),
            Err(_) => mp,
        },
    }
}

/// The scene of `req` on the surface `s`: the platform above the ROI's
/// image plane, the image as the ROI, checked against the resolution
/// threshold by true slant range.
pub(super) fn scene_on(req: &Request, s: &Arc<Surface>, roi: &Roi, camera_z: f64) -> Result<(Scene, OnTerrain), PlanError> {
    let p = &req.platform;
    let camera = [p.position[0], p.position[1], camera_z];
    let roi_map = roi_on(s, roi);
    let seen = seen(s, &roi_map, camera).map_err(|e| match e {
        SeenError::CameraBelow { .. } => {
            let field = if req.altitude_amsl.is_some() { PlatformField::AltitudeAmsl } else { PlatformField::Altitude };
            Invalid::says(Field::Platform(field), format!("the platform must be above the ROI's terrain: {e}"))
        }
        SeenError::OffSurface { .. } => Invalid::says(Field::ROI, format!("{e}; the ROI must lie on samples with data")),
        SeenError::TooDetailed { .. } => Invalid::says(Field::ROI, format!("{e}: simplify the ROI or use a coarser terrain")),
    })?;
    let e = &req.equipment;
    if let Some(t) = e.resolution_threshold {
        let gsd = seen.max_range * e.camera.pixel_size / e.camera.focal_length;
        if gsd > t * (1.0 + 1e-12) {
            return Err(Invalid::says(
                Field::ROI,
                format!(
                    "part of the ROI's terrain is {:.1} m from the camera, where the ground sample distance is {gsd:.3} m, above the threshold of {t} m",
                    seen.max_range
                ),
            )
            .into());
        }
    }
    let scene = image_scene(e.kind, e.camera, e.gimbal, p, camera_z, &seen)?;
    Ok((scene, OnTerrain { surface: Arc::clone(s), camera, seen, roi_map }))
}

/// The scene of the ROI's image `seen` for a `kind` gimbal with `camera`
/// and `gimbal` limits, from a camera `camera_z` high above the platform
/// `p`'s position.
fn image_scene(
    kind: GimbalKind,
    camera: Camera,
    gimbal: GimbalLimits,
    p: &Platform,
    camera_z: f64,
    seen: &Seen,
) -> Result<Scene, PlanError> {
    let shape = RoiShape::MultiPolygon { polygons: seen.parts.clone() };
    let virtual_platform = Platform { altitude: camera_z - seen.plane_z, ..*p };
    let checked = |shape: &RoiShape| super::validate::scene_for(kind, camera, virtual_platform, gimbal, None, shape);
    let scene = match checked(&shape) {
        // Should the image's rings not pass the region checks (rings that
        // touch along an edge, say), its convex hull stands in: it covers
        // the image, at the price of more cells.
        Err(PlanError::Invalid(errs)) if errs.iter().any(|i| matches!(i.field, Field::Roi(r) if r != RoiField::Whole)) => {
            let pts: Vec<geo::Coord<f64>> = seen.parts.iter().flat_map(|p| &p.vertices).map(|v| geo::Coord { x: v[0], y: v[1] }).collect();
            let hull = geo::ConvexHull::convex_hull(&geo::MultiPoint::from(pts.into_iter().map(geo::Point::from).collect::<Vec<_>>()));
            let mut vertices: Vec<[f64; 2]> = hull.exterior().0.iter().map(|c| [c.x, c.y]).collect();
            vertices.pop();
            checked(&RoiShape::Polygon { vertices, holes: vec![] })
        }
        other => other,
    };
    scene.map_err(|err| match err {
        PlanError::Invalid(errs) => {
            // The image is ours: a refusal of it is the ROI's (beyond the
            // gimbal's reach), said of the ROI as a whole.
            PlanError::Invalid(errs.into_iter().map(|i| Invalid { field: Field::ROI, ..i }).collect())
        }
        other => other,
    })
}

/// A direction of the camera frame, turned by a `kind` gimbal at `o`, in
/// ENU for `heading`.
fn enu_direction(kind: GimbalKind, o: Orientation, heading: f64, d: Vector3<f64>) -> [f64; 3] {
    let b = kind.rotation(o) * d;
    let (s, c) = heading.sin_cos();
    // X_b = (sin ψ, cos ψ, 0), Y_b = (cos ψ, −sin ψ, 0), Z_b = (0, 0, −1).
    [b.x * s + b.y * c, b.x * c - b.y * s, -b.z]
}

/// Where the ray from `camera` along `dir` meets the terrain (ENU), or
/// `None`; and that point, or else the ray's point on the image plane.
fn on_terrain(on: &OnTerrain, c: [f64; 3], dir: [f64; 3]) -> (Option<[f64; 3]>, [f64; 3]) {
    let range = 4.0 * on.seen.max_range + (c[2] - on.surface.height_range()[0]).abs();
    let hit = on.surface.ray_hit(c, dir, range);
    let enu = hit.map(|(m, h)| on.surface.lift(m, h));
    let t = (c[2] - on.seen.plane_z) / -dir[2];
    (enu, enu.unwrap_or([c[0] + t * dir[0], c[1] + t * dir[1], on.seen.plane_z]))
}

/// The answer's facts of `cov` planned on `on` with `camera`, each cell
/// stared at from `cameras` (ENU; `on`'s camera for all when `None`).
pub(super) fn facts(
    on: &OnTerrain,
    kind: GimbalKind,
    camera: &Camera,
    heading: f64,
    cov: &Coverage,
    cameras: Option<&[[f64; 3]]>,
) -> TerrainFacts {
    let n = cov.cells.len();
    let (mut aims, mut sights, mut footprints) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let s = &on.surface;
    let corners = camera.sensor_corners();
    for (i, cell) in cov.cells.iter().enumerate() {
        let o = cell.orientation;
        let from = cameras.and_then(|c| c.get(i).copied()).unwrap_or(on.camera);
        let (aim, sight) = on_terrain(on, from, enu_direction(kind, o, heading, Vector3::new(0.0, 0.0, 1.0)));
        aims.push(aim);
        sights.push(sight);
        let mut ring = Vec::with_capacity(4 * FOOTPRINT_SIDE_POINTS);
        for k in 0..4 {
            let (a, b) = (corners[k], corners[(k + 1) % 4]);
            for i in 0..FOOTPRINT_SIDE_POINTS {
                let d = a + (b - a) * (i as f64 / FOOTPRINT_SIDE_POINTS as f64);
                ring.push(on_terrain(on, from, enu_direction(kind, o, heading, d)).1);
            }
        }
        footprints.push(ring);
    }
    let hidden = super::hidden::hidden(on);
    let (nadir_map, _) = s.unlift([on.camera[0], on.camera[1], 0.0]);
    TerrainFacts {
        camera: on.camera,
        occluded_fraction: hidden.fraction,
        samples: hidden.samples,
        max_gsd: on.seen.max_range * camera.pixel_size / camera.focal_length,
        aims,
        sights,
        enu_frame: s.enu_frame(),
        footprints,
        nadir_ground: s.height_at(nadir_map),
        hidden: hidden.parts,
        folds: on.seen.folds,
        surface: Arc::clone(s),
        roi_map: on.roi_map.clone(),
    }
}

/// A terrain as a plan for a moving platform needs it: the ROI's image
/// from any position at the scan's height (one image plane charts the
/// directions of one camera only), and the surface under the ROI, where
/// the stares from their own positions are checked.
#[derive(Debug, Clone)]
pub struct MovingTerrain {
    /// The scene at time 0.
    on: OnTerrain,
    mesh: RoiMesh,
}

impl MovingTerrain {
    /// The terrain of the scene `on` (at time 0), within `budget`.
    pub fn new(on: &OnTerrain, budget: &Budget) -> Result<MovingTerrain, PlanError> {
        Ok(MovingTerrain { mesh: RoiMesh::new(&on.surface, &on.roi_map, budget)?, on: on.clone() })
    }

    /// The scene of `base`'s gimbal with `camera` from a camera at the
    /// scan's height above `at`, and its image of the ROI.
    pub fn scene(&self, base: &Scene, camera: Camera, at: &Platform) -> Result<(Scene, OnTerrain), PlanError> {
        let eye = [at.position[0], at.position[1], self.on.camera[2]];
        let seen = seen(&self.on.surface, &self.on.roi_map, eye)
            .map_err(|e| Invalid::says(Field::ROI, format!("seen from {:?} m on the way: {e}", at.position)))?;
        let scene = image_scene(base.kind(), camera, *base.gimbal(), at, eye[2], &seen)?;
        Ok((scene, OnTerrain { surface: Arc::clone(&self.on.surface), camera: eye, seen, roi_map: self.on.roi_map.clone() }))
    }

    /// Where the line of sight of a cell at `o` from `on`'s camera meets
    /// the terrain (or else its image plane): world metres and the height
    /// above the image plane of the scene at time 0.
    pub fn target(&self, on: &OnTerrain, kind: GimbalKind, o: Orientation, heading: f64) -> [f64; 3] {
        let (_, q) = on_terrain(on, on.camera, enu_direction(kind, o, heading, Vector3::new(0.0, 0.0, 1.0)));
        [q[0], q[1], q[2] - self.on.seen.plane_z]
    }

    /// The camera over the platform position `p`, ENU.
    pub fn camera_at(&self, p: [f64; 2]) -> [f64; 3] {
        [p[0], p[1], self.on.camera[2]]
    }

    /// The share of the ROI's map area that the stares `(angles, platform
    /// position)` of a `kind` gimbal with `camera` cover from their own
    /// positions, by exact clipping on the surface; `None` when a stare's
    /// footprint is unbounded.
    pub fn coverage_rate(
        &self,
        kind: GimbalKind,
        camera: &Camera,
        heading: f64,
        stares: impl Iterator<Item = (Orientation, [f64; 2])>,
        budget: &Budget,
    ) -> Result<Option<f64>, PlanError> {
        let corners = camera.sensor_corners();
        let mut frusta = Vec::new();
        for (o, p) in stares {
            let rays = corners.map(|c| enu_direction(kind, o, heading, c));
            let Some(f) = Frustum::new(self.camera_at(p), rays, self.mesh.z_range()) else { return Ok(None) };
            frusta.push(f);
        }
        Ok(Some(self.mesh.coverage_rate(&frusta, 1e-9, budget)?))
    }
}
