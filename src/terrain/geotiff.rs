//! A GeoTIFF digital elevation model read from memory: one band of Int16,
//! UInt16, Int32, Float32 or Float64 samples in EPSG:4326, in strips or
//! tiles, uncompressed or LZW, DEFLATE or PackBits, with predictor 1, 2 or 3,
//! the GDAL_NODATA tag honoured. The raster comes from the `tiff` crate;
//! the georeferencing from three GeoTIFF tags read here (the key
//! directory, the pixel scale and the tie point): we need only the model
//! type, the raster type and the geographic CRS code, and reading them
//! ourselves keeps one `tiff` in the tree and every refusal ours to word.
//!
//! Memory is bounded before any sample is decoded: the sample count and
//! the decoded grid's bytes are checked against the caller's limits from
//! the header alone, and the raster is decoded chunk by chunk into the grid
//! (a compressed "bomb" costs at most its declared grid).

use super::Dem;
use std::io::Cursor;
use tiff::decoder::{Decoder, DecodingResult, Limits};
use tiff::tags::Tag;

/// Why a file is not a terrain we can use. Each message says what was
/// found and, where there is one, what to do.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeoTiffError {
    /// Not a TIFF at all.
    #[error("the body is not a TIFF file ({0})")]
    NotTiff(String),
    /// A TIFF, but not one we can use as a terrain.
    #[error("{0}")]
    Unsupported(String),
    /// More samples, or a larger decoded grid, than allowed.
    #[error("{0}")]
    TooLarge(String),
    /// The TIFF is damaged or its raster does not decode.
    #[error("the TIFF does not decode: {0}")]
    Corrupt(String),
}

/// What a caller allows a terrain to cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DemLimits {
    /// Samples (width × height) at most.
    pub max_samples: u64,
    /// Bytes of the decoded grid at most (4 per sample).
    pub max_grid_bytes: u64,
}

impl Default for DemLimits {
    fn default() -> Self {
        DemLimits { max_samples: 100_000_000, max_grid_bytes: 256 << 20 }
    }
}

/// GeoTIFF key numbers (GeoTIFF 1.1, Sec. 7).
mod key {
    pub const MODEL_TYPE: u16 = 1024;
    pub const RASTER_TYPE: u16 = 1025;
    pub const GEOGRAPHIC_TYPE: u16 = 2048;
    pub const PROJECTED_TYPE: u16 = 3072;
    pub const MODEL_GEOGRAPHIC: u16 = 2;
    pub const MODEL_PROJECTED: u16 = 1;
    pub const PIXEL_IS_POINT: u16 = 2;
    pub const WGS84: u16 = 4326;
}

const REPROJECT: &str = "reproject it to EPSG:4326 first, e.g. `gdalwarp -t_srs EPSG:4326 in.tif out.tif`";

fn unsupported(what: impl Into<String>) -> GeoTiffError {
    GeoTiffError::Unsupported(what.into())
}

fn tiff_error(e: tiff::TiffError) -> GeoTiffError {
    match e {
        tiff::TiffError::UnsupportedError(u) => unsupported(format!("the TIFF uses what the reader does not support: {u}")),
        tiff::TiffError::LimitsExceeded => GeoTiffError::TooLarge("a TIFF value or chunk exceeds the decoder's limits".into()),
        other => GeoTiffError::Corrupt(other.to_string()),
    }
}

/// The GeoKey directory as (key, value) pairs of the keys stored inline.
fn geo_keys(dir: &[u16]) -> Result<Vec<(u16, u16)>, GeoTiffError> {
    let corrupt = || GeoTiffError::Corrupt("the GeoKeyDirectory tag is malformed".into());
    let count = usize::from(*dir.get(3).ok_or_else(corrupt)?);
    let entries = dir.get(4..4 + 4 * count).ok_or_else(corrupt)?;
    // Location 0: the value is the entry's last field; other locations
    // (doubles, ASCII) hold citations and parameters we do not need.
    Ok(entries.chunks_exact(4).filter(|e| e[1] == 0).map(|e| (e[0], e[3])).collect())
}

/// Decode a GeoTIFF DEM, refusing what it cannot read with a reason.
pub fn decode(bytes: &[u8], limits: DemLimits) -> Result<Dem, GeoTiffError> {
    if !(bytes.starts_with(b"II") || bytes.starts_with(b"MM")) {
        return Err(GeoTiffError::NotTiff("it does not start with a TIFF byte-order mark".into()));
    }
    let mut tiff_limits = Limits::default();
    // Whole-image buffers are never asked for: chunks only, each at most
    // the grid's own size.
    tiff_limits.decoding_buffer_size = usize::try_from(limits.max_grid_bytes.saturating_mul(2)).unwrap_or(usize::MAX);
    let mut d = Decoder::new(Cursor::new(bytes)).map_err(|e| GeoTiffError::NotTiff(e.to_string()))?.with_limits(tiff_limits);
    let (w, h) = d.dimensions().map_err(tiff_error)?;
    let samples = u64::from(w) * u64::from(h);
    if samples > limits.max_samples {
        return Err(GeoTiffError::TooLarge(format!(
            "the raster is {w} × {h} = {samples} samples, more than the {} allowed; crop or resample it (gdal_translate -projwin, -outsize)",
            limits.max_samples
        )));
    }
    if samples.saturating_mul(4) > limits.max_grid_bytes {
        return Err(GeoTiffError::TooLarge(format!(
            "the raster's {samples} samples need {} MiB decoded, more than the {} MiB allowed",
            (samples * 4) >> 20,
            limits.max_grid_bytes >> 20
        )));
    }
    match d.colortype().map_err(tiff_error)? {
        tiff::ColorType::Gray(_) => {}
        other => {
            return Err(unsupported(format!("the TIFF has {other:?} pixels; a terrain has one band of heights (gdal_translate -b 1)")));
        }
    }
    let dir = d.find_tag_unsigned_vec::<u16>(Tag::GeoKeyDirectoryTag).map_err(tiff_error)?;
    let Some(dir) = dir else {
        return Err(unsupported(format!("the TIFF has no GeoTIFF keys, so its position is unknown; {REPROJECT}")));
    };
    let keys = geo_keys(&dir)?;
    let value = |k: u16| keys.iter().find(|(key, _)| *key == k).map(|(_, v)| *v);
    if value(key::MODEL_TYPE) == Some(key::MODEL_PROJECTED) || value(key::PROJECTED_TYPE).is_some() {
        let code = value(key::PROJECTED_TYPE).map_or("a projected CRS".to_string(), |c| format!("the projected CRS EPSG:{c}"));
        return Err(unsupported(format!("the GeoTIFF is in {code}; {REPROJECT}")));
    }
    if value(key::MODEL_TYPE) != Some(key::MODEL_GEOGRAPHIC) {
        return Err(unsupported(format!("the GeoTIFF's model type is {:?}, not geographic; {REPROJECT}", value(key::MODEL_TYPE))));
    }
    match value(key::GEOGRAPHIC_TYPE) {
        Some(key::WGS84) => {}
        Some(other) => return Err(unsupported(format!("the GeoTIFF is in the geographic CRS EPSG:{other}, not EPSG:4326; {REPROJECT}"))),
        None => return Err(unsupported(format!("the GeoTIFF names no geographic CRS code (a user-defined datum?); {REPROJECT}"))),
    }
    let pixel_is_point = value(key::RASTER_TYPE) == Some(key::PIXEL_IS_POINT);
    if d.find_tag(Tag::ModelTransformationTag).map_err(tiff_error)?.is_some() {
        return Err(unsupported(format!("the GeoTIFF is rotated or sheared (a ModelTransformation); {REPROJECT}")));
    }
    let f64s = |d: &mut Decoder<Cursor<&[u8]>>, tag: Tag| -> Result<Option<Vec<f64>>, GeoTiffError> {
        d.find_tag(tag).map_err(tiff_error)?.map(|v| v.into_f64_vec().map_err(tiff_error)).transpose()
    };
    let scale = f64s(&mut d, Tag::ModelPixelScaleTag)?.ok_or_else(|| unsupported("the GeoTIFF has no pixel scale (ModelPixelScale)"))?;
    let tie = f64s(&mut d, Tag::ModelTiepointTag)?.ok_or_else(|| unsupported("the GeoTIFF has no tie point (ModelTiepoint)"))?;
    let (&[sx, sy, ..], &[i, j, _, lon, lat, ..]) = (&scale[..], &tie[..]) else {
        return Err(GeoTiffError::Corrupt("the pixel scale or the tie point has too few values".into()));
    };
    if !(sx > 0.0 && sy > 0.0 && [i, j, lon, lat].iter().all(|v| v.is_finite())) {
        return Err(unsupported(format!("the pixel scale [{sx}, {sy}] must be positive (north-up) and the tie point finite")));
    }
    // Heights sit at pixel centres (PixelIsArea) or at the grid points
    // themselves (PixelIsPoint): the first sample's position either way.
    let half = if pixel_is_point { 0.0 } else { 0.5 };
    let origin_deg = [lon + (half - i) * sx, lat - (half - j) * sy];
    let nodata = match d.find_tag(Tag::GdalNodata).map_err(tiff_error)? {
        Some(v) => {
            let text = v.into_string().map_err(tiff_error)?;
            let text = text.trim_matches(|c: char| c == '\0' || c.is_whitespace());
            Some(text.parse::<f64>().map_err(|_| unsupported(format!("the GDAL_NODATA value {text:?} is not a number")))?)
        }
        None => None,
    };
    let heights = raster(&mut d, w, h, nodata)?;
    let dem = Dem { width: w as usize, height: h as usize, origin_deg, spacing_deg: [sx, sy], nodata, heights };
    let west = dem.origin_deg[0];
    let east = west + (dem.width as f64 - 1.0) * sx;
    let south = dem.origin_deg[1] - (dem.height as f64 - 1.0) * sy;
    if !(-180.0..=180.0).contains(&west)
        || !(-180.0..=180.0).contains(&east)
        || !(-90.0..=90.0).contains(&south)
        || !(-90.0..=90.0).contains(&dem.origin_deg[1])
    {
        return Err(unsupported(format!(
            "the raster's samples span [{west}, {south}, {east}, {}], outside longitude and latitude",
            dem.origin_deg[1]
        )));
    }
    Ok(dem)
}

/// The heights, row by row from the north, `NaN` where there is no data.
fn raster(d: &mut Decoder<Cursor<&[u8]>>, w: u32, h: u32, nodata: Option<f64>) -> Result<Vec<f32>, GeoTiffError> {
    let (cw, ch) = d.chunk_dimensions();
    if cw == 0 || ch == 0 {
        return Err(GeoTiffError::Corrupt("a chunk of size zero".into()));
    }
    let across = w.div_ceil(cw);
    let down = h.div_ceil(ch);
    let (w, h) = (w as usize, h as usize);
    let mut grid = vec![f32::NAN; w * h];
    for chunk in 0..across * down {
        let (dw, dh) = d.chunk_data_dimensions(chunk);
        let (x0, y0) = ((chunk % across * cw) as usize, (chunk / across * ch) as usize);
        let values = samples(d.read_chunk(chunk).map_err(tiff_error)?)?;
        let (dw, dh) = (dw as usize, dh as usize);
        if values.len() < dw * dh || x0 + dw > w || y0 + dh > h {
            return Err(GeoTiffError::Corrupt(format!("chunk {chunk} does not fit the raster")));
        }
        for row in 0..dh {
            let out = &mut grid[(y0 + row) * w + x0..][..dw];
            for (o, &v) in out.iter_mut().zip(&values[row * dw..][..dw]) {
                *o = if nodata.is_some_and(|n| v == n) || !v.is_finite() { f32::NAN } else { v as f32 };
            }
        }
    }
    Ok(grid)
}

fn samples(r: DecodingResult) -> Result<Vec<f64>, GeoTiffError> {
    let found = |t: &str| {
        unsupported(format!(
            "the samples are {t}; a terrain has Int16, UInt16, Int32, Float32 or Float64 heights (gdal_translate -ot Float32)"
        ))
    };
    Ok(match r {
        DecodingResult::I16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F64(v) => v,
        DecodingResult::U8(_) => return Err(found("bytes")),
        DecodingResult::I8(_) => return Err(found("signed bytes")),
        DecodingResult::U32(_) => return Err(found("UInt32")),
        DecodingResult::U64(_) | DecodingResult::I64(_) => return Err(found("64-bit integers")),
        _ => return Err(found("of another type")),
    })
}
