//! A plan as the JSON answer (`PlanResponse`), and the pieces the other
//! formats share: degrees, microseconds and the metrics object.

use super::{degrees, finite};
use crate::api::convert::Output;
use crate::api::dto::{CellDto, MetricsDto, PathDto, PlanResponse};
use crate::api::error::ApiError;
use crate::path::PathCost;
use crate::planner::Planned;
use std::time::Duration;

/// Microseconds of `d`, exact to the nanosecond (no float noise in
/// answers: 61194 ns is `61.194`).
pub fn micros(d: Duration) -> f64 {
    d.as_nanos() as f64 / 1e3
}

/// The metrics of `p` (paper Sec. 5.2), every number finite.
pub fn metrics(p: &Planned) -> Result<MetricsDto, ApiError> {
    let has_path = p.path.is_some();
    let path_length_deg = p.path_length.map(|l| finite("path length", l.angle.to_degrees())).transpose()?;
    Ok(MetricsDto {
        cell_count: p.coverage.cells.len(),
        coverage_rate: finite("coverage rate", p.coverage_rate)?,
        cell_count_lower_bound: p.cell_count_lower_bound,
        cell_count_optimal: p.cell_count_lower_bound.map(|b| b >= p.coverage.cells.len()),
        path_length_deg,
        coverage_time_us: micros(p.times.coverage),
        path_time_us: has_path.then(|| micros(p.times.path)),
        coverage_rate_time_us: micros(p.times.coverage_rate),
        total_time_us: micros(p.times.total),
        scan_time_s: p.schedule.as_ref().map(|s| finite("scan time", s.scan_time)).transpose()?,
        revisit_s: p.schedule.as_ref().and_then(|s| s.revisit).map(|v| finite("revisit", v)).transpose()?,
        occluded_fraction: p.terrain.as_ref().map(|t| t.occluded_fraction),
        max_gsd_m: p.terrain.as_ref().map(|t| t.max_gsd).map(|v| finite("largest GSD", v)).transpose()?,
    })
}

/// The path of `p` in degrees and seconds; `length_deg` is the metrics'.
fn path(p: &Planned, length_deg: Option<f64>) -> Result<Option<PathDto>, ApiError> {
    let (Some(path), Some(length), Some(length_deg)) = (&p.path, &p.path_length, length_deg) else { return Ok(None) };
    let by_time = p.path_cost == PathCost::Time;
    Ok(Some(PathDto {
        kind: path.kind,
        order: path.order.clone(),
        closed: path.closed,
        length_deg,
        optimal: path.optimal,
        lower_bound_deg: path.lower_bound.filter(|_| !by_time).map(|b| finite("lower bound", b.to_degrees())).transpose()?,
        cost: p.path_cost.into(),
        length_s: length.time.map(|v| finite("path time", v)).transpose()?,
        lower_bound_s: path.lower_bound.filter(|_| by_time).map(|b| finite("lower bound", b)).transpose()?,
    }))
}

/// The answer of `p`, footprints included when `out` asks for them.
pub fn response(p: &Planned, out: &Output) -> Result<PlanResponse, ApiError> {
    let mut cells = Vec::with_capacity(p.coverage.cells.len());
    for (index, (c, fp)) in p.coverage.cells.iter().zip(&p.footprints).enumerate() {
        let time_s = p.schedule.as_ref().map(|s| finite("time", s.time[index])).transpose()?;
        let d = degrees(p, index)?;
        cells.push(CellDto {
            index,
            pitch_deg: d.pitch,
            roll_deg: d.roll,
            yaw_deg: d.yaw,
            zone: c.zone,
            footprint_m: out.include_footprints.then_some(*fp).filter(|_| p.terrain.is_none()),
            time_s,
            platform_m: time_s.map(|_| p.platform_at(index).position),
            aim_m: p.terrain.as_ref().and_then(|t| t.aims[index]),
            aim_wgs84: p.terrain.as_ref().and_then(|t| aim_wgs84(t, index, out)),
            footprint_terrain_m: p.terrain.as_ref().filter(|_| out.include_footprints).map(|t| t.footprints[index].clone()),
        });
    }
    let metrics = metrics(p)?;
    Ok(PlanResponse { method: p.method, cells, path: path(p, metrics.path_length_deg)?, metrics })
}

/// Cell `i`'s aim point as `[lon, lat, h]`.
fn aim_wgs84(t: &crate::planner::TerrainFacts, i: usize, out: &Output) -> Option<[f64; 3]> {
    t.aims[i].and_then(|q| super::terrain_wgs84(t, out, q))
}
