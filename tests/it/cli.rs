//! The `stepstare plan` command from outside: answers on stdout, one per
//! request, problems for bad lines without stopping the batch.

use serde_json::{Value, json};
use std::io::Write;
use std::process::{Command, Stdio};

fn request(roi: Value) -> Value {
    json!({
        "profile": {
            "camera": crate::common::camera(),
            "gimbal": {"pitch_limits_deg": [-80.0, 80.0], "roll_limits_deg": [-80.0, 80.0]},
            "resolution_threshold_m": 2.0
        },
        "platform": {"altitude_m": 5000.0, "heading_deg": 20.0, "position_m": [0.0, 0.0]},
        "roi": roi,
        "method": "ahg",
        "path": "none",
        "include_footprints": true
    })
}

fn run(args: &[&str], stdin: &str) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_stepstare"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary runs");
    child.stdin.take().unwrap().write_all(stdin.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

#[test]
fn plans_one_request_from_stdin_and_from_a_file() {
    let req = request(json!({"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0}));
    let (code, out, _) = run(&["plan"], &req.to_string());
    assert_eq!(code, 0);
    let v: Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["method"], "ahg");
    let cells = v["cells"].as_array().unwrap();
    assert!(!cells.is_empty());
    assert_eq!(v["metrics"]["cell_count"], cells.len());
    assert_eq!(v["metrics"]["coverage_rate"], 1.0);
    assert!(v["metrics"]["coverage_time_us"].as_f64().unwrap() > 0.0);
    for (i, c) in cells.iter().enumerate() {
        assert_eq!(c["index"], i);
        assert!(c["pitch_deg"].is_f64() && c["roll_deg"].is_f64() && c["zone"].is_u64());
        assert_eq!(c["footprint_m"].as_array().unwrap().len(), 4);
    }
    let dir = std::env::temp_dir().join(format!("stepstare-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("req.json");
    std::fs::write(&file, serde_json::to_string_pretty(&req).unwrap()).unwrap();
    let (code, out2, _) = run(&["plan", file.to_str().unwrap()], "");
    assert_eq!(code, 0);
    let v2: Value = serde_json::from_str(out2.trim()).unwrap();
    assert_eq!(v2["cells"].as_array().unwrap().len(), cells.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn draws_the_plan_as_svg() {
    let mut req = request(json!({"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0}));
    req["path"] = json!("tour");
    let file = std::env::temp_dir().join(format!("stepstare-cli-{}.svg", std::process::id()));
    let (code, out, _) = run(&["plan", "--svg", file.to_str().unwrap()], &req.to_string());
    assert_eq!(code, 0);
    let v: Value = serde_json::from_str(out.trim()).unwrap();
    let text = std::fs::read_to_string(&file).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let n = doc.descendants().filter(|n| n.attribute("class") == Some("footprint")).count();
    assert_eq!(n, v["cells"].as_array().unwrap().len());
    std::fs::remove_file(&file).unwrap();
}

#[test]
fn a_bad_request_is_a_problem_on_stdout_and_a_failure_code() {
    let req = request(json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": -1.0}));
    let (code, out, err) = run(&["plan"], &req.to_string());
    assert_eq!(code, 2);
    let v: Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["status"], 422);
    assert_eq!(v["errors"][0]["field"], "roi.radius_m");
    assert!(!err.is_empty(), "the failure is also reported on stderr");
}

/// The command line resolves the profile as the service does: an inline
/// profile and a `profile_id` together are refused, and a `profile_id`
/// alone is a 404 (there is no store here).
#[test]
fn profile_and_profile_id_resolve_as_over_http() {
    let mut both = request(json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 100.0}));
    both["profile_id"] = json!("abc");
    let (code, out, _) = run(&["plan"], &both.to_string());
    assert_eq!(code, 2);
    let v: Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!((v["status"].as_u64(), v["errors"][0]["field"].as_str()), (Some(422), Some("profile_id")));
    let mut by_id = both.clone();
    by_id.as_object_mut().unwrap().remove("profile");
    let (code, out, _) = run(&["plan"], &by_id.to_string());
    assert_eq!(code, 2);
    let v: Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["status"], 404);
}

#[test]
fn jsonl_answers_every_line_in_order() {
    let good = request(json!({"type": "polygon", "vertices_m": [[-500.0, -400.0], [900.0, -300.0], [700.0, 800.0], [-600.0, 500.0]]}));
    let nonconvex = request(json!({"type": "polygon", "vertices_m": [[0.0, 0.0], [2000.0, 0.0], [0.0, 2000.0], [2000.0, 2000.0]]}));
    let mut wrong_type = request(json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 100.0}));
    wrong_type["platform"]["altitude_m"] = json!("high");
    let mut inline_camera = request(json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 100.0}));
    inline_camera["profile"]["camera"]["focal_length_mm"] = json!(0.0);
    let lines = [
        good.to_string(),
        "{not json".to_string(),
        nonconvex.to_string(),
        wrong_type.to_string(),
        String::new(),
        inline_camera.to_string(),
        good.to_string(),
    ];
    let (code, out, err) = run(&["plan", "--jsonl"], &(lines.join("\n") + "\n"));
    assert_eq!(code, 0);
    let answers: Vec<Value> = out.lines().map(|l| serde_json::from_str(l).expect("every stdout line is JSON")).collect();
    assert_eq!(answers.len(), lines.len());
    assert!(answers[0]["cells"].is_array());
    assert_eq!(answers[1]["status"], 400);
    assert_eq!(answers[2]["status"], 422);
    assert_eq!(answers[2]["errors"][0]["field"], "roi.vertices_m[1]");
    assert_eq!(answers[3]["status"], 422);
    assert_eq!(answers[3]["errors"][0]["field"], "platform.altitude_m");
    assert_eq!(answers[4]["status"], 400);
    assert_eq!(answers[5]["errors"][0]["field"], "profile.camera.focal_length_mm");
    assert_eq!(without_time(&answers[6]), without_time(&answers[0]), "the same request gets the same plan");
    assert!(err.contains("failed"));
}

/// Timings differ between runs; nothing else may.
fn without_time(v: &Value) -> Value {
    let mut v = v.clone();
    let m = v["metrics"].as_object_mut().unwrap();
    for k in ["coverage_time_us", "path_time_us", "coverage_rate_time_us", "total_time_us"] {
        m.remove(k);
    }
    v
}

#[test]
fn reproduce_writes_the_report_and_a_dataset_that_replans_to_its_groups() {
    let dir = std::env::temp_dir().join(format!("stepstare-reproduce-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A 22 × 15 km DEM of hills 110 m apart for the terrain table.
    let hills: Vec<i16> =
        (0..200 * 200).map(|k| (600.0 + 250.0 * ((k % 200) as f64 / 9.0).sin() * ((k / 200) as f64 / 13.0).cos()) as i16).collect();
    let dem = dir.join("hills.tif");
    std::fs::write(&dem, crate::terrain_hostile::Spec::plain(200, 200, &hills).bytes()).unwrap();
    let args =
        ["reproduce", "--per-group", "1", "--regions", "5", "--seed", "3", "--out", dir.to_str().unwrap(), "--dem", dem.to_str().unwrap()];
    let (code, _, err) = run(&args, "");
    assert_eq!(code, 0, "{err}");
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    // The terrain table: 12 cases, each terrain plan seeing all of the visible ROI.
    let terrain = &report[report.find("## Beyond the paper: a terrain").expect("a terrain table")..];
    let rows: Vec<&str> = terrain.lines().filter(|l| l.starts_with("| ") && l.contains("km_off_")).collect();
    assert_eq!(rows.len(), 12, "{terrain}");
    assert!(rows.iter().all(|r| r.trim_end().ends_with("| 1.0000 |")), "{terrain}");
    // A file that is not a DEM is refused by name.
    let bad = dir.join("not-a-dem.tif");
    std::fs::write(&bad, "GIF89a").unwrap();
    let (code, _, err) =
        run(&["reproduce", "--per-group", "1", "--regions", "1", "--out", dir.to_str().unwrap(), "--dem", bad.to_str().unwrap()], "");
    assert_ne!(code, 0);
    assert!(err.contains("not-a-dem.tif"), "{err}");
    for heading in
        ["## Table 2", "## Table 3", "## Table 4", "## Table 5", "## Table 6", "## Table 7", "## Figure 13", "## Headline claims"]
    {
        assert!(report.contains(&format!("{heading}\n")) || report.contains(&format!("{heading} (")), "{heading}");
    }
    // Each of the ten groups has a row in Table 3, and every claim has a verdict.
    let table3 = &report[report.find("## Table 3").unwrap()..report.find("## Table 4").unwrap()];
    for g in 1..=10 {
        assert!(table3.contains(&format!("\n| {g} |")), "group {g} missing");
    }
    // The kinematics table: every kind plans every sample completely.
    let kinds = &report[report.find("## Beyond the paper: every gimbal kind").expect("a kinematics table")..];
    let kinds = &kinds[..kinds.find("## Beyond the paper: a terrain").unwrap_or(kinds.len())];
    for kind in ["roll_pitch", "pitch_roll", "yaw_pitch"] {
        let row = kinds.lines().find(|l| l.starts_with(&format!("| {kind} |"))).unwrap_or_else(|| panic!("{kind}: {kinds}"));
        assert!(row.contains("| 20 of 20 |") && row.contains("| 1.0000000000 |"), "{row}");
    }
    // The region table plans the number of regions asked for.
    let regions = &report[report.find("## Regions").expect("a region table")..];
    assert!(regions.contains("--regions 5") && regions.contains("5 per family"), "{regions}");
    let claims = &report[report.find("## Headline claims").unwrap()..];
    let lines: Vec<&str> = claims.lines().filter(|l| l.starts_with("- ")).collect();
    assert!(lines.len() >= 9 && lines.iter().all(|l| l.contains("**holds**") || l.contains("**does not hold**")), "{claims}");

    let data: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("dataset.json")).unwrap()).unwrap();
    let data = data.as_array().unwrap();
    assert_eq!(data.len(), 20);
    let mut lines = String::new();
    for (i, s) in data.iter().enumerate() {
        assert_eq!(s["id"], i);
        assert_eq!(s["ahg_cells"].as_u64().unwrap(), s["group"].as_u64().unwrap() + 5);
        let req = json!({
            "profile": {
                "camera": crate::common::camera(),
                "resolution_threshold_m": 2.0
            },
            "platform": {"altitude_m": 5000.0, "heading_deg": 20.0, "position_m": [0.0, 0.0]},
            "roi": s["roi"],
        });
        lines.push_str(&req.to_string());
        lines.push('\n');
    }
    let (code, out, err) = run(&["plan", "--jsonl"], &lines);
    assert_eq!(code, 0, "{err}");
    for (answer, s) in out.lines().zip(data) {
        let a: Value = serde_json::from_str(answer).unwrap();
        assert_eq!(a["metrics"]["cell_count"], s["ahg_cells"], "sample {}", s["id"]);
    }
    assert_eq!(out.lines().count(), 20);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pso_has_no_boustrophedon_and_takes_a_seed() {
    let mut req = request(json!({"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 900.0}));
    req["method"] = json!("pso");
    req["path"] = json!("boustrophedon");
    let (code, out, _) = run(&["plan"], &req.to_string());
    assert_ne!(code, 0);
    let p: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(p["status"], 422);
    assert_eq!(p["errors"][0]["field"], "path");
    req["path"] = json!("tour");
    req["seed"] = json!(4);
    let (code, a, err) = run(&["plan"], &req.to_string());
    assert_eq!(code, 0, "{err}");
    let (_, b, _) = run(&["plan"], &req.to_string());
    let (a, b): (Value, Value) = (serde_json::from_str(&a).unwrap(), serde_json::from_str(&b).unwrap());
    assert_eq!(a["cells"], b["cells"], "same seed, same cells");
    assert!(a["metrics"]["coverage_rate"].as_f64().unwrap() >= 0.98);
    assert_eq!(a["path"]["closed"], true);
}

#[test]
fn plans_a_region_from_the_command_line() {
    let req = request(json!({"type": "polygon", "vertices_m": [[-1500, -1200], [1800, -1200], [1800, 1500], [-1500, 1500]],
                             "holes_m": [[[-500, -400], [600, -400], [600, 500], [-500, 500]]]}));
    let (code, out, err) = run(&["plan"], &req.to_string());
    assert_eq!(code, 0, "{err}");
    let answer: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(answer["metrics"]["coverage_rate"], 1.0);
    let bad = request(json!({"type": "multipolygon", "polygons": []}));
    let (code, out, _) = run(&["plan"], &bad.to_string());
    assert_eq!(code, 2);
    let problem: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(problem["errors"][0]["field"], "roi.polygons");
}

/// A file of 300 plan requests, lines 51 and 121 bad.
fn jobs_file(name: &str) -> (std::path::PathBuf, usize) {
    let dir = std::env::temp_dir().join(format!("stepstare-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("requests.jsonl");
    let mut lines = Vec::new();
    for k in 0..300 {
        let roi = json!({"type": "circle", "center_m": [800.0 + 7.0 * k as f64, -300.0 + 3.0 * k as f64], "radius_m": 600.0 + (k % 17) as f64 * 40.0});
        let mut r = request(roi);
        r["path"] = json!("tour");
        lines.push(match k {
            50 => "{broken".to_string(),
            120 => String::new(),
            _ => r.to_string(),
        });
    }
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    (path, lines.len())
}

/// `--jobs 1` and `--jobs 2` write the same answers in the same order
/// (timings aside), and with stderr not a terminal nothing reaches it but
/// the failures.
#[test]
fn jsonl_jobs_answer_alike_in_input_order() {
    let (path, n) = jobs_file("jobs");
    let file = path.to_str().unwrap();
    let (code1, out1, err1) = run(&["plan", "--jsonl", "--jobs", "1", file], "");
    let (code2, out2, err2) = run(&["plan", "--jsonl", "--jobs", "2", file], "");
    assert_eq!((code1, code2), (0, 0));
    let parse = |out: &str| -> Vec<Value> { out.lines().map(|l| serde_json::from_str(l).unwrap()).collect() };
    let (a, b) = (parse(&out1), parse(&out2));
    assert_eq!((a.len(), b.len()), (n, n));
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        if x.get("cells").is_some() {
            assert_eq!(without_time(x), without_time(y), "line {}", k + 1);
        } else {
            assert_eq!(x, y, "line {}", k + 1);
        }
    }
    assert_eq!((a[50]["status"].as_u64(), a[120]["status"].as_u64()), (Some(400), Some(400)));
    assert_eq!(a.iter().filter(|v| v.get("cells").is_some()).count(), n - 2);
    // No bar, only the two failures and their count.
    for err in [&err1, &err2] {
        assert_eq!(err.lines().count(), 3, "{err}");
        assert!(err.starts_with("line 51: ") && err.contains("line 121: ") && err.ends_with("2 request(s) failed\n"), "{err}");
    }
    let _ = std::fs::remove_dir_all(path.parent().unwrap());
}

/// Under a pseudo-terminal (`script`) the bar is drawn on stderr with the
/// file's line count; `--quiet` hides it.
#[test]
fn jsonl_progress_bar_only_on_a_terminal() {
    let (path, n) = jobs_file("bar");
    let out = path.with_extension("out");
    let under_pty = |flags: &str| {
        let cmd = format!("{} plan --jsonl --jobs 2 {flags} {} > {}", env!("CARGO_BIN_EXE_stepstare"), path.display(), out.display());
        let o = Command::new("script").args(["-qec", &cmd, "/dev/null"]).stdin(Stdio::null()).output().expect("script (util-linux) runs");
        assert!(o.status.success(), "{o:?}");
        assert_eq!(std::fs::read_to_string(&out).unwrap().lines().count(), n);
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    let drawn = under_pty("");
    assert!(drawn.contains(&format!("/{n} lines")), "no bar with the total: {drawn:?}");
    let quiet = under_pty("--quiet");
    assert!(!quiet.contains(" lines"), "{quiet:?}");
    assert!(quiet.contains("2 request(s) failed"), "{quiet:?}");
    let _ = std::fs::remove_dir_all(path.parent().unwrap());
}
