//! Every check of a plan request and of a profile, in one place: the
//! equipment (camera, gimbal, timing, resolution threshold), the platform,
//! what the request asks of them together, the ROI (by
//! [`validate_roi`]), the resolution disk and the gimbal's reach. Refusals
//! name the input as a typed [`Field`]; the API spells it.

use super::{Equipment, Request};
use crate::coverage::{Method, PlanError, Scene};
use crate::field::{CameraField, Field, GimbalField, Invalid, PlatformField, Reason};
use crate::geometry::{Camera, GimbalKind, GimbalLimits, MAX_COORDINATE_M, Platform, RoiShape, resolution_radius, validate_roi};
use crate::path::{PathCost, PathKind, Timing};

/// Longest profile name, characters.
pub const MAX_NAME_CHARS: usize = 200;

/// Fastest platform accepted, m/s on either axis.
pub const MAX_SPEED_M_S: f64 = 1000.0;

fn positive(field: Field, v: f64, errs: &mut Vec<Invalid>) {
    if !v.is_finite() {
        errs.push(Invalid::new(field, Reason::NotFinite));
    } else if v <= 0.0 {
        errs.push(Invalid::new(field, Reason::NotPositive(v)));
    }
}

/// The camera, gimbal limits and resolution threshold on their own.
fn check_optics(camera: &Camera, gimbal: &GimbalLimits, resolution_threshold: Option<f64>) -> Vec<Invalid> {
    let mut errs = Vec::new();
    let cam = |f| Field::Camera(Some(f));
    positive(cam(CameraField::FocalLength), camera.focal_length, &mut errs);
    positive(cam(CameraField::PixelSize), camera.pixel_size, &mut errs);
    // A metre of focal length or a centimetre of pixel pitch is no camera;
    // beyond such sizes the VSS radius (a sum of squares) would overflow.
    if camera.focal_length > 1.0 {
        errs.push(Invalid::new(cam(CameraField::FocalLength), Reason::AtMost(1.0)));
    }
    if camera.pixel_size > 1e-2 {
        errs.push(Invalid::new(cam(CameraField::PixelSize), Reason::AtMost(1e-2)));
    }
    if camera.pixels_x == 0 {
        errs.push(Invalid::says(cam(CameraField::PixelsX), "must be at least 1"));
    }
    if camera.pixels_y == 0 {
        errs.push(Invalid::says(cam(CameraField::PixelsY), "must be at least 1"));
    }
    let q = std::f64::consts::FRAC_PI_2;
    for (field, l) in [(GimbalField::PitchLimits, gimbal.pitch), (GimbalField::RollLimits, gimbal.roll)] {
        let field = Field::Gimbal(field);
        if !(l[0].is_finite() && l[1].is_finite()) {
            errs.push(Invalid::says(field, "limits must be finite numbers"));
        } else if l[0] >= l[1] {
            errs.push(Invalid::says(field, "the minimum must be below the maximum"));
        } else if l[0] < -q - 1e-12 || l[1] > q + 1e-12 {
            errs.push(Invalid::new(field, Reason::LimitsWithin([-q, q])));
        }
    }
    if let Some(t) = resolution_threshold {
        positive(Field::ResolutionThreshold, t, &mut errs);
    }
    errs
}

/// The camera, gimbal limits and resolution threshold of `e` on their own,
/// and the limits its kind has.
pub(super) fn optics(e: &Equipment) -> Vec<Invalid> {
    let mut errs = check_optics(&e.camera, &e.gimbal, e.resolution_threshold);
    errs.extend(kind_axes(e));
    errs
}

/// The axes of `e`'s kind: a yaw range for `yaw_pitch` only (within a
/// turn either way), a roll range for the roll/pitch kinds only.
pub(super) fn kind_axes(e: &Equipment) -> Vec<Invalid> {
    let d = GimbalLimits::default();
    let mut errs = Vec::new();
    let yaw = Field::Gimbal(GimbalField::YawLimits);
    match e.kind {
        GimbalKind::YawPitch => {
            if e.gimbal.roll != d.roll {
                errs.push(Invalid::says(
                    Field::Gimbal(GimbalField::RollLimits),
                    "a yaw_pitch gimbal has no roll axis: give yaw_limits_deg instead",
                ));
            }
            let l = e.gimbal.yaw;
            let turn = std::f64::consts::TAU;
            if !(l[0].is_finite() && l[1].is_finite()) {
                errs.push(Invalid::says(yaw, "limits must be finite numbers"));
            } else if l[0] >= l[1] {
                errs.push(Invalid::says(yaw, "the minimum must be below the maximum"));
            } else if l[0] < -turn - 1e-12 || l[1] > turn + 1e-12 {
                errs.push(Invalid::new(yaw, Reason::LimitsWithin([-turn, turn])));
            }
        }
        GimbalKind::RollPitch | GimbalKind::PitchRoll => {
            if e.gimbal.yaw != d.yaw {
                errs.push(Invalid::says(yaw, format!("only a yaw_pitch gimbal has a yaw axis; this one is {}", e.kind.name())));
            }
        }
    }
    errs
}

/// Whether `e`'s outer axis turns without end: a continuous yaw.
pub fn outer_axis_wraps(e: &Equipment) -> bool {
    e.kind == GimbalKind::YawPitch && e.gimbal.yaw_continuous()
}

/// The timing model of `e` (docs/geometry.md, "Time"): `None` without
/// rates.
pub fn timing(e: &Equipment) -> Result<Option<Timing>, Vec<Invalid>> {
    let mut errs = Vec::new();
    let positive_pair = |field: GimbalField, v: [f64; 2], errs: &mut Vec<Invalid>| {
        if !v.iter().all(|x| x.is_finite() && *x > 0.0) {
            errs.push(Invalid::says(Field::Gimbal(field), "both values must be finite and > 0"));
        }
    };
    let non_negative = |field: Field, v: Option<f64>, errs: &mut Vec<Invalid>| {
        if v.is_some_and(|x| !(x.is_finite() && x >= 0.0)) {
            errs.push(Invalid::says(field, "must be a finite number ≥ 0"));
        }
    };
    if let Some(r) = e.max_rate {
        positive_pair(GimbalField::MaxRate, r, &mut errs);
    }
    if let Some(a) = e.max_accel {
        positive_pair(GimbalField::MaxAccel, a, &mut errs);
        if e.max_rate.is_none() {
            errs.push(needs_rates(Field::Gimbal(GimbalField::MaxAccel), "an acceleration limit needs ", " too"));
        }
    }
    non_negative(Field::Gimbal(GimbalField::Settle), e.settle, &mut errs);
    non_negative(Field::Camera(Some(CameraField::Exposure)), e.exposure, &mut errs);
    if !errs.is_empty() {
        return Err(errs);
    }
    Ok(e.max_rate.map(|rate| Timing {
        rate,
        accel: e.max_accel,
        settle: e.settle.unwrap_or(0.0),
        exposure: e.exposure.unwrap_or(0.0),
        wraps: outer_axis_wraps(e),
    }))
}

fn needs_rates(field: Field, before: &str, after: &str) -> Invalid {
    Invalid::new(field, Reason::mentions(before, Field::Gimbal(GimbalField::MaxRate), after))
}

/// The profile name rule: stored profiles need a name (`required`),
/// inline ones may omit it; when given, 1 to [`MAX_NAME_CHARS`] characters.
pub fn name(name: Option<&str>, required: bool) -> Option<Invalid> {
    let blank = name.is_none_or(|n| n.trim().is_empty());
    let long = name.is_some_and(|n| n.chars().count() > MAX_NAME_CHARS);
    let why = match (required, blank, long) {
        (true, true, _) => "a stored profile needs a non-empty name".to_string(),
        (true, false, true) => format!("at most {MAX_NAME_CHARS} characters"),
        (false, _, _) if name.is_some() && (blank || long) => format!("when given, 1 to {MAX_NAME_CHARS} characters"),
        _ => return None,
    };
    Some(Invalid::says(Field::ProfileName, why))
}

/// Every check of a profile to be stored: its name, then its equipment.
pub fn profile(profile_name: Option<&str>, e: &Equipment) -> Vec<Invalid> {
    let mut errs: Vec<Invalid> = name(profile_name, true).into_iter().collect();
    errs.extend(optics(e));
    if let Err(t) = timing(e) {
        errs.extend(t);
    }
    errs
}

/// The platform's values on their own.
fn check_platform(platform: &Platform, errs: &mut Vec<Invalid>) {
    let field = |f| Field::Platform(f);
    positive(field(PlatformField::Altitude), platform.altitude, errs);
    if platform.altitude > MAX_COORDINATE_M {
        errs.push(Invalid::new(field(PlatformField::Altitude), Reason::AtMost(MAX_COORDINATE_M)));
    }
    if !platform.heading.is_finite() {
        errs.push(Invalid::new(field(PlatformField::Heading), Reason::NotFinite));
    }
    if !(platform.position[0].is_finite() && platform.position[1].is_finite()) {
        errs.push(Invalid::says(field(PlatformField::Position), "coordinates must be finite numbers"));
    } else if platform.position.iter().any(|v| v.abs() > MAX_COORDINATE_M) {
        errs.push(Invalid::says(field(PlatformField::Position), format!("coordinates must lie within ±{MAX_COORDINATE_M:e} m")));
    }
}

/// The scene of a camera, platform, gimbal and ROI: every value checked,
/// the ROI inside the resolution disk when a threshold (the largest
/// acceptable ground sample distance of the line of sight, metres) is
/// given, and within the gimbal's reach.
///
/// # Examples
///
/// ```
/// use stepstare::coverage::PlanError;
/// use stepstare::field::{Field, RoiField};
/// use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};
/// use stepstare::planner::scene;
///
/// let circle = |radius| RoiShape::Circle { center: [1200.0, -300.0], radius };
/// assert!(scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), &circle(900.0)).is_ok());
/// let Err(PlanError::Invalid(e)) = scene(Camera::table1(), Platform::table1(), GimbalLimits::default(), None, &circle(-1.0)) else {
///     unreachable!()
/// };
/// assert_eq!(e[0].field, Field::Roi(RoiField::Radius));
/// ```
pub fn scene(
    camera: Camera,
    platform: Platform,
    gimbal: GimbalLimits,
    resolution_threshold: Option<f64>,
    roi: &RoiShape,
) -> Result<Scene, PlanError> {
    scene_for(GimbalKind::RollPitch, camera, platform, gimbal, resolution_threshold, roi)
}

/// [`scene`] for a gimbal of `kind`.
pub fn scene_for(
    kind: GimbalKind,
    camera: Camera,
    platform: Platform,
    gimbal: GimbalLimits,
    resolution_threshold: Option<f64>,
    roi: &RoiShape,
) -> Result<Scene, PlanError> {
    let mut errs = check_optics(&camera, &gimbal, resolution_threshold);
    check_platform(&platform, &mut errs);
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
                return Err(Invalid::says(
                    Field::ResolutionThreshold,
                    format!("even straight down the ground sample distance exceeds {t} m at this altitude"),
                )
                .into());
            }
            Some(r_m) => {
                let d = roi.max_distance_from(platform.position);
                if d > r_m * (1.0 + 1e-12) {
                    return Err(Invalid::says(
                        Field::ROI,
                        format!(
                            "part of the ROI is {d:.1} m from the nadir point, outside the resolution disk of radius {r_m:.1} m where the ground sample distance stays within {t} m"
                        ),
                    )
                    .into());
                }
            }
        }
    }
    Ok(Scene::for_kind(kind, camera, platform, gimbal, roi)?)
}

/// What a request is once checked: its timing model and scene.
pub(super) struct Checked {
    pub timing: Option<Timing>,
    pub scene: Scene,
    pub terrain: Option<super::OnTerrain>,
}

/// The scene of `req` on its ground: on a plane, today's scene with the
/// altitude above the plane; on a terrain, the ROI's image
/// ([`super::terrain::scene_on`]) after the values a terrain cannot
/// change are checked.
fn grounded_scene(req: &Request) -> Result<(Scene, Option<super::OnTerrain>), PlanError> {
    let e = &req.equipment;
    let amsl = Field::Platform(PlatformField::AltitudeAmsl);
    if let Some(a) = req.altitude_amsl
        && !(a.is_finite() && a.abs() <= MAX_COORDINATE_M)
    {
        return Err(Invalid::says(amsl, format!("must be a finite number within ±{MAX_COORDINATE_M:e} m")).into());
    }
    let camera_z = super::terrain::camera_height(req)?;
    match &req.ground {
        super::Ground::Flat { elevation } => {
            if req.altitude_amsl.is_some() && camera_z <= *elevation {
                return Err(Invalid::says(amsl, format!("the platform at {camera_z} m is not above the ground at {elevation} m")).into());
            }
            let platform = Platform { altitude: camera_z - elevation, ..req.platform };
            Ok((scene_for(e.kind, e.camera, platform, e.gimbal, e.resolution_threshold, &req.roi)?, None))
        }
        super::Ground::Terrain(surface) => {
            // The altitude is checked as given (a placeholder when the
            // height on the datum is); the terrain sets the rest.
            let given = Platform { altitude: if req.altitude_amsl.is_some() { 1.0 } else { req.platform.altitude }, ..req.platform };
            let mut errs = check_optics(&e.camera, &e.gimbal, e.resolution_threshold);
            check_platform(&given, &mut errs);
            let roi = match validate_roi(&req.roi) {
                Ok(r) => Some(r),
                Err(v) => {
                    errs.extend(v);
                    None
                }
            };
            let Some(roi) = roi.filter(|_| errs.is_empty()) else {
                return Err(PlanError::Invalid(errs));
            };
            let (scene, on) = super::terrain::scene_on(req, surface, &roi, camera_z)?;
            Ok((scene, Some(on)))
        }
    }
}

/// Every check of `req`, in the order a person fixes them: the seed, the
/// timing model, what the path and the motion need of it, then the scene,
/// then what the method can do.
pub(super) fn request(req: &Request) -> Result<Checked, PlanError> {
    if req.seed.is_some_and(|s| s > i64::MAX as u64) {
        return Err(Invalid::says(Field::Seed, format!("an integer from 0 to {} (int64)", i64::MAX)).into());
    }
    let timing = timing(&req.equipment)?;
    if req.path_cost == PathCost::Time && timing.is_none() {
        return Err(needs_rates(Field::PathCost, "\"time\" needs the gimbal's rates: give ", "").into());
    }
    if req.moves() {
        let field = Field::Platform(PlatformField::Velocity);
        let v = req.velocity;
        if !v.iter().all(|x| x.is_finite() && x.abs() <= MAX_SPEED_M_S) {
            return Err(Invalid::says(field, format!("components must be finite numbers within ±{MAX_SPEED_M_S} m/s")).into());
        }
        if timing.is_none() {
            return Err(needs_rates(field, "a moving platform needs the gimbal's rates (", ") to know when each stare happens").into());
        }
        if req.method != Method::Ahg {
            return Err(Invalid::says(field, format!("{} plans for a platform that holds still; use \"ahg\"", req.method.name())).into());
        }
    }
    if matches!(req.ground, super::Ground::Terrain(_)) && !matches!(req.method, Method::Ahg | Method::FewestCells) {
        return Err(Invalid::says(
            Field::Terrain,
            format!("{} plans on flat ground only; use \"ahg\" or \"fewest_cells\" on a terrain", req.method.name()),
        )
        .into());
    }
    let (scene, terrain) = grounded_scene(req)?;
    if let Some(on) = terrain.as_ref().filter(|_| req.moves()) {
        // A moving plan checks its stares on every surface triangle under
        // the ROI, kept in memory: refused before any is made.
        let n = crate::terrain::RoiMesh::triangles_at_most(&on.surface, &on.roi_map);
        if n > crate::terrain::cover::MAX_MESH_TRIANGLES {
            return Err(Invalid::says(
                Field::Platform(PlatformField::Velocity),
                format!(
                    "a moving plan checks its stares on each terrain triangle under the ROI: this one has about {n}, more than {}; plan the ROI in parts, or hold still",
                    crate::terrain::cover::MAX_MESH_TRIANGLES
                ),
            )
            .into());
        }
    }
    if req.method == Method::Pso && req.path == PathKind::Boustrophedon {
        return Err(Invalid::says(
            Field::Path,
            "pso places its cells freely, not in rows, so it has no boustrophedon path: use \"tour\" or \"none\"",
        )
        .into());
    }
    Ok(Checked { timing, scene, terrain })
}
