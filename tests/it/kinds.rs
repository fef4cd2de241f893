//! Gimbal kinds beyond the paper's roll–pitch: every answer's angles turned
//! back into a camera with the kind's own formulas (docs/geometry.md,
//! "Gimbal kinematics", written out again here), its footprint projected
//! here and the ROI's coverage measured by exact clipping (geo's boolean
//! operations) of those footprints, not the planner's.

use crate::common::{plan_body, problem, spawn_app};
use geo::{Area, BooleanOps, MultiPolygon};
use nalgebra::{Matrix3, Vector3};
use serde_json::{Value, json};
use stepstare::api::dto::OutputFormat;
use stepstare::api::render::{json::response, render};
use stepstare::api::{Output, PlanResponse};
use stepstare::dataset::generate;
use stepstare::geometry::{Roi, RoiShape, mount_rotation, ring, roi_polygon, validate_roi};

/// `R_y(a)` of docs/geometry.md.
fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// `R_x(a)` of docs/geometry.md.
fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c)
}

/// The camera `(c_x, c_y, c_z)` of a cell of the answer, by its kind.
pub(crate) fn camera_of(kind: &str, cell: &Value) -> [Vector3<f64>; 3] {
    let a = |k: &str| cell[k].as_f64().unwrap_or_else(|| panic!("{k} in {cell}")).to_radians();
    match kind {
        "roll_pitch" | "pitch_roll" => {
            let r = if kind == "roll_pitch" { rx(a("roll_deg")) * ry(a("pitch_deg")) } else { ry(a("pitch_deg")) * rx(a("roll_deg")) };
            [r * Vector3::y(), r * Vector3::x(), r * Vector3::z()]
        }
        "yaw_pitch" => {
            let (t, p) = (a("pitch_deg"), a("yaw_deg"));
            let c_z = Vector3::new(t.cos() * p.cos(), t.cos() * p.sin(), -t.sin());
            let c_x = Vector3::new(-p.sin(), p.cos(), 0.0);
            [c_x, c_x.cross(&c_z), c_z]
        }
        other => panic!("no kind {other}"),
    }
}

/// The Table 1 camera's footprint in world metres for a platform at the
/// origin, 5000 m up, with `heading_deg`.
fn footprint(axes: &[Vector3<f64>; 3], heading_deg: f64) -> Vec<[f64; 2]> {
    let (f, hx, hy, h) = (0.050, 640.0 * 12e-6 / 2.0, 480.0 * 12e-6 / 2.0, 5000.0);
    let [c_x, c_y, c_z] = axes;
    let (s, c) = heading_deg.to_radians().sin_cos();
    [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)]
        .iter()
        .map(|&(u, v)| {
            let d = f * c_z + u * hx * c_x + v * hy * c_y;
            assert!(d.z > 1e-6, "a corner above the horizon");
            let (fwd, right) = (d.x * h / d.z, d.y * h / d.z);
            [fwd * s + right * c, fwd * c - right * s]
        })
        .collect()
}

/// The share of `roi` outside the union of `footprints`, by exact clipping.
fn uncovered(roi: &Roi, footprints: &[Vec<[f64; 2]>]) -> f64 {
    let area = roi_polygon(roi).unsigned_area();
    let mut union = MultiPolygon::new(vec![]);
    for fp in footprints {
        union = union.union(&MultiPolygon::new(vec![ring(fp.iter().copied())]));
    }
    roi_polygon(roi).difference(&union).unsigned_area() / area
}

/// A dataset ROI as a request spells it.
fn roi_json(roi: &RoiShape) -> Value {
    match roi {
        RoiShape::Circle { center, radius } => json!({"type": "circle", "center_m": center, "radius_m": radius}),
        RoiShape::Polygon { vertices, holes } => json!({"type": "polygon", "vertices_m": vertices, "holes_m": holes}),
        RoiShape::MultiPolygon { polygons } => json!({"type": "multipolygon", "polygons": polygons.iter()
            .map(|p| json!({"vertices_m": p.vertices, "holes_m": p.holes})).collect::<Vec<_>>()}),
    }
}

fn request(kind: &str, roi: Value, gimbal: Value) -> Value {
    let mut g = gimbal;
    g["kind"] = json!(kind);
    json!({"profile": {"camera": crate::common::camera(), "gimbal": g, "resolution_threshold_m": 2.0},
           "platform": {"altitude_m": 5000.0, "heading_deg": 20.0, "position_m": [0.0, 0.0]},
           "roi": roi, "path": "tour", "include_footprints": true})
}

fn answer(body: &Value) -> (PlanResponse, Value) {
    let (planned, out) = plan_body(body).unwrap_or_else(|e| panic!("{e:?}"));
    let ans = response(&planned, &out).unwrap();
    let v = serde_json::to_value(&ans).unwrap();
    (ans, v)
}

#[test]
fn pitch_roll_plans_cover_the_reproduction_rois_with_their_own_footprints() {
    let data = generate(5, 2).expect("the dataset fills");
    let (mut rp_cells, mut pr_cells) = (0, 0);
    for s in &data {
        let roi = roi_json(&s.roi);
        let limits = json!({"pitch_limits_deg": [-75.0, 70.0], "roll_limits_deg": [-80.0, 85.0]});
        let (_, v) = answer(&request("pitch_roll", roi.clone(), limits));
        let cells = v["cells"].as_array().unwrap();
        let mut fps = Vec::new();
        for c in cells {
            assert!(c.get("yaw_deg").is_none());
            let (p, r) = (c["pitch_deg"].as_f64().unwrap(), c["roll_deg"].as_f64().unwrap());
            assert!((-75.0..=70.0).contains(&p) && (-80.0..=85.0).contains(&r), "#{}: {c}", s.id);
            let fp = footprint(&camera_of("pitch_roll", c), 20.0);
            // The answer's footprint is the one these angles give.
            let given: Vec<[f64; 2]> = serde_json::from_value(c["footprint_m"].clone()).unwrap();
            for a in &fp {
                assert!(given.iter().any(|b| (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-6), "#{}: {a:?} not in {given:?}", s.id);
            }
            let shoelace: f64 = (0..4).map(|k| given[k][0] * given[(k + 1) % 4][1] - given[(k + 1) % 4][0] * given[k][1]).sum();
            assert!(shoelace > 0.0, "#{}: the footprint runs clockwise", s.id);
            fps.push(fp);
        }
        let roi = validate_roi(&s.roi).unwrap();
        let gap = uncovered(&roi, &fps);
        assert!(gap <= 1e-9, "#{}: {gap} of the ROI uncovered", s.id);
        pr_cells += cells.len();
        rp_cells += s.ahg_cells;
    }
    // Transposing the sensor costs little on these ROIs (docs/results.md has the figures).
    let ratio = pr_cells as f64 / rp_cells as f64;
    eprintln!("pitch_roll: {pr_cells} cells, roll_pitch {rp_cells}: {ratio:.3} ×");
    assert!(ratio < 1.25, "pitch_roll needs {ratio} × the cells of roll_pitch");
}

/// Each reproduction ROI's `roll_pitch` plan with every stare aimed along
/// its line of sight by a gimbal of `kind` (`angles` gives that kind's
/// angles for a line of sight): how many plans leave gaps, the mean
/// coverage, and the plans.
fn flown_on(kind: &str, angles: fn(&Vector3<f64>) -> Value) -> (usize, f64, usize) {
    let data = generate(5, 1).expect("the dataset fills");
    let (mut gapped, mut mean) = (0, 0.0);
    for s in &data {
        let (_, v) = answer(&request("roll_pitch", roi_json(&s.roi), json!({})));
        let fps: Vec<_> = v["cells"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                let [_, _, los] = camera_of("roll_pitch", c);
                let axes = camera_of(kind, &angles(&los));
                assert!((axes[2] - los).norm() < 1e-12);
                footprint(&axes, 20.0)
            })
            .collect();
        let gap = uncovered(&validate_roi(&s.roi).unwrap(), &fps);
        mean += (1.0 - gap) / data.len() as f64;
        if gap > 1e-6 {
            gapped += 1;
        }
    }
    (gapped, mean, data.len())
}

#[test]
fn a_roll_pitch_plan_flown_on_a_pitch_roll_gimbal_leaves_gaps() {
    // The same lines of sight, the image turned about them: the feature is
    // needed. pitch_roll angles for a line of sight: sin(phi) = y, tan(theta) = x / z.
    let (gapped, _, n) =
        flown_on("pitch_roll", |los| json!({"pitch_deg": los.x.atan2(los.z).to_degrees(), "roll_deg": los.y.asin().to_degrees()}));
    eprintln!("{gapped} of {n} roll_pitch plans leave gaps on a pitch_roll gimbal");
    assert!(gapped * 2 > n, "only {gapped} of {n} plans leave gaps");
}

#[test]
fn mount_control_angles_give_the_pitch_roll_camera() {
    let mut req = request(
        "pitch_roll",
        json!({"type": "circle", "center_m": [2500.0, -1800.0], "radius_m": 900.0}),
        json!({"max_rate_deg_s": [40.0, 60.0]}),
    );
    req["platform"] = json!({"altitude_m": 5000.0, "heading_deg": 20.0, "position_wgs84": [7.75, 46.0]});
    req["format"] = json!("qgc_plan");
    req["mission"] = json!({"pointing": "mount_control"});
    let (planned, out) = plan_body(&req).unwrap();
    let file: Value = serde_json::from_str(&render(&planned, &out).unwrap().body).unwrap();
    let ans = serde_json::to_value(response(&planned, &Output { format: OutputFormat::Json, ..out }).unwrap()).unwrap();
    let cells = ans["cells"].as_array().unwrap();
    let order: Vec<usize> = serde_json::from_value(ans["path"]["order"].clone()).unwrap();
    let mounts: Vec<&Value> = file["mission"]["items"].as_array().unwrap().iter().filter(|i| i["command"] == 205).collect();
    assert_eq!(mounts.len(), cells.len());
    for (m, &i) in mounts.iter().zip(&order) {
        let p = |k: usize| m["params"][k].as_f64().unwrap();
        // MAVLink's mount camera: optical axis x, image right y.
        let r = mount_rotation([p(0), p(1), p(2)]);
        let [c_x, _, c_z] = camera_of("pitch_roll", &cells[i]);
        assert!((r * Vector3::x() - c_z).norm() < 1e-9 && (r * Vector3::y() - c_x).norm() < 1e-9, "cell {i}");
    }
}

#[tokio::test]
async fn kinds_are_stored_with_profiles_and_bad_ones_named() {
    let app = spawn_app().await;
    let c = reqwest::Client::new();
    let body = json!({"name": "pan-tilt", "camera": crate::common::camera(), "gimbal": {"kind": "pitch_roll"}});
    let r = c.post(app.url("/v1/profiles")).json(&body).send().await.unwrap();
    assert_eq!(r.status(), 201);
    let made: Value = r.json().await.unwrap();
    let got: Value = c.get(app.url(&format!("/v1/profiles/{}", made["id"].as_str().unwrap()))).send().await.unwrap().json().await.unwrap();
    assert_eq!(got["gimbal"]["kind"], "pitch_roll");
    let bad = json!({"name": "x", "camera": crate::common::camera(), "gimbal": {"kind": "roll_yaw"}});
    let r = c.post(app.url("/v1/profiles")).json(&bad).send().await.unwrap();
    let p = problem(r, 422).await;
    assert!(p.to_string().contains("gimbal.kind"), "{p}");
    // A pitch–roll gimbal's limits are refused by their own names.
    let mut req = request("pitch_roll", json!({"type": "circle", "center_m": [0.0, -4000.0], "radius_m": 900.0}), json!({}));
    req["profile"]["gimbal"]["pitch_limits_deg"] = json!([-20.0, 20.0]);
    let r = c.post(app.url("/v1/plans")).json(&req).send().await.unwrap();
    let p = problem(r, 422).await;
    let text = p.to_string();
    assert!(text.contains("pitch") && text.contains("[-20.000, 20.000]"), "{p}");
}

#[test]
fn yaw_pitch_plans_cover_the_reproduction_rois_with_their_own_footprints() {
    let data = generate(5, 2).expect("the dataset fills");
    let (mut rp_cells, mut yp_cells) = (0, 0);
    let mut worst: f64 = 0.0;
    for s in &data {
        let roi = roi_json(&s.roi);
        let (_, v) = answer(&request("yaw_pitch", roi, json!({})));
        let cells = v["cells"].as_array().unwrap();
        let mut fps = Vec::new();
        for c in cells {
            assert!(c.get("roll_deg").is_none(), "{c}");
            let fp = footprint(&camera_of("yaw_pitch", c), 20.0);
            let given: Vec<[f64; 2]> = serde_json::from_value(c["footprint_m"].clone()).unwrap();
            for a in &fp {
                assert!(given.iter().any(|b| (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-6), "#{}: {a:?} not in {given:?}", s.id);
            }
            fps.push(fp);
        }
        let gap = uncovered(&validate_roi(&s.roi).unwrap(), &fps);
        assert!(gap <= 1e-9, "#{}: {gap} of the ROI uncovered", s.id);
        yp_cells += cells.len();
        rp_cells += s.ahg_cells;
        worst = worst.max(cells.len() as f64 / s.ahg_cells as f64);
    }
    let ratio = yp_cells as f64 / rp_cells as f64;
    eprintln!("yaw_pitch: {yp_cells} cells, roll_pitch {rp_cells}: {ratio:.3} × (worst {worst:.2} ×)");
    // The target (≤ 1.10 × on average) is measured in docs/results.md; this
    // catches a planner gone astray.
    assert!(ratio < 1.2 && worst < 2.0, "yaw_pitch needs {ratio} × the cells of roll_pitch, {worst} × at worst");
}

/// The Table 1 camera's frustum holds the body-frame direction `d`, within
/// 1e-5 rad.
pub(crate) fn in_frustum(axes: &[Vector3<f64>; 3], d: &Vector3<f64>) -> bool {
    let (f, hx, hy): (f64, f64, f64) = (0.050, 640.0 * 12e-6 / 2.0, 480.0 * 12e-6 / 2.0);
    let [c_x, c_y, c_z] = axes;
    let z = d.dot(c_z);
    z > 0.0 && (d.dot(c_x) / z).atan().abs() <= (hx / f).atan() + 1e-5 && (d.dot(c_y) / z).atan().abs() <= (hy / f).atan() + 1e-5
}

#[test]
fn every_ground_sample_of_a_yaw_pitch_region_lies_in_some_frustum() {
    // Independent of footprints and clipping: sample each region on a grid,
    // turn every sample into its line of sight in the body frame and look
    // for a stare whose frustum (from the kind's own rotation) holds it.
    let regions = stepstare::dataset::regions::generate(17, 3);
    let heading: f64 = 20.0;
    let (sh, ch) = heading.to_radians().sin_cos();
    for (i, (family, shape)) in regions.iter().enumerate() {
        let (_, v) = answer(&request("yaw_pitch", roi_json(shape), json!({})));
        let stares: Vec<[Vector3<f64>; 3]> = v["cells"].as_array().unwrap().iter().map(|c| camera_of("yaw_pitch", c)).collect();
        let roi = validate_roi(shape).unwrap();
        let poly = roi_polygon(&roi);
        let bb = geo::BoundingRect::bounding_rect(&poly).unwrap();
        let mut seen = 0;
        for a in 0..=60 {
            for b in 0..=60 {
                let p = geo::Point::new(bb.min().x + bb.width() * f64::from(a) / 60.0, bb.min().y + bb.height() * f64::from(b) / 60.0);
                if !geo::Contains::contains(&poly, &p) {
                    continue;
                }
                // World (east, north) to body (forward, right, down).
                let d = Vector3::new(p.x() * sh + p.y() * ch, p.x() * ch - p.y() * sh, 5000.0);
                assert!(stares.iter().any(|s| in_frustum(s, &d)), "#{i} {family:?}: {p:?} in no frustum");
                seen += 1;
            }
        }
        assert!(seen > 100, "#{i}: {seen} samples");
        let fps: Vec<_> = stares.iter().map(|s| footprint(s, heading)).collect();
        assert!(uncovered(&roi, &fps) <= 1e-9, "#{i} {family:?}");
    }
}

#[test]
fn a_roll_pitch_plan_flown_on_a_pan_tilt_gimbal_leaves_gaps() {
    // The measurement: each roll_pitch stare aimed at its ground
    // point by a yaw_pitch gimbal turns its image about the line of sight.
    let (gapped, mean, n) =
        flown_on("yaw_pitch", |los| json!({"pitch_deg": (-los.z).asin().to_degrees(), "yaw_deg": los.y.atan2(los.x).to_degrees()}));
    eprintln!("{gapped} of {n} roll_pitch plans leave gaps on a yaw_pitch gimbal; mean coverage {mean:.4}");
    assert!(gapped * 2 > n, "only {gapped} of {n} plans leave gaps");
}

#[test]
fn gimbal_manager_angles_aim_where_the_roi_locations_do() {
    let plan = |pointing: &str| {
        let mut req = request("yaw_pitch", json!({"type": "circle", "center_m": [-2500.0, -1800.0], "radius_m": 1200.0}), json!({}));
        req["platform"] = json!({"altitude_m": 5000.0, "heading_deg": 20.0, "position_wgs84": [7.75, 46.0]});
        req["format"] = json!("qgc_plan");
        req["mission"] = json!({"pointing": pointing});
        let (planned, out) = plan_body(&req).unwrap();
        let file: Value = serde_json::from_str(&render(&planned, &out).unwrap().body).unwrap();
        file["mission"]["items"].as_array().unwrap().clone()
    };
    let managed: Vec<Value> = plan("gimbal_manager").into_iter().filter(|i| i["command"] == 1000).collect();
    let located: Vec<Value> = plan("roi_location").into_iter().filter(|i| i["command"] == 195).collect();
    assert!(managed.len() > 3 && managed.len() == located.len());
    let plane = stepstare::geometry::LocalPlane::new([7.75, 46.0]).unwrap();
    let (sh, ch) = 20f64.to_radians().sin_cos();
    for (m, l) in managed.iter().zip(&located) {
        let p = |i: &Value, k: usize| i["params"][k].as_f64().unwrap();
        assert_eq!(p(m, 4), 32.0, "yaw in the vehicle frame");
        assert!(m["params"][2].is_null() && m["params"][3].is_null(), "rates unset");
        let aimed = json!({"pitch_deg": p(m, 0), "yaw_deg": p(m, 1)});
        let [_, _, los] = camera_of("yaw_pitch", &aimed);
        let (fwd, right) = (5000.0 * los.x / los.z, 5000.0 * los.y / los.z);
        let want = [fwd * sh + right * ch, fwd * ch - right * sh];
        let got = plane.to_local([p(l, 5), p(l, 4)]);
        assert!((want[0] - got[0]).hypot(want[1] - got[1]) < 0.5, "{want:?} vs {got:?}");
    }
}

#[tokio::test]
async fn yaw_pitch_refusals_name_their_fields() {
    let app = spawn_app().await;
    let c = reqwest::Client::new();
    let post = |body: Value| c.post(app.url("/v1/plans")).json(&body).send();
    let roi = json!({"type": "circle", "center_m": [0.0, -4000.0], "radius_m": 900.0});
    let cases = [
        (json!({"roll_limits_deg": [-30.0, 30.0]}), None, "profile.gimbal.roll_limits_deg"),
        (json!({"yaw_limits_deg": [10.0, -10.0]}), None, "profile.gimbal.yaw_limits_deg"),
        (json!({"yaw_limits_deg": [-10.0, 10.0]}), None, "roi"),
        (json!({}), Some(("method", json!("pso"))), "profile.gimbal.kind"),
        (json!({}), Some(("mission", json!({"pointing": "gimbal_manager"}))), "mission.pointing"),
    ];
    for (k, (gimbal, extra, field)) in cases.into_iter().enumerate() {
        let kind = if field == "mission.pointing" { "roll_pitch" } else { "yaw_pitch" };
        let mut body = request(kind, roi.clone(), gimbal);
        if let Some((key, v)) = extra {
            body[key] = v;
        }
        let p = problem(post(body).await.unwrap(), 422).await;
        assert!(p.to_string().contains(field), "case {k}: {p}");
    }
    // yaw_limits on a roll/pitch gimbal.
    let body = request("pitch_roll", roi.clone(), json!({"yaw_limits_deg": [-90.0, 90.0]}));
    let p = problem(post(body).await.unwrap(), 422).await;
    assert!(p.to_string().contains("profile.gimbal.yaw_limits_deg"), "{p}");
}

#[test]
fn yaw_pitch_tours_are_exact_across_the_yaw_seam() {
    // An ROI behind the platform: its yaws straddle ±180°, where a tour
    // that did not wrap would turn the long way. Brute force in the test's
    // own wrapped Chebyshev cost.
    let mut req = request("yaw_pitch", json!({"type": "circle", "center_m": [-1300.0, -3600.0], "radius_m": 1100.0}), json!({}));
    req["path"] = json!("tour");
    let (_, v) = answer(&req);
    let cells = v["cells"].as_array().unwrap();
    let n = cells.len();
    assert!((4..=9).contains(&n), "{n} cells");
    let yaws: Vec<f64> = cells.iter().map(|c| c["yaw_deg"].as_f64().unwrap()).collect();
    assert!(yaws.iter().any(|&y| y > 150.0) && yaws.iter().any(|&y| y < -150.0), "{yaws:?}");
    let cost = |a: usize, b: usize| {
        let dp = (cells[a]["pitch_deg"].as_f64().unwrap() - cells[b]["pitch_deg"].as_f64().unwrap()).abs();
        let dy = (yaws[a] - yaws[b]).abs() % 360.0;
        dp.max(dy.min(360.0 - dy))
    };
    let mut best = f64::INFINITY;
    let mut perm: Vec<usize> = (1..n).collect();
    permute(&mut perm, 0, &mut |p| {
        let mut len = cost(0, p[0]) + cost(p[p.len() - 1], 0);
        for w in p.windows(2) {
            len += cost(w[0], w[1]);
        }
        best = best.min(len);
    });
    let got = v["path"]["length_deg"].as_f64().unwrap();
    assert!((got - best).abs() < 1e-9, "tour {got}°, brute force {best}°");
    assert!(got < 90.0, "the tour turned the long way: {got}°");
}

fn permute(p: &mut Vec<usize>, k: usize, f: &mut impl FnMut(&[usize])) {
    if k == p.len() {
        f(p);
        return;
    }
    for i in k..p.len() {
        p.swap(k, i);
        permute(p, k + 1, f);
        p.swap(k, i);
    }
}

/// The cells of a `yaw_pitch` plan of `roi` by `method`, with their
/// footprints from the kind's own formulas.
fn yaw_pitch_plan(roi: &RoiShape, method: &str) -> (usize, Vec<Vec<[f64; 2]>>) {
    let mut body = request("yaw_pitch", roi_json(roi), json!({}));
    body["method"] = json!(method);
    body["path"] = json!("none");
    let (_, v) = answer(&body);
    let cells = v["cells"].as_array().unwrap();
    (cells.len(), cells.iter().map(|c| footprint(&camera_of("yaw_pitch", c), 20.0)).collect())
}

#[test]
fn yaw_pitch_fewest_cells_cover_with_fewer_and_grid_fill_needs_more() {
    let data = generate(5, 1).expect("the dataset fills");
    let (mut ahg, mut fewest, mut grid, mut grid_gaps) = (0, 0, 0, 0);
    for s in &data {
        let roi = validate_roi(&s.roi).unwrap();
        let (n_ahg, _) = yaw_pitch_plan(&s.roi, "ahg");
        let (n_fewest, fps) = yaw_pitch_plan(&s.roi, "fewest_cells");
        let gap = uncovered(&roi, &fps);
        assert!(gap <= 1e-9, "#{}: fewest_cells leaves {gap} of the ROI uncovered", s.id);
        assert!(n_fewest <= n_ahg, "#{}: fewest_cells {n_fewest} > ahg {n_ahg}", s.id);
        let (n_grid, fps) = yaw_pitch_plan(&s.roi, "grid_fill");
        // Every kept footprint meets the ROI with positive area.
        for fp in &fps {
            let overlap = roi_polygon(&roi).intersection(&MultiPolygon::new(vec![ring(fp.iter().copied())])).unsigned_area();
            assert!(overlap > 0.0, "#{}: a grid_fill footprint misses the ROI", s.id);
        }
        grid_gaps += usize::from(uncovered(&roi, &fps) > 1e-9);
        (ahg, fewest, grid) = (ahg + n_ahg, fewest + n_fewest, grid + n_grid);
        assert!(n_ahg <= n_grid, "#{}: ahg {n_ahg} > grid_fill {n_grid}", s.id);
    }
    eprintln!("yaw_pitch over {} ROIs: ahg {ahg}, fewest_cells {fewest}, grid_fill {grid} cells ({grid_gaps} grids with gaps)", data.len());
    assert!(fewest < ahg, "fewest_cells saved nothing: {fewest} against {ahg}");
}

#[test]
fn yaw_pitch_plans_for_a_moving_platform_cover_from_every_stare() {
    let data = generate(5, 1).expect("the dataset fills");
    let gimbal = json!({"max_rate_deg_s": [60.0, 90.0], "max_accel_deg_s2": [200.0, 300.0], "settle_s": 0.02});
    let (mut plans, mut cells, mut still) = (0, 0, 0);
    for s in data.iter().take(8) {
        let roi = validate_roi(&s.roi).unwrap();
        let mut body = request("yaw_pitch", roi_json(&s.roi), gimbal.clone());
        let (_, at_rest) = answer(&body);
        for (speed, dir_deg) in [(30.0, 0.0f64), (70.0, 135.0), (70.0, 250.0)] {
            let (sn, cs) = dir_deg.to_radians().sin_cos();
            let v = [speed * sn, speed * cs];
            body["platform"]["velocity_m_s"] = json!(v);
            let (_, a) = answer(&body);
            let mut fps = Vec::new();
            for c in a["cells"].as_array().unwrap() {
                let (t, p) = (c["time_s"].as_f64().unwrap(), &c["platform_m"]);
                let p = [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()];
                assert!((p[0] - v[0] * t).abs() < 1e-6 && (p[1] - v[1] * t).abs() < 1e-6, "#{}: {c}", s.id);
                // The kind's own footprint from where the platform is at the stare.
                fps.push(footprint(&camera_of("yaw_pitch", c), 20.0).into_iter().map(|q| [q[0] + p[0], q[1] + p[1]]).collect());
            }
            let gap = uncovered(&roi, &fps);
            assert!(gap <= 1e-9, "#{} at {v:?}: {gap} of the ROI uncovered", s.id);
            plans += 1;
            cells += fps.len();
            still += at_rest["cells"].as_array().unwrap().len();
        }
    }
    eprintln!("{plans} moving yaw_pitch plans complete; {:.3} × the cells at rest", cells as f64 / still as f64);
}

#[test]
fn yaw_pitch_plans_on_a_ridge_see_every_visible_point() {
    use crate::terrain_plan::{Grid, ridge, square};
    use stepstare::budget::Budget;
    use stepstare::coverage::Method;
    use stepstare::geometry::{Camera, GimbalKind, Platform};
    use stepstare::planner::{Equipment, Ground, Limits, Request, plan};
    let grid = Grid::new([-500.0, -1500.0], [4000.0, 3000.0], 25.0, ridge);
    let heading: f64 = 20.0;
    let (sh, ch) = heading.to_radians().sin_cos();
    let platform = Platform { position: [0.0, 0.0], altitude: 1.0, heading: heading.to_radians() };
    let equipment = Equipment { kind: GimbalKind::YawPitch, ..Equipment::camera(Camera::table1()) };
    for method in [Method::Ahg, Method::FewestCells] {
        let req = Request {
            method,
            ground: Ground::Terrain(grid.surface()),
            altitude_amsl: Some(3000.0),
            ..Request::new(equipment, platform, square())
        };
        let planned = plan(&req, &Limits::default(), &Budget::unlimited()).unwrap_or_else(|e| panic!("{method:?}: {e}"));
        let facts = planned.terrain.as_ref().unwrap();
        assert!(planned.coverage_rate >= 1.0 - 1e-9, "{method:?}: CR {}", planned.coverage_rate);
        assert!(facts.occluded_fraction > 0.02, "the ridge hides a band: {}", facts.occluded_fraction);
        let stares: Vec<[Vector3<f64>; 3]> = planned
            .coverage
            .cells
            .iter()
            .map(|c| {
                camera_of("yaw_pitch", &json!({"pitch_deg": c.orientation.pitch.to_degrees(), "yaw_deg": c.orientation.roll.to_degrees()}))
            })
            .collect();
        // Every point the camera sees (by a ray march of the test's own)
        // lies in some stare's frustum.
        let c = facts.camera;
        let (mut visible, mut all) = (0, 0);
        for j in 0..=60 {
            for i in 0..=64 {
                let (x, y) = (1200.0 + 25.0 * f64::from(i), -600.0 + 25.0 * f64::from(j));
                let p = [x, y, grid.height(x, y)];
                all += 1;
                if grid.hidden(c, p) {
                    continue;
                }
                let (dx, dy, dz) = (p[0] - c[0], p[1] - c[1], p[2] - c[2]);
                let d = Vector3::new(dx * sh + dy * ch, dx * ch - dy * sh, -dz);
                assert!(stares.iter().any(|s| in_frustum(s, &d)), "{method:?}: {p:?} seen by no stare");
                visible += 1;
            }
        }
        assert!(visible > all / 2 && visible < all, "{visible} of {all} visible");
        eprintln!("{method:?}: {} yaw_pitch cells on the ridge, {visible} of {all} points visible", planned.coverage.cells.len());
    }
}
