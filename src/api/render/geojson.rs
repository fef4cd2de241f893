//! Plans as RFC 7946 GeoJSON, for map-based ground-control UIs.
//!
//! A FeatureCollection in WGS84 `[lon, lat]`: the ROI (a circle as its
//! circumscribed 128-gon, GeoJSON having no circles), one `Polygon` per
//! footprint with `index`, `visit`, `pitch_deg`, `roll_deg`, `zone`, the
//! path as a `LineString` through the footprint centres (a closed tour
//! returns to its start), a moving platform's track, and the nadir point.
//! A region is a `Polygon` with its holes, or a `MultiPolygon` of its
//! parts. Rings are closed, outer rings counter-clockwise and holes
//! clockwise (RFC 7946, 3.1.6). The plan's metrics ride along as a foreign
//! member `metrics` of the collection (RFC 7946, 6.1).
//!
//! On a terrain, footprints are their sampled rings on the surface and the
//! path runs through the aim points, as `[lon, lat, h]` (RFC 7946, 3.1.1:
//! the height is the third number); a last `MultiPolygon` feature with
//! `role: occluded` holds the hidden parts of the ROI.

use super::json::metrics;
use super::{ApiError, Planned, degrees, finite, terrain_map_wgs84, terrain_wgs84};
use crate::api::convert::{Output, needs_wgs84};
use crate::api::dto::{
    FeatureCollectionType, FeatureProperties, FeatureType, Geometry, OccludedRole, OutputFormat, PlanFeature, PlanFeatureCollection,
    Position,
};
use crate::geometry::{LocalPlane, Roi, circumscribed, footprint_centre};
use crate::planner::TerrainFacts;
use geo::Area;
use geo::orient::{Direction, Orient};

/// Vertices of the polygon standing in for a circle ROI on a map.
const MAP_CIRCLE_SEGMENTS: usize = 128;

/// A closed counter-clockwise ring of world points, in WGS84.
fn ring(plane: &LocalPlane, pts: &[[f64; 2]]) -> Vec<Position> {
    oriented(plane, pts, true)
}

/// A closed ring of world points in WGS84, counter-clockwise when `ccw`
/// (an outer ring), else clockwise (a hole).
fn oriented(plane: &LocalPlane, pts: &[[f64; 2]], ccw: bool) -> Vec<Position> {
    let mut pts = pts.to_vec();
    // East-north is a right-handed plane, and so is lon-lat locally:
    // counter-clockwise in metres stays counter-clockwise on the map.
    if (crate::geometry::ring(pts.iter().copied()).signed_area() < 0.0) == ccw {
        pts.reverse();
    }
    let mut out: Vec<Position> = pts.iter().map(|&p| position(plane, p)).collect();
    if let Some(first) = out.first().cloned() {
        out.push(first);
    }
    out
}

fn position(plane: &LocalPlane, p: [f64; 2]) -> Position {
    let g = plane.to_wgs84(p);
    vec![g[0], g[1]]
}

/// A closed counter-clockwise ring of a terrain plan's ENU points, as
/// `[lon, lat, h]`.
fn lifted_ring(t: &TerrainFacts, out: &Output, pts: &[[f64; 3]]) -> Vec<Position> {
    let mut ring: Vec<Position> = pts.iter().filter_map(|&m| terrain_wgs84(t, out, m)).map(Vec::from).collect();
    let flat = crate::geometry::ring(ring.iter().map(|p| [p[0], p[1]]));
    if flat.signed_area() < 0.0 {
        ring.reverse();
    }
    if let Some(first) = ring.first().cloned() {
        ring.push(first);
    }
    ring
}

/// The hidden parts of a terrain plan as a MultiPolygon's coordinates
/// (outer rings counter-clockwise, holes clockwise).
fn hidden_parts(t: &TerrainFacts, out: &Output) -> Vec<Vec<Vec<Position>>> {
    let ring = |ls: &geo::LineString<f64>| -> Vec<Position> {
        ls.0.iter().filter_map(|c| terrain_map_wgs84(t, out, [c.x, c.y])).map(Vec::from).collect()
    };
    t.hidden
        .orient(Direction::Default)
        .0
        .iter()
        .map(|p| std::iter::once(ring(p.exterior())).chain(p.interiors().iter().map(ring)).collect())
        .collect()
}

fn feature(properties: FeatureProperties, geometry: Geometry) -> PlanFeature {
    PlanFeature { kind: FeatureType::Feature, properties, geometry }
}

/// The FeatureCollection of `planned`; a 422 naming
/// `platform.position_wgs84` when it was not planned on a geodetic platform.
pub fn feature_collection(planned: &Planned, out: &Output) -> Result<PlanFeatureCollection, ApiError> {
    let Some(plane) = out.plane.as_ref() else { return Err(needs_wgs84(OutputFormat::Geojson)) };
    let scene = &planned.scene;
    let platform = scene.platform();
    let terrain = planned.terrain.as_ref();
    let polygon = |p: &crate::geometry::Part| -> Vec<Vec<Position>> {
        std::iter::once(ring(plane, &p.outer)).chain(p.holes.iter().map(|h| oriented(plane, h, false))).collect()
    };
    let (roi_geometry, roi_properties) = match scene.roi() {
        Roi::Polygon { vertices } => (
            Geometry::Polygon { coordinates: vec![ring(plane, vertices)] },
            FeatureProperties::Roi { shape: "polygon".into(), radius_m: None, center: None },
        ),
        Roi::Circle { center, radius } => (
            Geometry::Polygon { coordinates: vec![ring(plane, &circumscribed(*center, *radius, MAP_CIRCLE_SEGMENTS))] },
            FeatureProperties::Roi { shape: "circle".into(), radius_m: Some(*radius), center: Some(plane.to_wgs84(*center)) },
        ),
        Roi::Region(r) => {
            // RFC 7946 3.1.6: outer rings counter-clockwise, holes clockwise (as validated).
            let mut parts: Vec<Vec<Vec<Position>>> = r.parts().iter().map(polygon).collect();
            if parts.len() == 1 {
                let one = parts.pop().unwrap_or_default();
                (Geometry::Polygon { coordinates: one }, FeatureProperties::Roi { shape: "polygon".into(), radius_m: None, center: None })
            } else {
                (
                    Geometry::MultiPolygon { coordinates: parts },
                    FeatureProperties::Roi { shape: "multipolygon".into(), radius_m: None, center: None },
                )
            }
        }
    };
    let mut features = vec![feature(roi_properties, roi_geometry)];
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
        let d = degrees(planned, index)?;
        let time_s = match &planned.schedule {
            Some(s) => Some(finite("time", s.time[index])?),
            None => None,
        };
        let properties = FeatureProperties::Footprint {
            index,
            visit: visit[index],
            pitch_deg: d.pitch,
            roll_deg: d.roll,
            yaw_deg: d.yaw,
            zone: c.zone,
            time_s,
        };
        let outline = match terrain {
            Some(t) => lifted_ring(t, out, &t.footprints[index]),
            None => ring(plane, fp),
        };
        features.push(feature(properties, Geometry::Polygon { coordinates: vec![outline] }));
    }
    if let (Some(path), Some(length_deg)) = (&planned.path, metrics.path_length_deg) {
        let point = |i: usize| match terrain {
            Some(t) => t.sights.get(i).and_then(|&q| terrain_wgs84(t, out, q)).map(Vec::from),
            None => centres.get(i).map(|&p| position(plane, p)),
        };
        let mut line: Vec<Position> = path.order.iter().filter_map(|&i| point(i)).collect();
        if path.closed && line.len() > 1 {
            line.push(line[0].clone());
        }
        // A LineString needs two positions; a one-cell path is just its cell.
        if line.len() >= 2 {
            let properties = FeatureProperties::Path { path_kind: path.kind, closed: path.closed, length_deg, optimal: path.optimal };
            features.push(feature(properties, Geometry::LineString { coordinates: line }));
        }
    }
    if let (Some(velocity_m_s), Some(end), Some(s)) = (planned.velocity, planned.track_end(), &planned.schedule) {
        let line = vec![position(plane, platform.position), position(plane, end)];
        let properties = FeatureProperties::Track { velocity_m_s, scan_time_s: finite("scan time", s.scan_time)? };
        features.push(feature(properties, Geometry::LineString { coordinates: line }));
    }
    let (altitude_m, altitude_amsl_m) = match terrain {
        Some(t) => (t.nadir_ground.map_or(platform.altitude, |g| t.camera[2] - g), Some(t.camera[2])),
        None => (platform.altitude, None),
    };
    let properties = FeatureProperties::Nadir { heading_deg: planned.heading().to_degrees(), altitude_m, altitude_amsl_m };
    features.push(feature(properties, Geometry::Point { coordinates: position(plane, platform.position) }));
    if let Some(t) = terrain {
        let properties = FeatureProperties::Occluded { role: OccludedRole::Occluded, fraction: t.occluded_fraction, samples: t.samples };
        features.push(feature(properties, Geometry::MultiPolygon { coordinates: hidden_parts(t, out) }));
    }
    Ok(PlanFeatureCollection { kind: FeatureCollectionType::FeatureCollection, features, metrics })
}
