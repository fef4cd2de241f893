//! Interactive API documentation at `/docs`, from the Swagger UI files that
//! ship inside `utoipa-swagger-ui` (nothing is fetched at build or run time).
//!
//! `/docs` answers the page itself (no redirect): a `<base href="/docs/">`
//! makes its relative asset links resolve under `/docs/`.

use axum::extract::Path;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use std::sync::{Arc, OnceLock};
use utoipa_swagger_ui::Config;

fn config() -> Arc<Config<'static>> {
    static CONFIG: OnceLock<Arc<Config<'static>>> = OnceLock::new();
    CONFIG.get_or_init(|| Arc::new(Config::new(["/openapi.json"]))).clone()
}

fn file(path: &str) -> Response {
    match utoipa_swagger_ui::serve(path, config()) {
        Ok(Some(f)) => {
            let mut bytes = f.bytes.into_owned();
            if path == "index.html" && !f.gzpipped {
                let html = String::from_utf8_lossy(&bytes).replacen("<head>", "<head><base href=\"/docs/\">", 1);
                bytes = html.into_bytes();
            }
            let mut r = (StatusCode::OK, bytes).into_response();
            if let Ok(ct) = HeaderValue::from_str(&f.content_type) {
                r.headers_mut().insert(header::CONTENT_TYPE, ct);
            }
            if f.gzpipped {
                r.headers_mut().insert(header::CONTENT_ENCODING, HeaderValue::from_static("gzip"));
            }
            r
        }
        Ok(None) => crate::api::ApiError::NotFound(format!("no documentation file {path:?}")).into_response(),
        Err(e) => crate::api::ApiError::Internal(e.to_string()).into_response(),
    }
}

async fn index() -> Response {
    file("index.html")
}

async fn asset(Path(rest): Path<String>) -> Response {
    file(if rest.is_empty() { "index.html" } else { &rest })
}

/// Routes `/docs`, `/docs/` and `/docs/{file}`.
pub fn router<S: Clone + Send + Sync + 'static>() -> axum::Router<S> {
    axum::Router::new()
        .route("/docs", axum::routing::get(index))
        .route("/docs/", axum::routing::get(index))
        .route("/docs/{*rest}", axum::routing::get(asset))
}
