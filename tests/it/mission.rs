//! QGroundControl `.plan` export: the file read back with the rules of
//! MAVSDK's `MissionImport` (mission_raw plugin), every ROI location mapped
//! back to its cell's line-of-sight ground point, the delays adding up to
//! the scan time; and the service's answers and refusals.

use crate::common::{camera, plan_body, problem, spawn_app};
use reqwest::StatusCode;
use serde_json::{Value, json};
use stepstare::api::dto::OutputFormat;
use stepstare::api::render::{json::response, render};
use stepstare::api::{Output, PlanResponse};
use stepstare::geometry::{LocalPlane, Platform};

fn request(velocity: [f64; 2], pointing: &str) -> Value {
    let mut cam = camera();
    cam["exposure_s"] = json!(0.01);
    json!({"profile": {"camera": cam, "gimbal": {"max_rate_deg_s": [60.0, 60.0], "max_accel_deg_s2": [200.0, 200.0], "settle_s": 0.02}},
           "platform": {"altitude_m": 5000.0, "heading_deg": 20.0, "position_wgs84": [7.75, 46.0], "velocity_m_s": velocity},
           "roi": {"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0},
           "path": "tour", "format": "qgc_plan", "mission": {"pointing": pointing}})
}

/// A still platform 3000 m above the datum over an inline grid of hills
/// (heights 150–350 m), exported with absolute heights.
fn on_hills() -> Value {
    let rows: Vec<Vec<f64>> =
        (0..41).map(|j| (0..41).map(|i| 250.0 + 100.0 * (i as f64 / 6.0).sin() * (j as f64 / 5.0).cos()).collect()).collect();
    let mut req = request([0.0, 0.0], "roi_location");
    req["platform"] = json!({"altitude_amsl_m": 3000.0, "heading_deg": 20.0, "position_wgs84": [7.75, 46.0]});
    req["terrain"] = json!({"type": "grid", "origin_m": [-500.0, -1500.0], "spacing_m": [75.0, 75.0], "heights_m": rows});
    req
}

/// `(file, the plan answer of the same request)`.
fn export(req: &Value) -> (Value, PlanResponse) {
    let (planned, out) = plan_body(req).unwrap();
    assert_eq!(out.format, OutputFormat::QgcPlan);
    let file: Value = serde_json::from_str(&render(&planned, &out).unwrap().body).unwrap();
    (file, response(&planned, &Output { format: OutputFormat::Json, ..out }).unwrap())
}

/// The checks of MAVSDK's `MissionImport::parse_json` for a QGC plan.
fn check_like_mavsdk(file: &Value) -> Vec<Value> {
    assert_eq!(file["fileType"], "Plan");
    assert_eq!(file["version"], 1);
    assert!(file["groundStation"].is_string());
    for section in ["geoFence", "rallyPoints"] {
        assert_eq!(file[section]["version"], 2, "{section} must be present with version 2");
    }
    let m = &file["mission"];
    assert_eq!(m["version"], 2);
    for key in ["firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed"] {
        assert!(m[key].is_number(), "mission.{key}");
    }
    let home = m["plannedHomePosition"].as_array().expect("plannedHomePosition");
    assert!(home.len() == 3 && home.iter().all(Value::is_number));
    let items = m["items"].as_array().expect("mission.items").clone();
    let known = [16, 112, 195, 197, 205, 2000];
    for (i, it) in items.iter().enumerate() {
        assert_eq!(it["type"], "SimpleItem", "item {i}");
        assert!(it["autoContinue"].is_boolean(), "item {i}");
        assert_eq!(it["doJumpId"], i + 1);
        let command = it["command"].as_u64().unwrap_or_else(|| panic!("item {i}: command"));
        assert!(known.contains(&command), "item {i}: command {command}");
        let frame = it["frame"].as_u64().unwrap_or_else(|| panic!("item {i}: frame"));
        assert!(frame == 2 || frame == 3, "item {i}: frame {frame}");
        let params = it["params"].as_array().unwrap_or_else(|| panic!("item {i}: params"));
        assert_eq!(params.len(), 7, "item {i}");
        assert!(params.iter().all(|p| p.is_null() || p.as_f64().is_some_and(f64::is_finite)), "item {i}: {params:?}");
    }
    items
}

#[test]
fn exports_read_back_like_mavsdk_and_point_where_the_plan_looks() {
    let plane = LocalPlane::new([7.75, 46.0]).unwrap();
    for velocity in [[0.0, 0.0], [20.5, 56.4]] {
        for pointing in ["roi_location", "mount_control"] {
            let (file, answer) = export(&request(velocity, pointing));
            let items = check_like_mavsdk(&file);
            let commands: Vec<u64> = items.iter().map(|i| i["command"].as_u64().unwrap()).collect();
            let n = answer.cells.len();
            let pointing_cmd = if pointing == "roi_location" { 195 } else { 205 };
            assert_eq!(commands[0], 16, "starts at a waypoint");
            assert_eq!(*commands.last().unwrap(), 197, "ends with DO_SET_ROI_NONE");
            assert_eq!(commands.iter().filter(|&&c| c == pointing_cmd).count(), n);
            assert_eq!(commands.iter().filter(|&&c| c == 2000).count(), n);
            assert_eq!(commands.iter().filter(|&&c| c == 16).count(), if velocity == [0.0, 0.0] { 1 } else { 2 });
            // Each stare: point, wait for the step and settling, capture (the
            // first stare needs no wait: the schedule starts settled on it).
            let captures: Vec<usize> = (0..commands.len()).filter(|&j| commands[j] == 2000).collect();
            for (k, &c) in captures.iter().enumerate() {
                if k == 0 {
                    assert_eq!(commands[c - 1], pointing_cmd);
                } else {
                    assert_eq!((commands[c - 2], commands[c - 1]), (pointing_cmd, 112), "stare {k}");
                }
            }
            // The delays add up to the schedule's scan time.
            let delays: f64 = items.iter().filter(|i| i["command"] == 112).map(|i| i["params"][0].as_f64().unwrap()).sum();
            assert!((delays - answer.metrics.scan_time_s.unwrap()).abs() < 1e-9, "{delays} vs {:?}", answer.metrics.scan_time_s);
            if pointing == "roi_location" {
                // Each ROI location maps back to its cell's line-of-sight ground
                // point, seen from where the platform is at that stare.
                let order = answer.path.as_ref().unwrap().order.clone();
                let rois: Vec<&Value> = items.iter().filter(|i| i["command"] == 195).collect();
                for (roi, &i) in rois.iter().zip(&order) {
                    let c = &answer.cells[i];
                    let pf = Platform { position: c.platform_m.unwrap(), altitude: 5000.0, heading: 20f64.to_radians() };
                    let want = pf.to_world(pf.sphere_to_local(c.pitch_deg.to_radians(), c.roll_deg.unwrap().to_radians()).unwrap());
                    let got = plane.to_local([roi["params"][5].as_f64().unwrap(), roi["params"][4].as_f64().unwrap()]);
                    assert!((got[0] - want[0]).hypot(got[1] - want[1]) < 0.5, "cell {i}: {got:?} vs {want:?}");
                }
            }
        }
    }
}

#[tokio::test]
async fn the_service_answers_a_plan_file_and_refuses_without_wgs84() {
    let app = spawn_app().await;
    let r = app.post("/v1/plans", &request([0.0, 0.0], "roi_location")).await;
    assert_eq!(r.status(), StatusCode::OK);
    assert_eq!(r.headers()["content-type"], "application/json");
    let file: Value = r.json().await.unwrap();
    check_like_mavsdk(&file);
    let mut metric = request([0.0, 0.0], "roi_location");
    metric["platform"].as_object_mut().unwrap().remove("position_wgs84");
    let v = problem(app.post("/v1/plans", &metric).await, 422).await;
    assert_eq!(v["errors"][0]["field"], "platform.position_wgs84");
    let mut bad = request([0.0, 0.0], "roi_location");
    bad["mission"] = json!({"pointing": "pan_tilt"});
    let v = problem(app.post("/v1/plans", &bad).await, 422).await;
    assert!(v["errors"][0]["field"].as_str().unwrap().starts_with("mission"), "{v}");
}

/// A real reader: MAVSDK-Python's native binding imports the exported file
/// with MAVSDK's own `MissionImport` (see tests/mavsdk/import_plan.py), and
/// gets the same commands in the same order.
#[test]
#[ignore = "needs python3 with mavsdk and pymavlink (pip install mavsdk pymavlink; .ci/run installs them)"]
fn mavsdk_imports_the_exported_file() {
    let mut pan_tilt = request([0.0, 0.0], "gimbal_manager");
    pan_tilt["profile"]["gimbal"]["kind"] = json!("yaw_pitch");
    let cases = [
        ("still", request([0.0, 0.0], "roi_location")),
        ("moving", request([20.5, 56.4], "mount_control")),
        ("terrain", on_hills()),
        ("pan-tilt", pan_tilt),
    ];
    for (name, req) in cases {
        let (file, _) = export(&req);
        let path = std::env::temp_dir().join(format!("stepstare-{}-{name}.plan", std::process::id()));
        std::fs::write(&path, file.to_string()).unwrap();
        let port = std::net::UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/mavsdk/import_plan.py");
        let out = std::process::Command::new("python3").args([script, path.to_str().unwrap(), &port.to_string()]).output().unwrap();
        let _ = std::fs::remove_file(&path);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let stdout = String::from_utf8_lossy(&out.stdout);
        let line = stdout.lines().rev().find(|l| l.starts_with('{')).expect("the script prints its result");
        let got: Value = serde_json::from_str(line).unwrap();
        let theirs: Vec<u64> = got["items"].as_array().unwrap().iter().map(|i| i["command"].as_u64().unwrap()).collect();
        let ours: Vec<u64> = file["mission"]["items"].as_array().unwrap().iter().map(|i| i["command"].as_u64().unwrap()).collect();
        assert_eq!(theirs, ours, "{name}");
        let frames = |items: &Value| -> Vec<u64> { items.as_array().unwrap().iter().map(|i| i["frame"].as_u64().unwrap()).collect() };
        assert_eq!(frames(&got["items"]), frames(&file["mission"]["items"]), "{name}: the frames survive the import");
    }
}
