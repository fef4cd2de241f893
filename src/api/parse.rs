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
    // Kept for a closer look at a type error inside a tagged enum; a clone
    // only on the way to a 422.
    let original = value.clone();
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
        // Likewise a value of the wrong type deep inside it (a null vertex
        // coordinate: what a browser's JSON.stringify makes of NaN) is
        // reported at the enum; name the value's own place when exactly
        // one value there has that type.
        if let Some(kind) = message.strip_prefix("invalid type: ").and_then(|r| r.split([',', ' ']).next())
            && let Some(inner) = pointer(&original, &field)
            && let Ok([only]) = <[String; 1]>::try_from(of_kind(inner, kind, &field))
        {
            field = only;
        }
        ApiError::invalid(field, message)
    })
}

/// The value at dotted `field` (`roi`, `profile.gimbal`) of `v`.
fn pointer<'a>(v: &'a serde_json::Value, field: &str) -> Option<&'a serde_json::Value> {
    field.split('.').try_fold(v, |cur, key| cur.as_object()?.get(key))
}

/// The places below `at` (named from `name`, as errors name fields) whose
/// values are of serde's `kind` (`null`, `string`, `boolean`, `map`,
/// `sequence`), the enum's `type` tag excepted.
fn of_kind(at: &serde_json::Value, kind: &str, name: &str) -> Vec<String> {
    use serde_json::Value;
    let mut found = Vec::new();
    let mut stack = vec![(at, name.to_string(), true)];
    while let Some((v, place, top)) = stack.pop() {
        let matches = match v {
            Value::Null => kind == "null",
            Value::String(_) => kind == "string",
            Value::Bool(_) => kind == "boolean",
            Value::Object(_) => kind == "map",
            Value::Array(_) => kind == "sequence",
            Value::Number(_) => false,
        };
        if matches && !top {
            found.push(place.clone());
        }
        match v {
            Value::Object(m) => {
                stack.extend(m.iter().filter(|(k, _)| !(top && k.as_str() == "type")).map(|(k, x)| (x, format!("{place}.{k}"), false)))
            }
            Value::Array(a) => stack.extend(a.iter().enumerate().map(|(i, x)| (x, format!("{place}[{i}]"), false))),
            _ => {}
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wrongly typed value inside the tagged `roi` is named where it is,
    /// when it is the only one of its type there; otherwise at `roi`.
    #[test]
    fn a_wrong_type_inside_the_roi_is_named_where_it_is() {
        let field = |roi: &str| {
            let text = body(PROFILE, PLATFORM, roi, "");
            match parse_plan_request(&text) {
                Err(ApiError::Invalid(errors)) => errors[0].field.clone(),
                other => panic!("{other:?}"),
            }
        };
        let hole = r#"{"type": "polygon", "vertices_m": [[0, 0], [1000, 0], [0, 1000]], "holes_m": [[[100, 100], [null, 0], [200, 300]]]}"#;
        assert_eq!(field(hole), "roi.holes_m[0][1][0]");
        assert_eq!(field(r#"{"type": "circle", "center_m": [0, 0], "radius_m": "900"}"#), "roi.radius_m");
        assert_eq!(field(r#"{"type": "circle", "center_m": [null, 0], "radius_m": null}"#), "roi");
    }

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
