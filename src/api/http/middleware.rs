//! Problem bodies for what the framework and the middleware answer on
//! their own (unknown routes, 405, timeouts, overload, panics), and the one
//! `IntoResponse` of errors.

use crate::api::error::{ApiError, Problem};
use axum::body::Body;
use axum::extract::Request;
use axum::http::{HeaderValue, Method, StatusCode, header};
use axum::response::{IntoResponse, Response};

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        let status = StatusCode::from_u16(self.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let mut r = (status, self.to_body()).into_response();
        r.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static("application/problem+json"));
        if status == StatusCode::UNAUTHORIZED {
            r.headers_mut().insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        r
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        self.problem().into_response()
    }
}

/// The fallback: no route for this path.
pub async fn not_found(method: Method, uri: axum::http::Uri) -> Problem {
    ApiError::NotFound(format!("no route for {method} {}", uri.path())).problem().at(uri.path())
}

/// Give bodiless error answers from the framework and middleware (405 with
/// its `Allow`, timeouts) a problem body, keeping their headers.
pub async fn problem_bodies(req: Request, next: axum::middleware::Next) -> Response {
    let path = req.uri().path().to_string();
    let resp = next.run(req).await;
    let status = resp.status();
    if status.as_u16() < 400 || resp.headers().contains_key(header::CONTENT_TYPE) {
        return resp;
    }
    let (mut parts, _) = resp.into_parts();
    let error = match status {
        StatusCode::METHOD_NOT_ALLOWED => {
            ApiError::MethodNotAllowed(match parts.headers.get(header::ALLOW).and_then(|v| v.to_str().ok()).filter(|a| !a.is_empty()) {
                Some(allow) => format!("{path} does not support this method; allowed: {allow}"),
                None => format!("{path} does not support this method; the Allow header lists the ones it does"),
            })
        }
        StatusCode::GATEWAY_TIMEOUT | StatusCode::REQUEST_TIMEOUT => ApiError::Timeout("the request was not answered in time".into()),
        StatusCode::NOT_FOUND => ApiError::NotFound(format!("nothing at {path}")),
        StatusCode::PAYLOAD_TOO_LARGE => ApiError::BodyTooLarge("the request body is larger than the configured limit".into()),
        StatusCode::SERVICE_UNAVAILABLE => ApiError::Overloaded,
        other if other.is_client_error() => ApiError::Malformed(other.canonical_reason().unwrap_or("bad request").to_string()),
        other => ApiError::Internal(other.canonical_reason().unwrap_or("error").to_string()),
    };
    let p = error.problem().at(path);
    parts.status = StatusCode::from_u16(p.status).unwrap_or(status);
    parts.headers.insert(header::CONTENT_TYPE, HeaderValue::from_static("application/problem+json"));
    parts.headers.remove(header::CONTENT_LENGTH);
    Response::from_parts(parts, Body::from(p.to_body()))
}

/// What a panicking handler answers (the server keeps serving).
pub fn panic_problem(_: Box<dyn std::any::Any + Send + 'static>) -> Response {
    tracing::error!("a handler panicked");
    ApiError::Internal("the server hit an internal error while answering; it keeps serving".into()).into_response()
}

/// Errors of the load-shedding and timeout layers.
pub async fn overloaded(err: tower::BoxError) -> ApiError {
    if err.is::<tower::load_shed::error::Overloaded>() {
        ApiError::Overloaded
    } else if err.is::<tower::timeout::error::Elapsed>() {
        ApiError::Timeout("the request was not answered in time".into())
    } else {
        ApiError::Internal(format!("middleware failed: {err}"))
    }
}
