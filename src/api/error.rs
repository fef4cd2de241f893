//! Every error answer: one enum with a variant per problem type, whose slug,
//! title and status are written once ([`ApiError::kind`]), and the RFC 9457
//! body they become ([`Problem`]).

use crate::budget::Cancelled;
use crate::store::StoreError;
use serde::Serialize;
use utoipa::ToSchema;

/// Why a request failed. Handlers return it with `?`; the HTTP layer, the
/// batch and the CLI all turn it into the same [`Problem`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ApiError {
    /// 400: the body is not the JSON it should be.
    #[error("{0}")]
    Malformed(String),
    /// 400: an `If-Match` header that is not a list of entity tags.
    #[error("{0}")]
    BadPrecondition(String),
    /// 401: a profile write without the configured bearer token.
    #[error("profile and terrain writes need Authorization: Bearer <token>")]
    Unauthorized,
    /// 404: an unknown resource or route.
    #[error("{0}")]
    NotFound(String),
    /// 405: the route exists but not for this method.
    #[error("{0}")]
    MethodNotAllowed(String),
    /// 409: a profile name already taken.
    #[error("a profile named {0:?} already exists")]
    DuplicateName(String),
    /// 412: `If-Match` names no current version.
    #[error("{0}")]
    StaleVersion(String),
    /// 413: the body is over the configured limit.
    #[error("{0}")]
    BodyTooLarge(String),
    /// 415: not a JSON body.
    #[error("{0}")]
    UnsupportedMediaType(String),
    /// 422: values that parse but cannot be planned or stored.
    #[error("{}", join(.0))]
    Invalid(Vec<FieldError>),
    /// 422: the plan would need more cells than the configured cap.
    #[error("{}", .0.iter().map(|e| e.message.as_str()).collect::<Vec<_>>().join("; "))]
    TooManyCells(Vec<FieldError>),
    /// 503: too many requests in flight.
    #[error("too many requests in flight; retry shortly")]
    Overloaded,
    /// 503: the profile store cannot be reached.
    #[error("{0}")]
    StoreUnavailable(String),
    /// 503 at `/readyz`: the server received SIGTERM and is about to stop.
    #[error(
        "shutting down: this server received a stop signal; it serves open and new requests for --shutdown-delay-ms (STEPSTARE_SHUTDOWN_DELAY_MS), then drains"
    )]
    ShuttingDown,
    /// 504: planning or the whole request ran out of time.
    #[error("{0}")]
    Timeout(String),
    /// 500: a bug; the message says what to report.
    #[error("{0}")]
    Internal(String),
}

fn join(errors: &[FieldError]) -> String {
    errors.iter().map(|e| format!("{}: {}", e.field, e.message)).collect::<Vec<_>>().join("; ")
}

/// The fixed part of a problem type: its slug (`/problems/{slug}`), title
/// and HTTP status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ProblemKind {
    /// Last segment of the `type` URI.
    pub slug: &'static str,
    /// The `title`, the same for every instance.
    pub title: &'static str,
    /// The HTTP status.
    pub status: u16,
}

const fn kind(slug: &'static str, title: &'static str, status: u16) -> ProblemKind {
    ProblemKind { slug, title, status }
}

impl ApiError {
    /// Slug, title and status of this error's problem type.
    pub fn kind(&self) -> ProblemKind {
        match self {
            ApiError::Malformed(_) => kind("malformed-request", "Malformed request body", 400),
            ApiError::BadPrecondition(_) => kind("bad-precondition", "Bad If-Match", 400),
            ApiError::Unauthorized => kind("unauthorized", "Unauthorized", 401),
            ApiError::NotFound(_) => kind("not-found", "Not found", 404),
            ApiError::MethodNotAllowed(_) => kind("method-not-allowed", "Method not allowed", 405),
            ApiError::DuplicateName(_) => kind("duplicate-name", "Duplicate name", 409),
            ApiError::StaleVersion(_) => kind("stale-version", "Precondition failed", 412),
            ApiError::BodyTooLarge(_) => kind("body-too-large", "Body too large", 413),
            ApiError::UnsupportedMediaType(_) => kind("unsupported-media-type", "Unsupported media type", 415),
            ApiError::Invalid(_) => kind("invalid-input", "Invalid input", 422),
            ApiError::TooManyCells(_) => kind("too-many-cells", "Plan too large", 422),
            ApiError::Overloaded => kind("overloaded", "Service overloaded", 503),
            ApiError::StoreUnavailable(_) => kind("store-unavailable", "Store unavailable", 503),
            ApiError::ShuttingDown => kind("shutting-down", "Shutting down", 503),
            ApiError::Timeout(_) => kind("timeout", "Timed out", 504),
            ApiError::Internal(_) => kind("internal", "Internal error", 500),
        }
    }

    /// One field error as a 422.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        ApiError::Invalid(vec![FieldError::new(field, message)])
    }

    /// The problem body of this error.
    pub fn problem(self) -> Problem {
        let k = self.kind();
        let detail = self.to_string();
        let errors = match self {
            ApiError::Invalid(e) | ApiError::TooManyCells(e) => e,
            ApiError::DuplicateName(n) => vec![FieldError::new("name", format!("a profile named {n:?} already exists"))],
            ApiError::BadPrecondition(_) => vec![FieldError::new("If-Match", "expected a list of entity tags such as \"3\"")],
            _ => vec![],
        };
        Problem { kind: format!("/problems/{}", k.slug), title: k.title.into(), status: k.status, detail, instance: None, errors }
    }
}

impl From<Cancelled> for ApiError {
    fn from(_: Cancelled) -> Self {
        ApiError::Timeout("planning was stopped: its deadline passed or the request was abandoned".into())
    }
}

impl From<StoreError> for ApiError {
    fn from(e: StoreError) -> Self {
        match e {
            StoreError::DuplicateName(n) => ApiError::DuplicateName(n),
            StoreError::NotFound => ApiError::NotFound("no such profile".into()),
            StoreError::VersionMismatch { current } => {
                ApiError::StaleVersion(format!("If-Match names another version; the profile is at ETag \"{current}\""))
            }
            StoreError::Unavailable(m) => ApiError::StoreUnavailable(m),
        }
    }
}

/// One field-level error of a problem.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, ToSchema)]
pub struct FieldError {
    /// JSON path of the offending field, e.g. `roi.vertices_m[3]`.
    pub field: String,
    /// What is wrong with it, for a person.
    pub message: String,
}

impl FieldError {
    /// The error of the field at JSON path `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        FieldError { field: field.into(), message: message.into() }
    }
}

/// An `application/problem+json` body (RFC 9457).
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Problem {
    /// A URI reference naming the kind of problem.
    #[serde(rename = "type")]
    pub kind: String,
    /// Short summary of the kind.
    pub title: String,
    /// HTTP status code.
    pub status: u16,
    /// What went wrong in this instance, for a person.
    pub detail: String,
    /// The request path, where there is one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instance: Option<String>,
    /// Field-level errors when the input is at fault.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<FieldError>,
}

impl From<ApiError> for Problem {
    fn from(e: ApiError) -> Self {
        e.problem()
    }
}

impl Problem {
    /// This problem with `instance` set to the request path.
    pub fn at(mut self, path: impl Into<String>) -> Self {
        self.instance = Some(path.into());
        self
    }

    /// Name a batch item's fields from the batch: `roi.radius_m` of item 3
    /// is `requests[3].roi.radius_m`.
    pub fn in_batch(mut self, i: usize) -> Self {
        for e in &mut self.errors {
            e.field = if e.field == "body" { format!("requests[{i}]") } else { format!("requests[{i}].{}", e.field) };
        }
        self.detail = format!("requests[{i}]: {}", self.detail);
        self
    }

    /// The problem as one line of JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_else(|_| format!("{{\"status\":{}}}", self.status))
    }

    /// The problem as an answer's body: one line of JSON and its newline.
    pub fn to_body(&self) -> String {
        self.to_json() + "\n"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_kind_has_one_slug_title_and_status() {
        let all = [
            ApiError::Malformed(String::new()),
            ApiError::BadPrecondition(String::new()),
            ApiError::Unauthorized,
            ApiError::NotFound(String::new()),
            ApiError::MethodNotAllowed(String::new()),
            ApiError::DuplicateName(String::new()),
            ApiError::StaleVersion(String::new()),
            ApiError::BodyTooLarge(String::new()),
            ApiError::UnsupportedMediaType(String::new()),
            ApiError::Invalid(vec![]),
            ApiError::TooManyCells(vec![]),
            ApiError::Overloaded,
            ApiError::StoreUnavailable(String::new()),
            ApiError::Timeout(String::new()),
            ApiError::Internal(String::new()),
        ];
        let kinds: Vec<ProblemKind> = all.iter().map(ApiError::kind).collect();
        for (i, a) in kinds.iter().enumerate() {
            for b in &kinds[i + 1..] {
                assert_ne!(a.slug, b.slug);
                assert!(a.title != b.title || a.status == b.status, "{a:?} {b:?}");
            }
        }
        let p = ApiError::invalid("roi.radius_m", "must be > 0").problem();
        assert_eq!((p.kind.as_str(), p.status, p.errors.len()), ("/problems/invalid-input", 422, 1));
        assert_eq!(p.detail, "roi.radius_m: must be > 0");
    }
}
