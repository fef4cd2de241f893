//! Plans on a real DEM through the service: Debian's matplotlib sample
//! data holds a 3″ grid over the Jacksboro fault in Tennessee (236–1076 m);
//! the test writes it as an ASCII grid, GDAL makes a DEFLATE GeoTIFF of
//! it, the service stores it and plans on it. Coverage is checked from
//! outside: heights from the ASCII grid's own triangles, ENU positions by
//! map_3d, visibility by a ray march in geodetic coordinates, each visible
//! point's line of sight against each stare's frustum from its angles.

use super::terrain_plan::in_frustum;
use map_3d::{Ellipsoid, enu2geodetic, geodetic2enu};
use reqwest::StatusCode;
use serde_json::{Value, json};
use std::process::Command;
use stepstare::geometry::Camera;
use stepstare::planner::Equipment;

const NPZ: &str = "/usr/share/matplotlib/mpl-data/sample_data/jacksboro_fault_dem.npz";

/// Writes the `.npz` as an ESRI ASCII grid (Python's standard library;
/// the script is shared with `.ci/run`'s reproduction).
const TO_ASCII: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/terrain/npz_to_ascii.py");

/// The ASCII grid: its samples (rows from the north) and georeference.
struct Ascii {
    cols: usize,
    rows: usize,
    west: f64,
    south: f64,
    cell: f64,
    z: Vec<f64>,
}

impl Ascii {
    fn read(text: &str) -> Ascii {
        let mut lines = text.lines();
        let mut head = |key: &str| -> f64 {
            let l = lines.next().unwrap();
            assert!(l.starts_with(key), "{l}");
            l.split_whitespace().nth(1).unwrap().parse().unwrap()
        };
        let (cols, rows) = (head("ncols") as usize, head("nrows") as usize);
        let (west, south, cell) = (head("xllcorner"), head("yllcorner"), head("cellsize"));
        let z: Vec<f64> = lines.flat_map(|l| l.split_whitespace().map(|v| v.parse::<f64>().unwrap())).collect();
        assert_eq!(z.len(), rows * cols);
        Ascii { cols, rows, west, south, cell, z }
    }

    /// Height at `(lon, lat)` on the triangles between pixel centres, split
    /// south-west to north-east.
    fn height(&self, lon: f64, lat: f64) -> f64 {
        let u = (lon - self.west) / self.cell - 0.5;
        let v = (lat - self.south) / self.cell - 0.5; // rows from the south
        let (i, j) = ((u.floor() as usize).min(self.cols - 2), (v.floor() as usize).min(self.rows - 2));
        let (a, b) = (u - i as f64, v - j as f64);
        let z = |di: usize, dj: usize| self.z[(self.rows - 1 - (j + dj)) * self.cols + i + di];
        if a >= b {
            z(0, 0) + a * (z(1, 0) - z(0, 0)) + b * (z(1, 1) - z(1, 0))
        } else {
            z(0, 0) + b * (z(0, 1) - z(0, 0)) + a * (z(1, 1) - z(0, 1))
        }
    }
}

struct Frame {
    lon0: f64,
    lat0: f64,
}

impl Frame {
    fn enu(&self, lon: f64, lat: f64, h: f64) -> [f64; 3] {
        let (e, n, u) =
            geodetic2enu(lat.to_radians(), lon.to_radians(), h, self.lat0.to_radians(), self.lon0.to_radians(), 0.0, Ellipsoid::WGS84);
        [e, n, u]
    }
    fn geo(&self, q: [f64; 3]) -> (f64, f64, f64) {
        let (lat, lon, h) = enu2geodetic(q[0], q[1], q[2], self.lat0.to_radians(), self.lon0.to_radians(), 0.0, Ellipsoid::WGS84);
        (lon.to_degrees(), lat.to_degrees(), h)
    }
}

/// Whether the segment from `c` to `p` (ENU) passes more than 0.5 m below
/// the surface, marched every 2 m where it is below the highest sample.
fn hidden(dem: &Ascii, f: &Frame, c: [f64; 3], p: [f64; 3]) -> bool {
    let len = ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt();
    let steps = (len / 2.0).ceil() as usize;
    (1..steps).any(|k| {
        let t = k as f64 / steps as f64;
        let q = [c[0] + t * (p[0] - c[0]), c[1] + t * (p[1] - c[1]), c[2] + t * (p[2] - c[2])];
        if q[2] > 1100.0 {
            return false;
        }
        let (lon, lat, h) = f.geo(q);
        dem.height(lon, lat) - h > 0.5
    })
}

fn request(roi: &[[f64; 2]], extra: Value, terrain: &str) -> Value {
    let mut coords: Vec<Value> = roi.iter().map(|p| json!(p)).collect();
    coords.push(json!(roi[0]));
    let mut body = json!({
        "profile": {"camera": crate::common::camera()},
        "platform": {"altitude_amsl_m": 3000.0, "heading_deg": 45.0, "position_wgs84": [-84.30, 36.52]},
        "roi": {"type": "geojson", "geometry": {"type": "Polygon", "coordinates": [coords]}},
        "terrain": {"type": "dem", "terrain_id": terrain},
        "method": "ahg", "path": "tour", "include_footprints": true
    });
    for (k, v) in extra.as_object().unwrap() {
        body[k] = v.clone();
    }
    body
}

#[tokio::test]
#[ignore = "needs GDAL's tools and Debian's python-matplotlib-data (apt-get install gdal-bin python-matplotlib-data)"]
async fn plans_on_the_jacksboro_dem_cover_every_visible_point() {
    let dir = std::env::temp_dir().join(format!("stepstare-jacksboro-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (asc, tif) = (dir.join("jacksboro.asc"), dir.join("jacksboro.tif"));
    let py = Command::new("python3").args([TO_ASCII, NPZ, asc.to_str().unwrap()]).output().unwrap();
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    crate::common::gdal(
        "gdal_translate",
        &[
            "-q",
            "-a_srs",
            "EPSG:4326",
            "-ot",
            "Int16",
            "-co",
            "COMPRESS=DEFLATE",
            "-co",
            "TILED=YES",
            asc.to_str().unwrap(),
            tif.to_str().unwrap(),
        ],
    );
    let dem = Ascii::read(&std::fs::read_to_string(&asc).unwrap());
    let db = format!("sqlite://{}", dir.join("store.db").display());
    let (mut server, base) = crate::common::start_binary_env(&db, &[], &[]);
    let client = reqwest::Client::new();
    let r = crate::common::post_terrain(&client, &base, &tif).await;
    assert_eq!(r.status(), StatusCode::CREATED);
    let t: Value = r.json().await.unwrap();
    assert_eq!(t["height_range_m"], json!([236.0, 1076.0]));
    let id = t["id"].as_str().unwrap().to_string();
    let plan = |body: Value| client.post(format!("{base}/v1/plans")).json(&body).send();

    // About 2 km square, 4–6 km north-east of the platform, over the ridges.
    let roi = [[-84.262, 36.548], [-84.240, 36.548], [-84.240, 36.566], [-84.262, 36.566]];
    let r = plan(request(&roi, json!({}), &id)).await.unwrap();
    assert_eq!(r.status(), StatusCode::OK, "{}", r.text().await.unwrap());
    let answer: Value = r.json().await.unwrap();
    let m = &answer["metrics"];
    assert!(m["coverage_rate"].as_f64().unwrap() >= 1.0 - 1e-9, "{m}");
    let occluded = m["occluded_fraction"].as_f64().unwrap();
    assert!(m["max_gsd_m"].as_f64().unwrap() > 0.0);
    let cells = answer["cells"].as_array().unwrap();
    for c in cells {
        let a = c["aim_wgs84"].as_array().unwrap();
        let (lon, lat, h) = (a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap());
        assert!((h - dem.height(lon, lat)).abs() < 1e-3, "aim {a:?} is not on the ground ({})", dem.height(lon, lat));
        assert_eq!(c["footprint_terrain_m"].as_array().unwrap().len(), 32);
    }

    // From outside: every visible point at a third of the DEM spacing lies
    // in some stare's frustum.
    let f = Frame { lon0: -84.30, lat0: 36.52 };
    let camera = [0.0, 0.0, 3000.0];
    let eq = Equipment::camera(Camera::table1());
    let heading = 45f64.to_radians();
    let angles: Vec<(f64, f64)> =
        cells.iter().map(|c| (c["pitch_deg"].as_f64().unwrap().to_radians(), c["roll_deg"].as_f64().unwrap().to_radians())).collect();
    let step = dem.cell / 3.0;
    let (mut seen, mut hid, mut missed) = (0usize, 0usize, Vec::new());
    let (nx, ny) = (((roi[1][0] - roi[0][0]) / step) as usize, ((roi[2][1] - roi[1][1]) / step) as usize);
    for j in 0..=ny {
        for i in 0..=nx {
            let (lon, lat) = (roi[0][0] + i as f64 * step, roi[0][1] + j as f64 * step);
            let p = f.enu(lon, lat, dem.height(lon, lat));
            if hidden(&dem, &f, camera, p) {
                hid += 1;
                continue;
            }
            seen += 1;
            if !angles.iter().any(|&(pitch, roll)| in_frustum(&eq, heading, pitch, roll, camera, p, 1e-5)) {
                missed.push((lon, lat));
            }
        }
    }
    assert!(missed.is_empty(), "{} of {seen} visible points outside every frustum: {:?}", missed.len(), &missed[..missed.len().min(5)]);
    let marched = hid as f64 / (hid + seen) as f64;
    assert!((occluded - marched).abs() < 0.02, "occluded_fraction {occluded} vs {marched} by ray march");
    eprintln!("jacksboro: {} cells, occluded {occluded:.4} (march {marched:.4}), {seen} visible points checked", cells.len());

    // A moving platform: every ROI point, hidden or not, lies in the
    // frustum of some stare seen from the camera where that stare is taken.
    let v = [60.0, 20.0];
    let moving = json!({"platform": {"altitude_amsl_m": 3000.0, "heading_deg": 45.0, "position_wgs84": [-84.30, 36.52], "velocity_m_s": v},
        "profile": {"camera": crate::common::camera(), "gimbal": {"max_rate_deg_s": [60.0, 90.0], "settle_s": 0.05}}});
    let r = plan(request(&roi, moving, &id)).await.unwrap();
    assert_eq!(r.status(), StatusCode::OK, "{}", r.text().await.unwrap());
    let answer: Value = r.json().await.unwrap();
    let stares: Vec<(f64, f64, [f64; 3])> = answer["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let p = &c["platform_m"];
            (
                c["pitch_deg"].as_f64().unwrap().to_radians(),
                c["roll_deg"].as_f64().unwrap().to_radians(),
                [p[0].as_f64().unwrap(), p[1].as_f64().unwrap(), 3000.0],
            )
        })
        .collect();
    assert!(stares.iter().any(|s| s.2[0] > 50.0), "the platform moves during the scan");
    let mut outside = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let (lon, lat) = (roi[0][0] + i as f64 * step, roi[0][1] + j as f64 * step);
            let p = f.enu(lon, lat, dem.height(lon, lat));
            if !stares.iter().any(|&(pitch, roll, c)| in_frustum(&eq, heading, pitch, roll, c, p, 1e-5)) {
                outside.push((lon, lat));
            }
        }
    }
    assert!(outside.is_empty(), "moving: {} points outside every frustum: {:?}", outside.len(), &outside[..outside.len().min(5)]);
    eprintln!("jacksboro moving at {v:?}: {} cells, {} ms", stares.len(), answer["metrics"]["total_time_us"].as_f64().unwrap() / 1e3);

    // The GeoJSON answer: footprints sampled on the DEM's own surface, the
    // hidden parts last; the mission points at each aim point's height.
    let r = plan(request(&roi, json!({"format": "geojson"}), &id)).await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let fc: Value = r.json().await.unwrap();
    let features = fc["features"].as_array().unwrap();
    assert_eq!(features.last().unwrap()["properties"]["role"], "occluded");
    for f in &features[1..=cells.len()] {
        for p in f["geometry"]["coordinates"][0].as_array().unwrap() {
            let (lon, lat, h) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap(), p[2].as_f64().unwrap());
            assert!((h - dem.height(lon, lat)).abs() < 1e-2, "footprint point {p} is off the ground ({})", dem.height(lon, lat));
        }
    }
    let r = plan(request(&roi, json!({"format": "qgc_plan"}), &id)).await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let mission: Value = r.json().await.unwrap();
    let aims: Vec<f64> = cells.iter().map(|c| c["aim_wgs84"][2].as_f64().unwrap()).collect();
    for item in mission["mission"]["items"].as_array().unwrap().iter().filter(|i| i["command"] == 195) {
        assert_eq!(item["frame"], 0);
        let h = item["params"][6].as_f64().unwrap();
        assert!(aims.iter().any(|&a| (a - h).abs() < 1e-9), "ROI location at {h} m, no aim's height");
    }

    // Refusals, each on its field.
    let problem = |v: Value, status: StatusCode, field: &str| {
        let plan = &plan;
        let field = field.to_string();
        async move {
            let r = plan(v).await.unwrap();
            assert_eq!(r.status(), status);
            let p: Value = r.json().await.unwrap();
            assert!(
                p["errors"].as_array().is_some_and(|e| e.iter().any(|e| e["field"] == field.as_str()))
                    || p["detail"].as_str().is_some_and(|d| d.contains(&field)),
                "{field}: {p}"
            );
        }
    };
    let mut both = request(&roi, json!({}), &id);
    both["platform"]["altitude_m"] = json!(2000.0);
    problem(both, StatusCode::UNPROCESSABLE_ENTITY, "platform.altitude_amsl_m").await;
    let mut neither = request(&roi, json!({}), &id);
    neither["platform"].as_object_mut().unwrap().remove("altitude_amsl_m");
    problem(neither, StatusCode::UNPROCESSABLE_ENTITY, "platform.altitude_m").await;
    let mut low = request(&roi, json!({}), &id);
    low["platform"]["altitude_amsl_m"] = json!(700.0);
    problem(low, StatusCode::UNPROCESSABLE_ENTITY, "platform.altitude_amsl_m").await;
    let off = [[-84.5, 36.5], [-84.45, 36.5], [-84.45, 36.55]];
    problem(request(&off, json!({}), &id), StatusCode::UNPROCESSABLE_ENTITY, "roi").await;
    problem(request(&roi, json!({"method": "pso"}), &id), StatusCode::UNPROCESSABLE_ENTITY, "terrain").await;
    problem(request(&roi, json!({}), "no-such-terrain"), StatusCode::NOT_FOUND, "terrain.terrain_id").await;
    let mut metric = request(&roi, json!({}), &id);
    metric["platform"] = json!({"altitude_amsl_m": 3000.0, "position_m": [0.0, 0.0]});
    metric["roi"] = json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 500.0});
    problem(metric, StatusCode::UNPROCESSABLE_ENTITY, "platform.position_wgs84").await;
    // Deleting the terrain forgets its grid: a plan on it is then a 404.
    let r = client.delete(format!("{base}/v1/terrains/{id}")).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::NO_CONTENT);
    problem(request(&roi, json!({}), &id), StatusCode::NOT_FOUND, "terrain.terrain_id").await;
    server.kill().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}
