//! Plans as RFC 7946 GeoJSON, for map-based ground-control UIs.
//!
//! A FeatureCollection in WGS84 `[lon, lat]`: the ROI (a circle as its
//! circumscribed 128-gon, GeoJSON having no circles), one `Polygon` per
//! footprint with `index`, `visit`, `pitch_deg`, `roll_deg`, `zone`, the
//! path as a `LineString` through the footprint centres (a closed tour
//! returns to its start), and the nadir point. A region is a `Polygon`
//! with its holes, or a `MultiPolygon` of its parts. Rings are closed,
//! outer rings counter-clockwise and holes clockwise (RFC 7946, 3.1.6). The plan's metrics ride along as a
//! foreign member `metrics` of the collection (RFC 7946, 6.1).

use super::json::metrics;
use super::{ApiError, Planned, degrees, finite};
use crate::api::convert::{Output, needs_wgs84};
use crate::api::dto::OutputFormat;
use crate::geometry::{LocalPlane, Roi, circumscribed, footprint_centre};
use geo::Area;
use serde_json::{Value, json};

/// Vertices of the polygon standing in for a circle ROI on a map.
const MAP_CIRCLE_SEGMENTS: usize = 128;

/// A closed counter-clockwise ring of world points, in WGS84.
fn ring(plane: &LocalPlane, pts: &[[f64; 2]]) -> Value {
    oriented(plane, pts, true)
}

/// A closed ring of world points in WGS84, counter-clockwise when `ccw`
/// (an outer ring), else clockwise (a hole).
fn oriented(plane: &LocalPlane, pts: &[[f64; 2]], ccw: bool) -> Value {
    let mut pts = pts.to_vec();
    // East-north is a right-handed plane, and so is lon-lat locally:
    // counter-clockwise in metres stays counter-clockwise on the map.
    if (crate::geometry::ring(pts.iter().copied()).signed_area() < 0.0) == ccw {
        pts.reverse();
    }
    let mut out: Vec<Value> = pts.iter().map(|&p| position(plane, p)).collect();
    if let Some(first) = out.first().cloned() {
        out.push(first);
    }
    Value::Array(out)
}

fn position(plane: &LocalPlane, p: [f64; 2]) -> Value {
    let g = plane.to_wgs84(p);
    json!([g[0], g[1]])
}

/// The FeatureCollection of `planned`; a 422 naming
/// `platform.position_wgs84` when it was not planned on a geodetic platform.
pub fn feature_collection(planned: &Planned, out: &Output) -> Result<Value, ApiError> {
    let Some(plane) = out.plane.as_ref() else { return Err(needs_wgs84(OutputFormat::Geojson)) };
    let scene = &planned.scene;
    let platform = scene.platform();
    let polygon = |p: &crate::geometry::Part| {
        Value::Array(std::iter::once(ring(plane, &p.outer)).chain(p.holes.iter().map(|h| oriented(plane, h, false))).collect())
    };
    let roi_geometry = match scene.roi() {
        Roi::Polygon { vertices } => json!({"type": "Polygon", "coordinates": [ring(plane, vertices)]}),
        Roi::Circle { center, radius } => {
            json!({"type": "Polygon", "coordinates": [ring(plane, &circumscribed(*center, *radius, MAP_CIRCLE_SEGMENTS))]})
        }
        Roi::Region(r) => {
            // RFC 7946 3.1.6: outer rings counter-clockwise, holes clockwise (as validated).
            let parts: Vec<Value> = r.parts().iter().map(polygon).collect();
            match <[Value; 1]>::try_from(parts) {
                Ok([one]) => json!({"type": "Polygon", "coordinates": one}),
                Err(parts) => json!({"type": "MultiPolygon", "coordinates": parts}),
            }
        }
    };
    let mut roi_props = json!({"kind": "roi"});
    match scene.roi() {
        Roi::Circle { center, radius } => {
            roi_props["shape"] = json!("circle");
            roi_props["radius_m"] = json!(radius);
            roi_props["center"] = position(plane, *center);
        }
        Roi::Polygon { .. } => roi_props["shape"] = json!("polygon"),
        Roi::Region(r) => roi_props["shape"] = json!(if r.parts().len() == 1 { "polygon" } else { "multipolygon" }),
    }
    let mut features = vec![json!({"type": "Feature", "properties": roi_props, "geometry": roi_geometry})];
    let metrics = metrics(planned)?;
    let cells = &planned.coverage.cells;
    let mut visit = vec![None; cells.len()];
    if let Some(path) = &planned.path {
        for (k, &i) in path.order.iter().enumerate() {
            if let Some(v) = visit.get_mut(i) {
                *v = Some(k);
            }
        }
    }
    let mut centres = Vec::with_capacity(cells.len());
    for (index, (c, fp)) in cells.iter().zip(&planned.footprints).enumerate() {
        centres.push(footprint_centre(fp));
        let (pitch, roll) = degrees(c)?;
        let mut props = json!({"kind": "footprint", "index": index, "pitch_deg": pitch, "roll_deg": roll, "zone": c.zone});
        if let Some(v) = visit[index] {
            props["visit"] = json!(v);
        }
        if let Some(s) = &planned.schedule {
            props["time_s"] = json!(finite("time", s.time[index])?);
        }
        features.push(json!({"type": "Feature", "properties": props, "geometry": {"type": "Polygon", "coordinates": [ring(plane, fp)]}}));
    }
    if let (Some(path), Some(length_deg)) = (&planned.path, metrics.path_length_deg) {
        let mut line: Vec<Value> = path.order.iter().filter_map(|&i| centres.get(i)).map(|&p| position(plane, p)).collect();
        if path.closed && line.len() > 1 {
            line.push(line[0].clone());
        }
        // A LineString needs two positions; a one-cell path is just its cell.
        if line.len() >= 2 {
            features.push(json!({
                "type": "Feature",
                "properties": {"kind": "path", "path_kind": path.kind, "closed": path.closed, "length_deg": length_deg, "optimal": path.optimal},
                "geometry": {"type": "LineString", "coordinates": line}
            }));
        }
    }
    features.push(json!({
        "type": "Feature",
        "properties": {"kind": "nadir", "heading_deg": platform.heading.to_degrees(), "altitude_m": platform.altitude},
        "geometry": {"type": "Point", "coordinates": position(plane, platform.position)}
    }));
    Ok(json!({"type": "FeatureCollection", "features": features, "metrics": metrics}))
}
