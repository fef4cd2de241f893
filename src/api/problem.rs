//! RFC 9457 problem details, the body of every error answer.

use crate::coverage::PlanError;
use crate::geometry::FieldError;
use serde::Serialize;
use utoipa::ToSchema;

/// One field-level error of a problem.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, ToSchema)]
pub struct FieldErrorDto {
    /// JSON path of the offending field, e.g. `roi.vertices_m[3]`.
    pub field: String,
    /// What is wrong with it.
    pub message: String,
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
    #[schema(value_type = Vec<FieldErrorDto>)]
    pub errors: Vec<FieldError>,
}

impl Problem {
    /// A problem of the given kind and status.
    pub fn new(kind: &str, title: &str, status: u16, detail: impl Into<String>) -> Self {
        Problem { kind: format!("/problems/{kind}"), title: title.into(), status, detail: detail.into(), instance: None, errors: vec![] }
    }

    /// 422: values that parse but cannot be planned.
    pub fn invalid(errors: Vec<FieldError>) -> Self {
        let detail = errors.iter().map(|e| format!("{}: {}", e.field, e.message)).collect::<Vec<_>>().join("; ");
        Problem { errors, ..Problem::new("invalid-input", "Invalid input", 422, detail) }
    }

    /// 400: the body is not the JSON it should be.
    pub fn malformed(detail: impl Into<String>) -> Self {
        Problem::new("malformed-request", "Malformed request body", 400, detail)
    }

    /// 404: an unknown resource.
    pub fn not_found(detail: impl Into<String>) -> Self {
        Problem::new("not-found", "Not found", 404, detail)
    }

    /// Map a planner error (its fields already named as the caller wants).
    pub fn from_plan_error(errors: Vec<FieldError>, e: &PlanError) -> Self {
        match e {
            PlanError::Invalid(_) => Problem::invalid(errors),
            PlanError::TooManyCells { .. } => {
                let detail = errors.iter().map(|e| e.message.clone()).collect::<Vec<_>>().join("; ");
                Problem { errors, ..Problem::new("too-many-cells", "Plan too large", 422, detail) }
            }
        }
    }
}
