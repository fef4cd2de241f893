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
pub fn parse_json<T: serde::de::DeserializeOwned + Shape>(text: &str) -> Result<T, ApiError> {
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| ApiError::Malformed(format!("the body is not valid JSON: {e}")))?;
    parse_value(value)
}

/// [`parse_json`] for a body already parsed as JSON (a batch item).
pub fn parse_value<T: serde::de::DeserializeOwned + Shape>(value: serde_json::Value) -> Result<T, ApiError> {
    check_objects(&value, T::OBJECTS)?;
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let field = if path == "." { "body".to_string() } else { path };
        ApiError::invalid(field, inner.to_string())
    })
}
