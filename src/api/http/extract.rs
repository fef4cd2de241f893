//! Extractors: the JSON body with our own rejection, the write token,
//! `If-Match` and the `Accept` negotiation of plan answers.

use super::state::AppState;
use crate::api::error::ApiError;
use crate::api::parse::{Shape, parse_json};
use axum::body::Bytes;
use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::http::request::Parts;
use axum::http::{HeaderMap, StatusCode, header};

/// A JSON body whose every failure is a problem: 415 for another media
/// type, 413 over the size limit, 400 for broken JSON, 422 naming the field
/// for JSON of the wrong shape.
pub struct JsonBody<T>(pub T);

impl<S: Send + Sync, T: serde::de::DeserializeOwned + Shape> FromRequest<S> for JsonBody<T> {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let ct = req.headers().get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or("");
        let essence = ct.split(';').next().unwrap_or("").trim().to_ascii_lowercase();
        if !(essence == "application/json" || (essence.starts_with("application/") && essence.ends_with("+json"))) {
            return Err(ApiError::UnsupportedMediaType(format!(
                "send the body as application/json (got {:?})",
                if ct.is_empty() { "no Content-Type" } else { ct }
            )));
        }
        let bytes = Bytes::from_request(req, state).await.map_err(|rej| {
            if rej.status() == StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::BodyTooLarge(
                    "the request body is larger than the configured limit (--body-limit, STEPSTARE_BODY_LIMIT); \
                     many plan requests fit any size as an NDJSON batch"
                        .into(),
                )
            } else {
                ApiError::Malformed(format!("the body could not be read: {rej}"))
            }
        })?;
        let text = std::str::from_utf8(&bytes).map_err(|_| ApiError::Malformed("the body is not UTF-8".into()))?;
        parse_json(text).map(JsonBody)
    }
}

/// Proof that a profile write carries the configured bearer token (or
/// that none is configured).
pub struct WriteToken;

impl FromRequestParts<AppState> for WriteToken {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, Self::Rejection> {
        let Some(token) = state.cfg.api_token.as_deref() else { return Ok(WriteToken) };
        let given =
            parts.headers.get(header::AUTHORIZATION).and_then(|v| v.to_str().ok()).and_then(|v| v.strip_prefix("Bearer ")).unwrap_or("");
        // Constant-time over the token's bytes: the comparison leaks no prefix.
        use subtle::ConstantTimeEq;
        if given.len() == token.len() && bool::from(given.as_bytes().ct_eq(token.as_bytes())) {
            Ok(WriteToken)
        } else {
            Err(ApiError::Unauthorized)
        }
    }
}

/// An `If-Match` precondition (RFC 9110 §13.1.1).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum IfMatch {
    /// No header, or `*`: any current version.
    Any,
    /// A list of entity tags; the write happens only if one of them
    /// strongly matches the current version. Weak tags (`W/"1"`) never do.
    Tags(Vec<EntityTag>),
}

/// One entity tag of an `If-Match` list.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EntityTag {
    /// `W/` was given.
    pub weak: bool,
    /// The opaque tag between the quotes.
    pub tag: String,
}

impl IfMatch {
    /// Parse the header values (all `If-Match` lines joined by commas).
    pub fn parse(headers: &HeaderMap) -> Result<Self, ApiError> {
        let mut joined = Vec::new();
        for v in headers.get_all(header::IF_MATCH) {
            let s = v.to_str().map_err(|_| ApiError::BadPrecondition("If-Match is not visible ASCII".into()))?;
            joined.push(s.to_string());
        }
        if joined.is_empty() {
            return Ok(IfMatch::Any);
        }
        let text = joined.join(",");
        if text.trim() == "*" {
            return Ok(IfMatch::Any);
        }
        let mut tags = Vec::new();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (weak, quoted) = match item.strip_prefix("W/") {
                Some(rest) => (true, rest),
                None => (false, item),
            };
            let tag = quoted
                .strip_prefix('"')
                .and_then(|r| r.strip_suffix('"'))
                .filter(|t| !t.contains('"'))
                .ok_or_else(|| ApiError::BadPrecondition(format!("If-Match {text:?} is not a list of entity tags such as \"3\"")))?;
            tags.push(EntityTag { weak, tag: tag.to_string() });
        }
        if tags.is_empty() {
            return Err(ApiError::BadPrecondition(format!("If-Match {text:?} holds no entity tag")));
        }
        Ok(IfMatch::Tags(tags))
    }

    /// Whether the version `current` passes (strong comparison).
    pub fn matches(&self, current: u64) -> bool {
        match self {
            IfMatch::Any => true,
            IfMatch::Tags(tags) => tags.iter().any(|t| !t.weak && t.tag.parse::<u64>() == Ok(current)),
        }
    }
}

impl<S: Send + Sync> FromRequestParts<S> for IfMatch {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, _: &S) -> Result<Self, Self::Rejection> {
        IfMatch::parse(&parts.headers)
    }
}

/// Whether `Accept` prefers `application/geo+json` to `application/json`
/// (q-values honoured, ties and no `Accept` going to plain JSON).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AcceptGeoJson(pub bool);

/// The q-value `accept` gives `media` (`type/subtype`): the most specific
/// matching range counts (RFC 9110 §12.5.1); 0 when none matches.
pub fn quality(accept: &str, media: &str) -> f64 {
    let (ty, _) = media.split_once('/').unwrap_or((media, ""));
    let mut best: Option<(u8, f64)> = None;
    for range in accept.split(',') {
        let mut parts = range.split(';').map(str::trim);
        let name = parts.next().unwrap_or("").to_ascii_lowercase();
        let q = parts
            .filter_map(|p| p.split_once('='))
            .find(|(k, _)| k.trim().eq_ignore_ascii_case("q"))
            .and_then(|(_, v)| v.trim().parse::<f64>().ok())
            .filter(|q| (0.0..=1.0).contains(q))
            .unwrap_or(1.0);
        let specificity = if name == media {
            3
        } else if name.strip_suffix("/*").is_some_and(|t| t == ty) {
            2
        } else if name == "*/*" {
            1
        } else {
            continue;
        };
        if best.is_none_or(|(s, _)| specificity > s) {
            best = Some((specificity, q));
        }
    }
    best.map_or(0.0, |(_, q)| q)
}

impl<S: Send + Sync> FromRequestParts<S> for AcceptGeoJson {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, _: &S) -> Result<Self, Self::Rejection> {
        let accept: Vec<&str> = parts.headers.get_all(header::ACCEPT).iter().filter_map(|v| v.to_str().ok()).collect();
        if accept.is_empty() {
            return Ok(AcceptGeoJson(false));
        }
        let accept = accept.join(",");
        Ok(AcceptGeoJson(quality(&accept, "application/geo+json") > quality(&accept, "application/json")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn if_match(v: &str) -> Result<IfMatch, ApiError> {
        let mut h = HeaderMap::new();
        h.insert(header::IF_MATCH, v.parse().unwrap());
        IfMatch::parse(&h)
    }

    #[test]
    fn if_match_compares_strongly_and_reads_lists() {
        assert!(if_match("\"1\"").unwrap().matches(1));
        assert!(!if_match("W/\"1\"").unwrap().matches(1));
        assert!(if_match("\"9\", \"1\"").unwrap().matches(1));
        assert!(!if_match("\"9\", W/\"1\"").unwrap().matches(1));
        assert!(!if_match("\"abc\"").unwrap().matches(1));
        assert!(if_match("*").unwrap().matches(7));
        assert!(matches!(if_match("1"), Err(ApiError::BadPrecondition(_))));
        assert!(matches!(if_match("\"1"), Err(ApiError::BadPrecondition(_))));
    }

    #[test]
    fn accept_honours_q_values_and_specificity() {
        let geo = "application/geo+json";
        let json = "application/json";
        assert_eq!(quality("application/geo+json;q=0, application/json", geo), 0.0);
        assert_eq!(quality("application/geo+json;q=0, application/json", json), 1.0);
        assert_eq!(quality("application/geo+json", json), 0.0);
        assert_eq!(quality("*/*;q=0.5, application/geo+json", geo), 1.0);
        assert_eq!(quality("application/*;q=0.3, */*", json), 0.3);
        assert_eq!(quality("text/html", geo), 0.0);
    }
}
