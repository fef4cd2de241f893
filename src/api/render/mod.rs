//! Renderers: each formats a [`Planned`] as one answer format, computing
//! nothing the planner has not (degrees and units only).
//!
//! - [`json`]: the plan answer (`PlanResponse`);
//! - [`geojson`]: an RFC 7946 FeatureCollection in WGS84;
//! - [`svg`]: a picture;
//! - [`qgc`]: a QGroundControl `.plan` mission.

pub mod geojson;
mod hillshade;
pub mod json;
pub mod qgc;
pub mod svg;

use super::convert::Output;
use super::dto::OutputFormat;
use super::error::ApiError;
use crate::planner::Planned;

/// A rendered answer: the body and its media type.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    /// `application/json`, `application/geo+json` or `image/svg+xml`.
    pub content_type: &'static str,
    /// The body.
    pub body: String,
}

/// Render `p` as `out` says: a plan answer, an RFC 7946 FeatureCollection
/// or a QGroundControl mission. Text bodies end with a newline.
pub fn render(p: &Planned, out: &Output) -> Result<Rendered, ApiError> {
    let (content_type, mut body) = match out.format {
        OutputFormat::Geojson => ("application/geo+json", text(&geojson::feature_collection(p, out)?)?),
        OutputFormat::QgcPlan => ("application/json", text(&qgc::plan_file(p, out)?)?),
        OutputFormat::Json => ("application/json", text(&json::response(p, out)?)?),
    };
    body.push('\n');
    Ok(Rendered { content_type, body })
}

fn text(answer: &impl serde::Serialize) -> Result<String, ApiError> {
    serde_json::to_string(answer).map_err(|e| ApiError::Internal(format!("the answer did not serialise: {e}")))
}

/// A cell's angles on its gimbal, degrees, finite (every renderer's).
pub(crate) struct Degrees {
    pub pitch: f64,
    /// The roll/pitch kinds' roll.
    pub roll: Option<f64>,
    /// `yaw_pitch`'s yaw.
    pub yaw: Option<f64>,
}

/// Cell `i`'s angles in degrees, named as its gimbal names them.
pub(crate) fn degrees(p: &Planned, i: usize) -> Result<Degrees, ApiError> {
    let o = p.angles(i);
    let pitch = finite("pitch", o.pitch.to_degrees())?;
    let other = finite("angle", o.roll.to_degrees())?;
    Ok(match p.kind {
        crate::geometry::GimbalKind::YawPitch => Degrees { pitch, roll: None, yaw: Some(other) },
        _ => Degrees { pitch, roll: Some(other), yaw: None },
    })
}

/// `v`, or a 500 naming `what` when the planner produced a non-finite
/// number (an answer never carries one).
pub(crate) fn finite(what: &str, v: f64) -> Result<f64, ApiError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ApiError::Internal(format!("the planner produced a non-finite {what}; please report this input")))
    }
}

/// A terrain plan's ENU point as `[lon, lat, h]`: exactly through a DEM's
/// frame, or a grid's point through the platform's tangent plane (`None`
/// without a geodetic platform).
pub(crate) fn terrain_wgs84(t: &crate::planner::TerrainFacts, out: &Output, q: [f64; 3]) -> Option<[f64; 3]> {
    if let Some(f) = &t.enu_frame {
        let ([lon, lat], h) = f.geodetic_of(q);
        return Some([lon, lat, h]);
    }
    let [lon, lat] = out.plane.as_ref()?.to_wgs84([q[0], q[1]]);
    Some([lon, lat, q[2]])
}

/// A terrain plan's map point (`[lon, lat]` on a DEM, ENU metres on a
/// grid) in WGS84.
pub(crate) fn terrain_map_wgs84(t: &crate::planner::TerrainFacts, out: &Output, m: [f64; 2]) -> Option<[f64; 2]> {
    if t.enu_frame.is_some() {
        return Some(m);
    }
    out.plane.as_ref().map(|plane| plane.to_wgs84(m))
}
