//! Request bodies from JSON text: broken JSON is a 400, JSON of the wrong
//! shape a 422 naming the field (serde_path_to_error).

use super::dto::{PlanRequest, Profile};
use super::error::ApiError;

/// Parse a plan request. Broken JSON is a 400 problem; well-formed JSON of
/// the wrong shape (missing field, wrong type, unknown field, an array
/// where an object belongs) a 422 naming the field.
pub fn parse_plan_request(text: &str) -> Result<PlanRequest, ApiError> {
    parse_json(text)
}

/// Request bodies that know which of their fields must be JSON objects.
///
/// serde's derived structs also accept a JSON array, read positionally
/// (`"camera": [50, 12, 640, 480]`); a client that sends one has made a
/// mistake, so such bodies are refused before they are read.
pub trait Shape {
    /// Dotted paths that must hold objects when present (`""` is the body).
    const OBJECTS: &'static [&'static str];
}

impl Shape for PlanRequest {
    const OBJECTS: &'static [&'static str] = &["", "profile", "profile.camera", "profile.gimbal", "platform", "roi"];
}

impl Shape for Profile {
    const OBJECTS: &'static [&'static str] = &["", "camera", "gimbal"];
}

fn check_objects(v: &serde_json::Value, paths: &[&str]) -> Result<(), ApiError> {
    for path in paths {
        let mut cur = Some(v);
        for key in path.split('.').filter(|k| !k.is_empty()) {
            cur = cur.and_then(|c| c.as_object()).and_then(|o| o.get(key));
        }
        match cur {
            None | Some(serde_json::Value::Object(_)) => {}
            Some(serde_json::Value::Null) if !path.is_empty() => {}
            Some(other) => {
                let kind = match other {
                    serde_json::Value::Array(_) => "an array",
                    serde_json::Value::String(_) => "a string",
                    serde_json::Value::Number(_) => "a number",
                    serde_json::Value::Bool(_) => "a boolean",
                    _ => "null",
                };
                let field = if path.is_empty() { "body" } else { path };
                return Err(ApiError::invalid(field, format!("must be a JSON object, got {kind}")));
            }
        }
    }
    Ok(())
}

/// Parse any request body with the error mapping of [`parse_plan_request`].
///
/// A plainly shaped body (it opens with `{`, has no backslash, and every
/// key that must hold an object is followed by `{`) is read straight into
/// `T`, without the intermediate `serde_json::Value`: in-process, a plan
/// body with an inline profile then parses in 6.9 µs instead of 12.9. Any
/// body the check might refuse, and any body that does not read, goes the
/// checked way, so the answer and the error are the same either way.
pub fn parse_json<T: serde::de::DeserializeOwned + Shape>(text: &str) -> Result<T, ApiError> {
    if plainly_shaped(text, T::OBJECTS)
        && let Ok(v) = serde_json::from_str(text)
    {
        return Ok(v);
    }
    parse_checked(text)
}

/// [`parse_json`] by way of a `serde_json::Value`: the array check, then a
/// read that names the field at fault.
fn parse_checked<T: serde::de::DeserializeOwned + Shape>(text: &str) -> Result<T, ApiError> {
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| ApiError::Malformed(format!("the body is not valid JSON: {e}")))?;
    parse_value(value)
}

/// Whether `text` is sure to pass [`check_objects`] if it is JSON: it opens
/// with `{`, has no escapes (a key spelt `"\u0072oi"` is `roi`), and every
/// key named by the last segment of a path in `objects` is followed by
/// `{`. A false answer only costs the checked parse.
fn plainly_shaped(text: &str, objects: &[&str]) -> bool {
    let b = text.as_bytes();
    let skip_space = |mut i: usize| {
        while i < b.len() && matches!(b[i], b' ' | b'\t' | b'\n' | b'\r') {
            i += 1;
        }
        i
    };
    if b.get(skip_space(0)) != Some(&b'{') {
        return false;
    }
    let is_object_key =
        |s: &[u8]| !s.is_empty() && objects.iter().any(|p| p.as_bytes().strip_suffix(s).is_some_and(|r| r.is_empty() || r.ends_with(b".")));
    // One pass over the strings; without escapes each ends at the next quote.
    let mut i = 0;
    while i < b.len() {
        if b[i] != b'"' {
            i += 1;
            continue;
        }
        let start = i + 1;
        let mut end = start;
        while end < b.len() && b[end] != b'"' {
            if b[end] == b'\\' {
                return false;
            }
            end += 1;
        }
        let after = skip_space(end + 1);
        if b.get(after) == Some(&b':') && is_object_key(&b[start..end]) && b.get(skip_space(after + 1)) != Some(&b'{') {
            return false;
        }
        i = end + 1;
    }
    true
}

/// [`parse_json`] for a body already parsed as JSON (a batch item).
pub fn parse_value<T: serde::de::DeserializeOwned + Shape>(value: serde_json::Value) -> Result<T, ApiError> {
    check_objects(&value, T::OBJECTS)?;
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let message = e.into_inner().to_string();
        let mut field = if path == "." { "body".to_string() } else { path };
        // Inside an internally tagged enum (`roi`) serde reports an unknown
        // field at the enum, elsewhere at the field: name the field always.
        if let Some(name) = message.strip_prefix("unknown field `").and_then(|r| r.split('`').next())
            && field.rsplit('.').next() != Some(name)
        {
            field = if field == "body" { name.to_string() } else { format!("{field}.{name}") };
        }
        ApiError::invalid(field, message)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const PROFILE: &str =
        r#"{"camera": {"focal_length_mm": 50.0, "pixel_size_um": 12.0, "pixels_x": 640, "pixels_y": 480}, "resolution_threshold_m": 2.0}"#;
    const PLATFORM: &str = r#"{"altitude_m": 5000.0, "heading_deg": 20.0, "position_m": [0.0, 0.0]}"#;
    const CIRCLE: &str = r#"{"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0}"#;

    fn body(profile: &str, platform: &str, roi: &str, tail: &str) -> String {
        format!(r#"{{"profile": {profile}, "platform": {platform}, "roi": {roi}{tail}}}"#)
    }

    /// The direct read answers as the checked one does, value or error, and
    /// is taken where it should be.
    #[test]
    fn the_direct_read_agrees_with_the_checked_one() {
        let holes = r#"{"type": "polygon", "vertices_m": [[0, 0], [3000, 0], [3000, 2000], [0, 2000]], "holes_m": [[[1000, 500], [2000, 500], [1500, 1500]]]}"#;
        let with_gimbal = r#"{"name": "roi", "camera": {"focal_length_mm": 50.0, "pixel_size_um": 12.0, "pixels_x": 640, "pixels_y": 480}, "gimbal": {"pitch_limits_deg": [-80.0, 80.0]}, "resolution_threshold_m": 2.0}"#;
        let plain = [
            body(PROFILE, PLATFORM, CIRCLE, ""),
            body(PROFILE, PLATFORM, holes, r#", "method": "ahg", "path": "tour""#),
            body(with_gimbal, PLATFORM, CIRCLE, r#", "include_footprints": true"#),
            format!("  \n{{ \"roi\" :\t{CIRCLE}, \"platform\":{PLATFORM}, \"profile_id\": \"roi\"}}"),
        ];
        let camera_array =
            PROFILE.replace(r#"{"focal_length_mm": 50.0, "pixel_size_um": 12.0, "pixels_x": 640, "pixels_y": 480}"#, "[50, 12, 640, 480]");
        let checked_only = [
            body(&camera_array, PLATFORM, CIRCLE, ""),
            body(PROFILE, "[5000.0, 20.0]", CIRCLE, ""),
            body(PROFILE, PLATFORM, r#"["circle", [0, 0], 900]"#, ""),
            body("[]", PLATFORM, CIRCLE, ""),
            body(PROFILE, PLATFORM, CIRCLE, "").replace(r#""roi""#, r#""\u0072oi""#).replace(CIRCLE, r#"["circle", [0, 0], 900]"#),
            body(&PROFILE.replace(r#", "resolution"#, r#", "gimbal": null, "resolution"#), PLATFORM, CIRCLE, ""),
            body(PROFILE, PLATFORM, CIRCLE, r#", "method": "a\"hg""#),
            format!("[{}]", body(PROFILE, PLATFORM, CIRCLE, "")),
        ];
        // Plainly shaped, but the direct read fails: a duplicate key (which
        // the checked read takes, the last one counting), broken JSON, an
        // unknown field.
        let duplicate = body(PROFILE, PLATFORM, CIRCLE, r#", "method": "ahg", "method": "flood_fill""#);
        let broken = [
            duplicate.clone(),
            body(PROFILE, PLATFORM, CIRCLE, ",").replace(",}", ", }"),
            body(PROFILE, PLATFORM, CIRCLE, r#", "colour": 1"#),
            "{".into(),
        ];
        for (i, text) in plain.iter().enumerate() {
            assert!(plainly_shaped(text, PlanRequest::OBJECTS), "plain {i}");
            let direct = parse_json::<PlanRequest>(text);
            assert!(direct.is_ok(), "plain {i}: {direct:?}");
            assert_eq!(direct, parse_checked::<PlanRequest>(text), "plain {i}");
        }
        for (i, text) in checked_only.iter().enumerate() {
            assert!(!plainly_shaped(text, PlanRequest::OBJECTS), "checked {i}");
        }
        for (i, text) in checked_only.iter().chain(&broken).enumerate() {
            assert_eq!(parse_json::<PlanRequest>(text), parse_checked::<PlanRequest>(text), "checked or broken {i}");
        }
        // The positional forms stay refused, naming the field.
        for (text, field) in [(&checked_only[0], "profile.camera"), (&checked_only[1], "platform"), (&checked_only[4], "roi")] {
            match parse_json::<PlanRequest>(text) {
                Err(ApiError::Invalid(errs)) => assert_eq!(errs[0].field, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        // Duplicate keys: the last one counts, as before.
        assert_eq!(parse_json::<PlanRequest>(&duplicate).unwrap().method, crate::coverage::Method::FloodFill);
        // Profile bodies alike.
        for text in [PROFILE.to_string(), camera_array, with_gimbal.to_string()] {
            assert_eq!(parse_json::<Profile>(&text), parse_checked::<Profile>(&text));
        }
    }

    /// The load test's region bodies (concave, holes, several parts) read the same both ways.
    #[test]
    fn region_bodies_read_the_same_both_ways() {
        use crate::dataset::regions::{Family, with_ahg_cells};
        for (roi, _) in with_ahg_cells(20261215, &[Family::Lucomb, Family::Holes, Family::Star], 20, 6..=30) {
            let roi = serde_json::to_string(&crate::api::dto::RoiDto::from_domain(&roi)).unwrap();
            let text = body(PROFILE, PLATFORM, &roi, r#", "path": "tour""#);
            assert!(plainly_shaped(&text, PlanRequest::OBJECTS));
            let direct = parse_json::<PlanRequest>(&text);
            assert!(direct.is_ok());
            assert_eq!(direct, parse_checked::<PlanRequest>(&text));
        }
    }
}
