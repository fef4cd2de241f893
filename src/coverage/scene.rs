//! The planning problem every coverage method takes: camera, platform,
//! gimbal and ROI, with the ROI seen on the virtual scanning sphere.

use super::slice::SphereRoi;
use crate::field::{Axis, Field, Invalid, Reason};
use crate::geometry::{Camera, GimbalKind, GimbalLimits, Orientation, Platform, Roi};
use std::sync::OnceLock;

/// A planning problem whose ROI the gimbal can reach: camera, platform,
/// gimbal limits and ROI.
///
/// Its parts are validated before (`planner::scene` and the planner's
/// validation check every value); [`Scene::new`] adds what only the
/// sphere shows, that the gimbal reaches every part of the ROI.
#[derive(Debug, Clone)]
pub struct Scene {
    pub(super) camera: Camera,
    pub(super) platform: Platform,
    pub(super) gimbal: GimbalLimits,
    pub(super) roi: Roi,
    /// The ROI on the scanning sphere: built with the scene for the
    /// kinds whose reach it checks, on first use for `yaw_pitch` (whose
    /// rings never need it).
    sphere: OnceLock<SphereRoi>,
    pub(super) kind: GimbalKind,
}

impl Scene {
    /// The scene of validated parts, or why the gimbal cannot reach the ROI
    /// (the pitch and roll ranges seeing it needs, beyond the limits).
    pub fn new(camera: Camera, platform: Platform, gimbal: GimbalLimits, roi: Roi) -> Result<Scene, Vec<Invalid>> {
        let sphere = SphereRoi::new(&platform, &roi);
        let mut out = Vec::new();
        let reach =
            [(Axis::Pitch, sphere.lat_min, sphere.lat_max, gimbal.pitch), (Axis::Roll, sphere.lon_min, sphere.lon_max, gimbal.roll)];
        for (axis, lo, hi, limits) in reach {
            if lo < limits[0] || hi > limits[1] {
                out.push(Invalid::new(Field::ROI, Reason::BeyondReach { axis, need: [lo, hi], limits }));
            }
        }
        if !out.is_empty() {
            return Err(out);
        }
        Ok(Scene { camera, platform, gimbal, roi, sphere: OnceLock::from(sphere), kind: GimbalKind::RollPitch })
    }

    /// [`Scene::new`] for a gimbal of `kind`: a `yaw_pitch` gimbal's reach
    /// is its planner's to check (it sees the ROI in yaw and pitch).
    pub fn for_kind(kind: GimbalKind, camera: Camera, platform: Platform, gimbal: GimbalLimits, roi: Roi) -> Result<Scene, Vec<Invalid>> {
        match kind {
            GimbalKind::YawPitch => Ok(Scene { camera, platform, gimbal, roi, sphere: OnceLock::new(), kind }),
            _ => Ok(Scene { kind, ..Scene::new(camera, platform, gimbal, roi)? }),
        }
    }

    /// The ROI on the scanning sphere.
    pub(super) fn sphere(&self) -> &SphereRoi {
        self.sphere.get_or_init(|| SphereRoi::new(&self.platform, &self.roi))
    }

    /// The gimbal's kinematics: how a cell's angles turn the camera.
    pub fn kind(&self) -> GimbalKind {
        self.kind
    }

    /// The ground footprint of a cell with the angles `o` (world
    /// coordinates, counter-clockwise), or `None` when a corner ray does
    /// not meet the ground.
    pub fn footprint(&self, o: Orientation) -> Option<[[f64; 2]; 4]> {
        self.platform.footprint_rotated(&self.camera, &self.kind.rotation(o))
    }

    /// The validated ROI seen from `platform` with `camera` (a moving
    /// platform's reference position, a shrunk virtual sensor): the gimbal
    /// reach is checked again, nothing else needs to be.
    pub fn seen_from(&self, camera: Camera, platform: Platform) -> Result<Scene, Vec<Invalid>> {
        Scene::for_kind(self.kind, camera, platform, self.gimbal, self.roi.clone())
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

    /// Why `o` cannot be a cell of this scene's plans: beyond the gimbal
    /// limits, or a footprint reaching the horizon.
    pub(crate) fn cell_problem(&self, o: Orientation) -> Option<Invalid> {
        let within = match self.kind {
            GimbalKind::YawPitch => o.pitch >= self.gimbal.pitch[0] && o.pitch <= self.gimbal.pitch[1] && self.gimbal.contains_yaw(o.roll),
            _ => self.gimbal.contains(o),
        };
        let why = if !within {
            "beyond the gimbal limits"
        } else {
            let r = self.kind.rotation(o);
            if self.camera.sensor_corners().iter().all(|c| crate::geometry::meets_ground(&(r * c))) {
                return None;
            }
            "whose footprint reaches the horizon"
        };
        Some(Invalid::new(Field::ROI, Reason::BadCell { orientation: o, why }))
    }
}
