//! The one table from the library's typed fields ([`Field`]) to the
//! API's names and units, and the sentences of its refusals
//! ([`Reason`]). A request's own spelling decides some names: an inline
//! profile's fields sit under `profile.`, a stored profile's at the top of
//! its body; a GeoJSON ROI's rings are its `coordinates`.

use super::error::{ApiError, FieldError};
use crate::coverage::{Cap, Oversize, PlanError};
use crate::field::{CameraField, Field, GimbalField, Invalid, PlatformField, Reason, Ring, RoiField};

/// How the body being answered spells what its fields are named by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Names {
    /// The profile's fields sit under `profile.` (a plan request's inline
    /// or stored profile), or at the top (a profile body).
    pub profile_body: bool,
    /// How the ROI was given.
    pub roi: RoiForm,
}

/// How a request gave its ROI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RoiForm {
    /// A circle by `center_m`, a polygon or a multipolygon in metres.
    #[default]
    Metric,
    /// A circle by `center_wgs84`.
    CenterWgs84,
    /// A GeoJSON geometry, or a `Feature` holding one.
    GeoJson {
        /// Whether it is a `MultiPolygon`.
        multi: bool,
        /// Whether it is a `Feature` (its geometry one level down).
        feature: bool,
    },
}

/// A field's wire unit: what one SI unit is in it, and its symbol.
struct Unit {
    per_si: f64,
    symbol: &'static str,
}

const METRES: Unit = Unit { per_si: 1.0, symbol: "m" };
const DEGREES: Unit = Unit { per_si: 180.0 / std::f64::consts::PI, symbol: "degrees" };

/// The wire name's tail and unit of each field (the one table).
fn entry(f: &Field) -> (&'static str, Unit) {
    use CameraField as C;
    use GimbalField as G;
    use PlatformField as P;
    let plain = |name| (name, Unit { per_si: 1.0, symbol: "" });
    match f {
        Field::ProfileName => plain("name"),
        Field::Seed => plain("seed"),
        Field::PathCost => plain("path_cost"),
        Field::Path => plain("path"),
        Field::Method => plain("method"),
        Field::Camera(None) => plain("camera"),
        Field::Camera(Some(C::FocalLength)) => ("camera.focal_length_mm", Unit { per_si: 1e3, symbol: "mm" }),
        Field::Camera(Some(C::PixelSize)) => ("camera.pixel_size_um", Unit { per_si: 1e6, symbol: "µm" }),
        Field::Camera(Some(C::PixelsX)) => plain("camera.pixels_x"),
        Field::Camera(Some(C::PixelsY)) => plain("camera.pixels_y"),
        Field::Camera(Some(C::Exposure)) => plain("camera.exposure_s"),
        Field::Gimbal(G::Kind) => plain("gimbal.kind"),
        Field::Gimbal(G::YawLimits) => ("gimbal.yaw_limits_deg", DEGREES),
        Field::Gimbal(G::PitchLimits) => ("gimbal.pitch_limits_deg", DEGREES),
        Field::Gimbal(G::RollLimits) => ("gimbal.roll_limits_deg", DEGREES),
        Field::Gimbal(G::MaxRate) => ("gimbal.max_rate_deg_s", DEGREES),
        Field::Gimbal(G::MaxAccel) => ("gimbal.max_accel_deg_s2", DEGREES),
        Field::Gimbal(G::Settle) => plain("gimbal.settle_s"),
        Field::ResolutionThreshold => ("resolution_threshold_m", METRES),
        Field::Platform(P::Altitude) => ("platform.altitude_m", METRES),
        Field::Platform(P::Heading) => ("platform.heading_deg", DEGREES),
        Field::Platform(P::Position) => ("platform.position_m", METRES),
        Field::Platform(P::Velocity) => plain("platform.velocity_m_s"),
        Field::Platform(P::AltitudeAmsl) => ("platform.altitude_amsl_m", METRES),
        Field::Terrain => plain("terrain"),
        // The ROI's names depend on how the request gave it (`Names::roi`).
        Field::Roi(_) => ("roi", METRES),
    }
}

/// The JSON path of a GeoJSON ROI's geometry: a `Feature`'s sits one
/// level down.
pub(crate) fn geometry_path(feature: bool) -> &'static str {
    if feature { "roi.geometry.geometry" } else { "roi.geometry" }
}

/// A number as refusals write it: exponent notation from a million up.
fn number(v: f64) -> String {
    if v.abs() >= 1e6 { format!("{v:e}") } else { format!("{v}") }
}

impl Names {
    /// The names of a plan request with this ROI form.
    pub fn request(roi: RoiForm) -> Self {
        Names { profile_body: false, roi }
    }

    /// The names of a profile body.
    pub fn profile() -> Self {
        Names { profile_body: true, roi: RoiForm::Metric }
    }

    /// The JSON path of `f` in the body being answered.
    pub fn wire(&self, f: &Field) -> String {
        let profile = matches!(f, Field::ProfileName | Field::Camera(_) | Field::Gimbal(_) | Field::ResolutionThreshold);
        let prefix = if profile && !self.profile_body { "profile." } else { "" };
        match f {
            Field::Roi(r) => self.roi(r),
            _ => format!("{prefix}{}", entry(f).0),
        }
    }

    fn roi(&self, r: &RoiField) -> String {
        match (r, self.roi) {
            (RoiField::Whole, _) => "roi".into(),
            (RoiField::Center, RoiForm::CenterWgs84) => "roi.center_wgs84".into(),
            (RoiField::Center, _) => "roi.center_m".into(),
            (RoiField::Radius, _) => "roi.radius_m".into(),
            (RoiField::Parts, RoiForm::GeoJson { feature, .. }) => format!("{}.coordinates", geometry_path(feature)),
            (RoiField::Parts, _) => "roi.polygons".into(),
            (RoiField::Ring(ring), _) => self.ring(ring),
            (RoiField::Vertex(ring, i), _) => format!("{}[{i}]", self.ring(ring)),
        }
    }

    fn ring(&self, r: &Ring) -> String {
        match self.roi {
            // GeoJSON: a polygon is its rings, the outer one first.
            RoiForm::GeoJson { feature, .. } => {
                let part = r.part.map_or(String::new(), |p| format!("[{p}]"));
                format!("{}.coordinates{part}[{}]", geometry_path(feature), r.hole.map_or(0, |k| k + 1))
            }
            _ => {
                let part = r.part.map_or("roi.".to_string(), |p| format!("roi.polygons[{p}]."));
                match r.hole {
                    None => format!("{part}vertices_m"),
                    Some(k) => format!("{part}holes_m[{k}]"),
                }
            }
        }
    }

    /// The sentence of `reason`, a refusal of `f`.
    pub fn message(&self, f: &Field, reason: &Reason) -> String {
        let unit = entry(f).1;
        let deg = |r: f64| r.to_degrees();
        match reason {
            Reason::Says(s) => s.clone(),
            Reason::NotFinite => "must be a finite number".into(),
            Reason::NotPositive(v) => format!("must be > 0, got {}", number(v * unit.per_si)),
            Reason::AtMost(l) => format!("must be at most {} {}", number(l * unit.per_si), unit.symbol),
            Reason::AtMostGot { limit, got } => {
                format!("must be at most {} {}, got {:e}", number(limit * unit.per_si), unit.symbol, got * unit.per_si)
            }
            Reason::LimitsWithin([lo, hi]) => {
                format!("limits must lie within [{}, {}] {}", number(lo * unit.per_si), number(hi * unit.per_si), unit.symbol)
            }
            Reason::Mentions(m) => format!("{}{}{}", m.before, self.wire(&m.other), m.after),
            Reason::BeyondReach { axis, need, limits } => {
                let a = axis.name();
                format!(
                    "seeing the ROI needs {a} from {:.3} to {:.3} degrees, beyond the gimbal's {a} limits [{:.3}, {:.3}]",
                    deg(need[0]),
                    deg(need[1]),
                    deg(limits[0]),
                    deg(limits[1])
                )
            }
            Reason::BadCell { orientation: o, why } => {
                format!("covering the ROI needs the orientation pitch {:.3}°, roll {:.3}°, {why}", deg(o.pitch), deg(o.roll))
            }
            Reason::LeavesReach(o) => format!(
                "during the scan the ROI leaves the gimbal's reach (a stare needs pitch {:.3}°, roll {:.3}°)",
                deg(o.pitch),
                deg(o.roll)
            ),
            Reason::NoMovingPlan { shrink, last } => {
                format!("no complete plan for this motion down to a sensor shrink of {shrink}: {}", self.message(f, last))
            }
        }
    }

    /// One refusal as the API answers it.
    pub fn error(&self, e: &Invalid) -> FieldError {
        FieldError { field: self.wire(&e.field), message: self.message(&e.field, &e.reason) }
    }

    /// Refusals as a 422.
    pub fn invalid(&self, errs: &[Invalid]) -> ApiError {
        ApiError::Invalid(errs.iter().map(|e| self.error(e)).collect())
    }

    /// The problem of a plan that failed.
    pub fn plan_error(&self, e: PlanError) -> ApiError {
        match e {
            PlanError::Invalid(errs) => self.invalid(&errs),
            PlanError::TooManyCells { limit } => ApiError::TooManyCells(vec![FieldError {
                field: self.wire(&Field::ROI),
                message: format!("covering this ROI needs more than {limit} cells (the configured cap)"),
            }]),
            PlanError::Oversized(Oversize { needed, limit, cap: Cap::MaxCells }) => ApiError::TooManyCells(vec![FieldError {
                field: self.wire(&Field::ROI),
                message: format!(
                    "covering this ROI needs {needed} cells, over the cap of {limit}: raise it with --max-cells \
                     (STEPSTARE_MAX_CELLS), or split the ROI"
                ),
            }]),
            PlanError::Oversized(Oversize { needed, limit, cap: Cap::Method(method) }) => ApiError::TooManyCells(vec![FieldError {
                field: self.wire(&Field::Method),
                message: format!(
                    "{} replans after every stare and is served up to {limit} cells (--sidewinder-max-cells, \
                     STEPSTARE_SIDEWINDER_MAX_CELLS, with --request-timeout-ms to match); covering this ROI needs {needed}: \
                     plan it with ahg or fewest_cells, or split the ROI",
                    method.name()
                ),
            }]),
            PlanError::Cancelled(c) => c.into(),
            PlanError::Bug(what) => ApiError::Internal(what.into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every field has one wire name, and the names a profile body and a
    /// plan request give it differ only by the `profile.` prefix.
    #[test]
    fn every_field_has_its_own_name() {
        let ring = |part, hole| Ring { part, hole };
        let fields = [
            Field::ProfileName,
            Field::Seed,
            Field::PathCost,
            Field::Path,
            Field::Camera(None),
            Field::Camera(Some(CameraField::FocalLength)),
            Field::Camera(Some(CameraField::PixelSize)),
            Field::Camera(Some(CameraField::PixelsX)),
            Field::Camera(Some(CameraField::PixelsY)),
            Field::Camera(Some(CameraField::Exposure)),
            Field::Gimbal(GimbalField::PitchLimits),
            Field::Gimbal(GimbalField::RollLimits),
            Field::Gimbal(GimbalField::MaxRate),
            Field::Gimbal(GimbalField::MaxAccel),
            Field::Gimbal(GimbalField::Settle),
            Field::ResolutionThreshold,
            Field::Platform(PlatformField::Altitude),
            Field::Platform(PlatformField::Heading),
            Field::Platform(PlatformField::Position),
            Field::Platform(PlatformField::Velocity),
            Field::Platform(PlatformField::AltitudeAmsl),
            Field::Terrain,
            Field::ROI,
            Field::Roi(RoiField::Center),
            Field::Roi(RoiField::Radius),
            Field::Roi(RoiField::Parts),
            Field::Roi(RoiField::Ring(ring(None, None))),
            Field::Roi(RoiField::Ring(ring(None, Some(1)))),
            Field::Roi(RoiField::Vertex(ring(Some(2), Some(0)), 3)),
            Field::Method,
            Field::Gimbal(GimbalField::Kind),
            Field::Gimbal(GimbalField::YawLimits),
        ];
        let names: Vec<String> = fields.iter().map(|f| Names::default().wire(f)).collect();
        let mut unique = names.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), names.len(), "{names:?}");
        for f in &fields {
            let (req, body) = (Names::default().wire(f), Names::profile().wire(f));
            assert!(req == body || req == format!("profile.{body}"), "{req} {body}");
        }
        assert_eq!(names[5], "profile.camera.focal_length_mm");
        assert_eq!(names[28], "roi.polygons[2].holes_m[0][3]");
        let geo = Names::request(RoiForm::GeoJson { multi: true, feature: false });
        assert_eq!(geo.wire(&fields[28]), "roi.geometry.coordinates[2][1][3]");
        assert_eq!(Names::request(RoiForm::GeoJson { multi: false, feature: false }).wire(&fields[27]), "roi.geometry.coordinates[2]");
        let feature = Names::request(RoiForm::GeoJson { multi: false, feature: true });
        assert_eq!(feature.wire(&fields[27]), "roi.geometry.geometry.coordinates[2]");
    }

    /// Quantities are written in the field's wire unit.
    #[test]
    fn quantities_are_in_the_wire_unit() {
        let n = Names::default();
        let focal = Field::Camera(Some(CameraField::FocalLength));
        assert_eq!(n.message(&focal, &Reason::AtMost(1.0)), "must be at most 1000 mm");
        assert_eq!(n.message(&focal, &Reason::NotPositive(-0.05)), "must be > 0, got -50");
        let pixel = Field::Camera(Some(CameraField::PixelSize));
        assert_eq!(n.message(&pixel, &Reason::AtMost(1e-2)), "must be at most 10000 µm");
        let q = std::f64::consts::FRAC_PI_2;
        assert_eq!(
            n.message(&Field::Gimbal(GimbalField::RollLimits), &Reason::LimitsWithin([-q, q])),
            "limits must lie within [-90, 90] degrees"
        );
        let alt = Field::Platform(PlatformField::Altitude);
        assert_eq!(n.message(&alt, &Reason::AtMost(1e9)), "must be at most 1e9 m");
        let radius = Field::Roi(RoiField::Radius);
        assert_eq!(n.message(&radius, &Reason::AtMostGot { limit: 1e9, got: 2e9 }), "must be at most 1e9 m, got 2e9");
    }
}
