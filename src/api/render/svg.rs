//! A plan as a picture: ROI, footprints (translucent, so overlaps show),
//! centres numbered in visiting order, the path, the nadir point with the
//! heading arrow, a scale bar and the metrics. World metres, north up;
//! on a terrain over its hillshade, with the hidden parts marked.

use super::json::metrics;
use super::{ApiError, Planned, degrees, hillshade};
use crate::geometry::{Roi, footprint_centre as centre};
use crate::planner::TerrainFacts;
use geo::MultiPolygon;
use std::fmt::Write;

const WIDTH: f64 = 900.0;

/// Escape text for XML content and attributes.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A round scale-bar length near `target` metres: 1, 2 or 5 × 10^k.
fn nice(target: f64) -> f64 {
    let p = 10f64.powf(target.log10().floor());
    [5.0, 2.0, 1.0].into_iter().map(|m| m * p).find(|&v| v <= target).unwrap_or(p)
}

/// Render `planned` as an SVG document. On a terrain the picture is of
/// the ground: the ROI, the footprints (their sampled sides) and the path
/// through the aim points on the surface, seen from above in ENU metres,
/// over a hillshade of the surface, with the parts hidden from the
/// platform marked.
pub fn render(planned: &Planned) -> Result<String, ApiError> {
    let m = metrics(planned)?;
    let scene = &planned.scene;
    let platform = scene.platform();
    let terrain = planned.terrain.as_ref();
    let flat = |p: &[f64; 3]| [p[0], p[1]];
    let (footprints, centres): (Vec<Vec<[f64; 2]>>, Vec<[f64; 2]>) = match terrain {
        Some(t) => (t.footprints.iter().map(|f| f.iter().map(flat).collect()).collect(), t.sights.iter().map(flat).collect()),
        None => (planned.footprints.iter().map(|f| f.to_vec()).collect(), planned.footprints.iter().map(centre).collect()),
    };
    // The ROI's and the hidden parts' rings on the ground.
    let lifted = |t: &TerrainFacts, mp: &MultiPolygon<f64>| -> Vec<Vec<[f64; 2]>> {
        let lift = |c: &geo::Coord<f64>| {
            let m = [c.x, c.y];
            let h = t.surface.height_at(m).or(t.nadir_ground).unwrap_or(0.0);
            flat(&t.surface.lift(m, h))
        };
        mp.0.iter().flat_map(|p| std::iter::once(p.exterior()).chain(p.interiors())).map(|r| r.0.iter().map(lift).collect()).collect()
    };
    let (terrain_roi, hidden) = match terrain {
        Some(t) => (lifted(t, &t.roi_map), lifted(t, &t.hidden)),
        None => (vec![], vec![]),
    };
    // Bounds over the ROI, the footprints and the nadir point.
    let mut lo = platform.position;
    let mut hi = platform.position;
    let mut see = |p: [f64; 2]| {
        lo = [lo[0].min(p[0]), lo[1].min(p[1])];
        hi = [hi[0].max(p[0]), hi[1].max(p[1])];
    };
    match (terrain, scene.roi()) {
        (Some(_), _) => terrain_roi.iter().flatten().for_each(|&p| see(p)),
        (None, Roi::Circle { center, radius }) => {
            see([center[0] - radius, center[1] - radius]);
            see([center[0] + radius, center[1] + radius]);
        }
        (None, Roi::Polygon { vertices }) => vertices.iter().for_each(|&v| see(v)),
        (None, Roi::Region(r)) => r.parts().iter().flat_map(|p| &p.outer).for_each(|&v| see(v)),
    }
    footprints.iter().flatten().for_each(|&p| see(p));
    // A moving platform's track: a straight line from the start to where
    // the scan ends.
    let track_end = planned.track_end();
    track_end.iter().for_each(|&p| see(p));
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-6);
    let pad = 0.06 * span;
    let (x0, y1) = (lo[0] - pad, hi[1] + pad);
    let (w_m, h_m) = (hi[0] - lo[0] + 2.0 * pad, hi[1] - lo[1] + 2.0 * pad);
    let scale = WIDTH / w_m;
    let height = (h_m * scale).max(200.0);
    let px = |p: [f64; 2]| ((p[0] - x0) * scale, (y1 - p[1]) * scale);
    let pts = |ps: &[[f64; 2]]| ps.iter().map(|&p| px(p)).map(|(x, y)| format!("{x:.2},{y:.2}")).collect::<Vec<_>>().join(" ");

    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH:.0}" height="{:.0}" viewBox="0 0 {WIDTH:.0} {:.0}" font-family="sans-serif" font-size="12">"#,
        height + 40.0,
        height + 40.0
    );
    let _ = writeln!(
        s,
        r##"<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="8" markerHeight="8" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="#333"/></marker></defs>"##
    );
    let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#fff"/>"##);
    if let Some(t) = terrain {
        let z = t.nadir_ground.unwrap_or_else(|| 0.5 * (t.surface.height_range()[0] + t.surface.height_range()[1]));
        let _ = writeln!(s, r#"<g id="hillshade" shape-rendering="crispEdges"><title>the terrain, lit from the north-west</title>"#);
        for r in hillshade::runs(&t.surface, [x0, y1 - h_m], [x0 + w_m, y1], z) {
            let ((xa, ya), (xb, yb)) = (px([r.lo[0], r.hi[1]]), px([r.hi[0], r.lo[1]]));
            let g = r.grey;
            let _ =
                writeln!(s, r#"<rect x="{xa:.2}" y="{ya:.2}" width="{:.2}" height="{:.2}" fill="rgb({g},{g},{g})"/>"#, xb - xa, yb - ya);
        }
        let _ = writeln!(s, "</g>");
    }
    // ROI.
    match scene.roi() {
        _ if terrain.is_some() => {
            let d: String = terrain_roi.iter().map(|ring| format!("M{}Z", pts(ring))).collect::<Vec<_>>().join(" ");
            let _ = writeln!(
                s,
                r##"<path id="roi" d="{d}" fill-rule="evenodd" fill="#e33" fill-opacity="0.15" stroke="#c00" stroke-width="2"/>"##
            );
            if !hidden.is_empty() {
                let d: String = hidden.iter().map(|ring| format!("M{}Z", pts(ring))).collect::<Vec<_>>().join(" ");
                let _ = writeln!(
                    s,
                    r##"<path id="hidden" d="{d}" fill-rule="evenodd" fill="#222" fill-opacity="0.45"><title>hidden from the platform: {:.2} % of the ROI</title></path>"##,
                    100.0 * terrain.map_or(0.0, |t| t.occluded_fraction)
                );
            }
        }
        Roi::Circle { center, radius } => {
            let (cx, cy) = px(*center);
            let _ = writeln!(
                s,
                r##"<circle id="roi" cx="{cx:.2}" cy="{cy:.2}" r="{:.2}" fill="#e33" fill-opacity="0.15" stroke="#c00" stroke-width="2"/>"##,
                radius * scale
            );
        }
        Roi::Polygon { vertices } => {
            let _ = writeln!(
                s,
                r##"<polygon id="roi" points="{}" fill="#e33" fill-opacity="0.15" stroke="#c00" stroke-width="2"/>"##,
                pts(vertices)
            );
        }
        Roi::Region(r) => {
            // One path of every ring; even-odd filling leaves the holes empty.
            let d: String = r.rings().map(|ring| format!("M{}Z", pts(ring))).collect::<Vec<_>>().join(" ");
            let _ = writeln!(
                s,
                r##"<path id="roi" d="{d}" fill-rule="evenodd" fill="#e33" fill-opacity="0.15" stroke="#c00" stroke-width="2"/>"##
            );
        }
    }
    // Footprints.
    let _ = writeln!(s, r#"<g id="footprints">"#);
    for (i, (f, c)) in footprints.iter().zip(&planned.coverage.cells).enumerate() {
        let d = degrees(planned, i)?;
        let pitch = d.pitch;
        let other = match (d.roll, d.yaw) {
            (Some(r), _) => format!("roll {r:.4}°"),
            (None, Some(y)) => format!("yaw {y:.4}°"),
            (None, None) => String::new(),
        };
        let _ = writeln!(
            s,
            r##"<polygon class="footprint" data-index="{i}" points="{}" fill="#36c" fill-opacity="0.12" stroke="#36c" stroke-width="1"><title>cell {i}: pitch {pitch:.4}°, {other}, zone {}</title></polygon>"##,
            pts(f),
            c.zone
        );
    }
    let _ = writeln!(s, "</g>");
    // Path through the centres, and the centres numbered in visiting order.
    let order = planned.order();
    if let Some(path) = &planned.path {
        let centres: Vec<[f64; 2]> = order.iter().filter_map(|&i| centres.get(i)).copied().collect();
        let tag = if path.closed { "polygon" } else { "polyline" };
        let _ = writeln!(
            s,
            r##"<{tag} id="path" points="{}" fill="none" stroke="#222" stroke-width="1.5" stroke-dasharray="5,3"/>"##,
            pts(&centres)
        );
    }
    let _ = writeln!(s, r#"<g id="centres">"#);
    for (visit, &i) in order.iter().enumerate() {
        if let Some(&c) = centres.get(i) {
            let (x, y) = px(c);
            let _ = writeln!(
                s,
                r##"<circle class="centre" cx="{x:.2}" cy="{y:.2}" r="8" fill="#fff" stroke="#222"/><text x="{x:.2}" y="{:.2}" text-anchor="middle" font-size="10">{}</text>"##,
                y + 3.5,
                visit + 1
            );
        }
    }
    let _ = writeln!(s, "</g>");
    if let Some(end) = track_end {
        let _ = writeln!(
            s,
            r##"<polyline id="track" points="{}" fill="none" stroke="#090" stroke-width="2"><title>platform track during the scan</title></polyline>"##,
            pts(&[platform.position, end])
        );
    }
    // Nadir and heading.
    let (nx, ny) = px(platform.position);
    let (sh, ch) = planned.heading().sin_cos();
    let len = 0.12 * span;
    let (hx, hy) = px([platform.position[0] + len * sh, platform.position[1] + len * ch]);
    let _ = writeln!(
        s,
        r##"<g id="nadir"><circle cx="{nx:.2}" cy="{ny:.2}" r="4" fill="#333"/><line x1="{nx:.2}" y1="{ny:.2}" x2="{hx:.2}" y2="{hy:.2}" stroke="#333" stroke-width="2" marker-end="url(#arrow)"/><text x="{:.2}" y="{:.2}">nadir, heading {:.1}°</text></g>"##,
        nx + 8.0,
        ny + 16.0,
        planned.heading().to_degrees()
    );
    // Scale bar.
    let bar = nice(0.2 * w_m);
    let (bx, by) = (20.0, height + 20.0);
    let label = if bar >= 1000.0 { format!("{} km", bar / 1000.0) } else { format!("{bar} m") };
    let _ = writeln!(
        s,
        r##"<g id="scale"><line x1="{bx}" y1="{by}" x2="{:.2}" y2="{by}" stroke="#000" stroke-width="3"/><text x="{bx}" y="{:.2}">{}</text></g>"##,
        bx + bar * scale,
        by - 6.0,
        esc(&label)
    );
    // Metrics.
    let mut text = format!("{} · {} cells · coverage {:.6}", planned.method.name(), m.cell_count, m.coverage_rate);
    if let (Some(p), Some(length_deg)) = (&planned.path, m.path_length_deg) {
        let _ = write!(
            text,
            " · path {:.2}° ({}{})",
            length_deg,
            if p.closed { "closed tour" } else { "boustrophedon" },
            if p.optimal { ", optimal" } else { "" }
        );
    }
    let _ = write!(text, " · {:.0} µs", m.total_time_us);
    let _ = writeln!(s, r#"<text id="metrics" x="{:.2}" y="{by}" text-anchor="end">{}</text>"#, WIDTH - 20.0, esc(&text));
    s.push_str("</svg>\n");
    Ok(s)
}

#[cfg(test)]
mod tests {
    #[test]
    fn nice_lengths() {
        assert_eq!(super::nice(730.0), 500.0);
        assert_eq!(super::nice(1999.0), 1000.0);
        assert_eq!(super::nice(2500.0), 2000.0);
        assert_eq!(super::nice(0.07), 0.05);
    }
}
