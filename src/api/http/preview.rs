//! The preview page at `/`: one static HTML file (markup, style and script
//! inline) compiled into the binary. It talks to the service through the
//! public API only, from the same origin, so it needs no CORS setting and
//! no token (plans and profile reads are open) and doubles as an example
//! client for UI developers.

use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

const PAGE: &str = include_str!("preview.html");

/// Nothing may be fetched from anywhere but this service.
const POLICY: &str = "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src 'self' data:; connect-src 'self'";

async fn page() -> Response {
    let mut r = PAGE.into_response();
    let h = r.headers_mut();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static("text/html; charset=utf-8"));
    h.insert(header::CONTENT_SECURITY_POLICY, HeaderValue::from_static(POLICY));
    r
}

/// Route `GET /`.
pub fn router<S: Clone + Send + Sync + 'static>() -> axum::Router<S> {
    axum::Router::new().route("/", axum::routing::get(page))
}
