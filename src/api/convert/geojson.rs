//! A GeoJSON ROI (RFC 7946) to polygons in WGS84, refusing what the wire
//! alone gets wrong: the geometry type, the nesting of the coordinates,
//! positions out of range, rings that are not closed.

use crate::api::dto::GeoJsonPolygon;
use crate::api::error::FieldError;
use crate::api::fields::geometry_path;
use crate::geometry::PolygonShape;
use serde_json::Value;

fn lon_lat(v: &Value, field: &str) -> Result<[f64; 2], FieldError> {
    let nums: Option<Vec<f64>> = v.as_array().and_then(|a| a.iter().map(|x| x.as_f64()).collect());
    match nums.as_deref() {
        Some([lon, lat]) | Some([lon, lat, _]) => {
            let p = [*lon, *lat];
            crate::geometry::check_lon_lat(p).map(|_| p).map_err(|m| FieldError::new(field, m))
        }
        _ => Err(FieldError::new(field, "a position is [lon, lat] or [lon, lat, altitude] (numbers)")),
    }
}

/// The polygons of `g` in WGS84 (closing repeats dropped); refusals name
/// the geometry's `coordinates[…]`.
pub fn polygons(g: &GeoJsonPolygon) -> Result<Vec<PolygonShape>, Vec<FieldError>> {
    if g.is_feature() && g.geometry.is_none() {
        return Err(vec![FieldError::new("roi.geometry.geometry", "a Feature needs its geometry, a Polygon or a MultiPolygon")]);
    }
    let f = geometry_path(g.is_feature());
    let geom = g.geometry();
    let array = |v: &Value, field: String, what: &str| {
        v.as_array().cloned().ok_or_else(|| vec![FieldError::new(field, format!("must be an array of {what}"))])
    };
    let coords = format!("{f}.coordinates");
    let coordinates =
        || geom.coordinates.as_ref().ok_or_else(|| vec![FieldError::new(&coords, format!("a {} needs its coordinates", geom.kind))]);
    match geom.kind.as_str() {
        "Polygon" => Ok(vec![polygon(&array(coordinates()?, coords.clone(), "linear rings")?, &coords)?]),
        "MultiPolygon" => {
            let polys = array(coordinates()?, coords.clone(), "polygons")?;
            if polys.is_empty() {
                return Err(vec![FieldError::new(coords, "a MultiPolygon needs at least one polygon")]);
            }
            let mut out = Vec::with_capacity(polys.len());
            for (p, poly) in polys.iter().enumerate() {
                let field = format!("{coords}[{p}]");
                out.push(polygon(&array(poly, field.clone(), "linear rings")?, &field)?);
            }
            Ok(out)
        }
        other => Err(vec![FieldError::new(
            format!("{f}.type"),
            format!("only \"Polygon\" and \"MultiPolygon\" geometries (or a \"Feature\" holding one) are accepted, got {other:?}"),
        )]),
    }
}

/// A GeoJSON polygon's rings; `field` names its coordinates array.
fn polygon(rings: &[Value], field: &str) -> Result<PolygonShape, Vec<FieldError>> {
    if rings.is_empty() {
        return Err(vec![FieldError::new(field, "must hold the outer ring, an array of positions")]);
    }
    let mut out = Vec::with_capacity(rings.len());
    let mut errs = Vec::new();
    for (k, ring) in rings.iter().enumerate() {
        let rf = format!("{field}[{k}]");
        let Some(ring) = ring.as_array() else {
            errs.push(FieldError::new(rf, "a linear ring is an array of positions"));
            continue;
        };
        let mut pts = Vec::with_capacity(ring.len());
        for (i, v) in ring.iter().enumerate() {
            match lon_lat(v, &format!("{rf}[{i}]")) {
                Ok(p) => pts.push(p),
                Err(e) => errs.push(e),
            }
        }
        if pts.len() == ring.len() && (pts.len() < 4 || pts.first() != pts.last()) {
            errs.push(FieldError::new(rf, "a linear ring has at least 4 positions and ends where it starts (RFC 7946, 3.1.6)"));
        }
        pts.pop();
        out.push(pts);
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    let mut rings = out.into_iter();
    Ok(PolygonShape { vertices: rings.next().unwrap_or_default(), holes: rings.collect() })
}
