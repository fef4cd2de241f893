//! `/v1/terrains`: registered height models (GeoTIFF DEMs), stored with
//! the profiles so that replicas share them; plans name them as
//! `{"terrain": {"type": "dem", "terrain_id": …}}` (`grids.rs` keeps their
//! decoded grids).

use super::extract::WriteToken;
use super::state::AppState;
use crate::api::error::{ApiError, Problem};
use crate::store::TerrainRecord;
use crate::terrain::{Dem, DemLimits, GeoTiffError};
use axum::body::Body;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use http_body_util::BodyExt;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

/// The media type of a terrain's body.
const TIFF: &str = "image/tiff";

/// The terrain routes.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(create_terrain, list_terrains)).routes(routes!(get_terrain, delete_terrain))
}

/// What the service knows of a terrain before planning on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct TerrainInfo {
    /// `[west, south, east, north]` of the height samples, WGS84 degrees:
    /// where the surface is defined (for a PixelIsArea file, half a pixel
    /// inside its outer edges).
    pub bounds_wgs84: [f64; 4],
    /// `[width, height]` in samples.
    pub size: [usize; 2],
    /// Sample spacing `[dlon, dlat]`, degrees.
    pub resolution_deg: [f64; 2],
    /// `[lowest, highest]` height with data, metres on the file's datum;
    /// absent when no sample has data.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_range_m: Option<[f64; 2]>,
    /// The file's no-data value, if it names one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nodata: Option<f64>,
}

/// A stored terrain as answered.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct StoredTerrain {
    /// Opaque id.
    pub id: String,
    /// The grid.
    #[serde(flatten)]
    pub info: TerrainInfo,
    /// The stored file's size, bytes.
    pub file_bytes: u64,
    /// Creation time, RFC 3339 UTC.
    pub created_at: String,
}

/// A GeoTIFF file's bytes (for the OpenAPI document: binary, not a JSON array).
#[derive(ToSchema)]
#[schema(value_type = String, format = Binary)]
#[allow(dead_code)] // only described, never built: the handlers read the raw body
pub struct GeoTiffFile(Vec<u8>);

fn info(dem: &Dem) -> TerrainInfo {
    TerrainInfo {
        bounds_wgs84: dem.bounds_deg(),
        size: [dem.width, dem.height],
        resolution_deg: dem.spacing_deg,
        height_range_m: dem.height_range_m(),
        nodata: dem.nodata.filter(|v| v.is_finite()),
    }
}

fn stored(r: &TerrainRecord) -> Result<StoredTerrain, ApiError> {
    let info = serde_json::from_str(&r.meta).map_err(|e| ApiError::Internal(format!("stored terrain {} is unreadable: {e}", r.id)))?;
    Ok(StoredTerrain { id: r.id.clone(), info, file_bytes: r.file_bytes, created_at: r.created_at.clone() })
}

fn not_found(id: &str) -> ApiError {
    ApiError::NotFound(format!("no terrain with id {id:?}"))
}

fn missing(id: &str) -> impl Fn(ApiError) -> ApiError + '_ {
    move |e| if matches!(e, ApiError::NotFound(_)) { not_found(id) } else { e }
}

fn refused(e: GeoTiffError) -> ApiError {
    let message = e.to_string();
    match e {
        GeoTiffError::TooLarge(_) => ApiError::BodyTooLarge(message),
        _ => ApiError::invalid("body", message),
    }
}

/// Register a terrain: a GeoTIFF DEM in EPSG:4326.
///
/// One band of Int16, UInt16, Int32, Float32 or Float64 heights, in strips
/// or tiles, uncompressed or LZW, DEFLATE or PackBits (predictor 1, 2 or 3),
/// with the GDAL_NODATA tag honoured. Anything else is a 422 that says what
/// was found and what to do.
#[utoipa::path(
    post, path = "/v1/terrains", tag = "terrains",
    request_body(content = GeoTiffFile, content_type = "image/tiff", description = "The GeoTIFF file"),
    security((), ("bearer" = [])),
    responses(
        (status = 201, description = "Stored; `Location` names it", body = StoredTerrain,
         headers(("Location" = String, description = "/v1/terrains/{id}"))),
        (status = 401, description = "Token required", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Over `--max-terrain-mb`, more than 10^8 samples, or a decoded grid over `--terrain-cache-mb`", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not `image/tiff`", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Not a GeoTIFF DEM this service reads (the reason says what to do)", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn create_terrain(State(state): State<AppState>, _: WriteToken, headers: HeaderMap, body: Body) -> Result<Response, ApiError> {
    let media = headers.get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or("");
    if !media.split(';').next().unwrap_or("").trim().eq_ignore_ascii_case(TIFF) {
        return Err(ApiError::UnsupportedMediaType(format!("a terrain's body is {TIFF} (a GeoTIFF), not {media:?}")));
    }
    let max = state.cfg.max_terrain_bytes;
    let too_large = || ApiError::BodyTooLarge(format!("the file is over the {} MiB allowed (--max-terrain-mb)", max >> 20));
    if headers.get(header::CONTENT_LENGTH).and_then(|v| v.to_str().ok()?.parse::<usize>().ok()).is_some_and(|n| n > max) {
        return Err(too_large());
    }
    let bytes = http_body_util::Limited::new(body, max).collect().await.map_err(|e| {
        if e.downcast_ref::<http_body_util::LengthLimitError>().is_some() {
            too_large()
        } else {
            ApiError::Malformed(format!("the body could not be read: {e}"))
        }
    })?;
    let file = bytes.to_bytes();
    let limits = DemLimits { max_grid_bytes: state.cfg.terrain_cache_bytes as u64, ..DemLimits::default() };
    // Decoding is CPU work of up to the grid's size: off the reactor, in
    // the expensive lane's pool of blocking threads.
    let decoded = {
        let file = file.clone();
        tokio::task::spawn_blocking(move || crate::terrain::decode(&file, limits))
            .await
            .map_err(|e| ApiError::Internal(format!("the terrain reader failed: {e}")))?
    };
    let dem = decoded.map_err(refused)?;
    let meta = serde_json::to_string(&info(&dem)).map_err(|e| ApiError::Internal(e.to_string()))?;
    drop(dem);
    let rec = state.store(move |s| s.create_terrain(&meta, &file)).await?;
    let mut resp = (StatusCode::CREATED, axum::Json(stored(&rec)?)).into_response();
    let loc = HeaderValue::from_str(&format!("/v1/terrains/{}", rec.id)).map_err(|e| ApiError::Internal(e.to_string()))?;
    resp.headers_mut().insert(header::LOCATION, loc);
    Ok(resp)
}

/// List every stored terrain, oldest first.
#[utoipa::path(
    get, path = "/v1/terrains", tag = "terrains",
    responses(
        (status = 200, description = "All terrains", body = Vec<StoredTerrain>),
        (status = 503, description = "Store unreachable", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn list_terrains(State(state): State<AppState>) -> Result<Response, ApiError> {
    let recs = state.store(|s| s.list_terrains()).await?;
    let out: Vec<StoredTerrain> = recs.iter().map(stored).collect::<Result<_, _>>()?;
    Ok(axum::Json(out).into_response())
}

/// One stored terrain: its description, or with `Accept: image/tiff` the
/// file as it was uploaded.
#[utoipa::path(
    get, path = "/v1/terrains/{id}", tag = "terrains",
    params(("id" = String, Path, description = "Terrain id")),
    responses(
        (status = 200, description = "The terrain", content(
            (StoredTerrain = "application/json"),
            (GeoTiffFile = "image/tiff"),
        )),
        (status = 404, description = "Unknown id", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Store unreachable", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn get_terrain(State(state): State<AppState>, Path(id): Path<String>, headers: HeaderMap) -> Result<Response, ApiError> {
    let accept = headers.get(header::ACCEPT).and_then(|v| v.to_str().ok()).unwrap_or("");
    let key = id.clone();
    if super::extract::quality(accept, TIFF) > super::extract::quality(accept, "application/json") {
        let file = state.store(move |s| s.terrain_file(&key)).await?.ok_or_else(|| not_found(&id))?;
        return Ok(([(header::CONTENT_TYPE, TIFF)], file).into_response());
    }
    let rec = state.store(move |s| s.get_terrain(&key)).await?.ok_or_else(|| not_found(&id))?;
    Ok(axum::Json(stored(&rec)?).into_response())
}

/// Delete a stored terrain.
#[utoipa::path(
    delete, path = "/v1/terrains/{id}", tag = "terrains",
    params(("id" = String, Path, description = "Terrain id")),
    security((), ("bearer" = [])),
    responses(
        (status = 204, description = "Deleted"),
        (status = 401, description = "Token required", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown id", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Store unreachable", body = Problem, content_type = "application/problem+json"),
    )
)]
async fn delete_terrain(State(state): State<AppState>, Path(id): Path<String>, _: WriteToken) -> Result<Response, ApiError> {
    let key = id.clone();
    state.store(move |s| s.delete_terrain(&key)).await.map_err(missing(&id))?;
    state.grids.remove(&id);
    Ok(StatusCode::NO_CONTENT.into_response())
}
