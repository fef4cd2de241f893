//! The OpenAPI document's fixed parts; paths come from the handlers.

use utoipa::openapi::security::{Http, HttpAuthScheme, SecurityScheme};
use utoipa::{Modify, OpenApi};

#[derive(OpenApi)]
#[openapi(
    info(
        title = "stepstare",
        description = "Coverage path planning for step-stare imaging systems (Adaptive Hyperbolic Grid, Zhao 2024). \
Frames: world ENU metres (x east, y north), heading clockwise from north, positive roll looks right of the heading, \
positive pitch forward; angles in degrees and lengths in metres with the unit in the field name. \
Every error is application/problem+json (RFC 9457) with `errors[].field` naming the offending input.",
        license(name = "MIT OR Apache-2.0")
    ),
    tags(
        (name = "profiles", description = "Registered cameras and gimbals"),
        (name = "terrains", description = "Registered height models (GeoTIFF DEMs)"),
        (name = "plans", description = "Coverage and rotation paths"),
        (name = "operations", description = "Health and readiness")
    ),
    modifiers(&BearerScheme)
)]
struct ApiDoc;

struct BearerScheme;

impl Modify for BearerScheme {
    fn modify(&self, api: &mut utoipa::openapi::OpenApi) {
        let components = api.components.get_or_insert_with(Default::default);
        let mut http = Http::new(HttpAuthScheme::Bearer);
        http.description = Some("Needed for profile writes when the server sets STEPSTARE_API_TOKEN".into());
        components.add_security_scheme("bearer", SecurityScheme::Http(http));
    }
}

/// The document before the routes add their paths.
pub fn base() -> utoipa::openapi::OpenApi {
    let mut api = ApiDoc::openapi();
    api.info.version = env!("CARGO_PKG_VERSION").to_string();
    api
}
