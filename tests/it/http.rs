//! The HTTP service from outside: a real server on 127.0.0.1:0 driven with
//! reqwest. Every endpoint's success path, every error class with its
//! status and problem body, tokens, CORS, the spec file, and a profile
//! surviving `kill -9` of the server process.

use crate::common::{camera, circle, plan_inline, problem, profile, spawn_app, spawn_with};
use reqwest::{Client, StatusCode};
use serde_json::{Value, json};
use std::time::Duration;
use stepstare::api::http::{ServiceConfig, openapi_json};
use stepstare::planner::Limits;

#[tokio::test]
async fn profiles_crud_with_versions() {
    let app = spawn_app().await;
    let r = app.post("/v1/profiles", &profile("lwir")).await;
    assert_eq!(r.status(), StatusCode::CREATED);
    let loc = r.headers()["location"].to_str().unwrap().to_string();
    assert_eq!(r.headers()["etag"], "\"1\"");
    let created: Value = r.json().await.unwrap();
    let id = created["id"].as_str().unwrap().to_string();
    assert_eq!(loc, format!("/v1/profiles/{id}"));
    assert_eq!(created["name"], "lwir");
    assert_eq!(created["camera"], camera());
    assert!(created["created_at"].is_string() && created["updated_at"].is_string());

    let list: Value = app.client.get(app.url("/v1/profiles")).send().await.unwrap().json().await.unwrap();
    assert_eq!(list.as_array().unwrap().len(), 1);
    let got = app.client.get(app.url(&loc)).send().await.unwrap();
    assert_eq!(got.headers()["etag"], "\"1\"");
    assert_eq!(got.json::<Value>().await.unwrap(), created);

    let mut changed = profile("lwir-2");
    changed["resolution_threshold_m"] = json!(3.0);
    let r = app.client.put(app.url(&loc)).header("if-match", "\"1\"").json(&changed).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    assert_eq!(r.headers()["etag"], "\"2\"");
    let v: Value = r.json().await.unwrap();
    assert_eq!((v["name"].clone(), v["resolution_threshold_m"].clone()), (json!("lwir-2"), json!(3.0)));
    let stale = app.client.put(app.url(&loc)).header("if-match", "\"1\"").json(&changed).send().await.unwrap();
    problem(stale, 412).await;
    let stale = app.client.delete(app.url(&loc)).header("if-match", "\"1\"").send().await.unwrap();
    problem(stale, 412).await;
    let bad = app.client.delete(app.url(&loc)).header("if-match", "yesterday").send().await.unwrap();
    problem(bad, 400).await;

    // Duplicate names: on create and on rename.
    problem(app.post("/v1/profiles", &profile("lwir-2")).await, 409).await;
    let other: Value = app.post("/v1/profiles", &profile("other")).await.json().await.unwrap();
    let r =
        app.client.put(app.url(&format!("/v1/profiles/{}", other["id"].as_str().unwrap()))).json(&profile("lwir-2")).send().await.unwrap();
    problem(r, 409).await;

    let r = app.client.delete(app.url(&loc)).header("if-match", "\"2\"").send().await.unwrap();
    assert_eq!(r.status(), StatusCode::NO_CONTENT);
    let v = problem(app.client.get(app.url(&loc)).send().await.unwrap(), 404).await;
    assert!(v["detail"].as_str().unwrap().contains(&id));
    problem(app.client.delete(app.url(&loc)).send().await.unwrap(), 404).await;
    problem(app.client.put(app.url(&loc)).json(&profile("x")).send().await.unwrap(), 404).await;
}

#[tokio::test]
async fn profile_validation_names_fields() {
    let app = spawn_app().await;
    let mut p = profile("bad");
    p["camera"]["focal_length_mm"] = json!(-1.0);
    p["gimbal"]["pitch_limits_deg"] = json!([10.0, -10.0]);
    let v = problem(app.post("/v1/profiles", &p).await, 422).await;
    let fields: Vec<&str> = v["errors"].as_array().unwrap().iter().map(|e| e["field"].as_str().unwrap()).collect();
    assert!(fields.contains(&"camera.focal_length_mm") && fields.contains(&"gimbal.pitch_limits_deg"), "{fields:?}");
    let mut p = profile("");
    p["name"] = json!("");
    assert_eq!(problem(app.post("/v1/profiles", &p).await, 422).await["errors"][0]["field"], "name");
    let mut p = profile("typo");
    p["camera"]["focal_mm"] = json!(50);
    let v = problem(app.post("/v1/profiles", &p).await, 422).await;
    assert!(v["errors"][0]["field"].as_str().unwrap().starts_with("camera"), "{v}");
    let mut p = profile("wrong-type");
    p["camera"]["pixels_x"] = json!("many");
    assert_eq!(problem(app.post("/v1/profiles", &p).await, 422).await["errors"][0]["field"], "camera.pixels_x");
}

#[tokio::test]
async fn plans_by_id_and_inline() {
    let app = spawn_app().await;
    let created: Value = app.post("/v1/profiles", &profile("p")).await.json().await.unwrap();
    let req = json!({"profile_id": created["id"], "platform": {"altitude_m": 5000.0, "heading_deg": 20.0},
                     "roi": circle(), "method": "ahg", "path": "tour", "include_footprints": true});
    let r = app.post("/v1/plans", &req).await;
    assert_eq!(r.status(), StatusCode::OK);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["metrics"]["coverage_rate"], 1.0);
    assert_eq!(v["path"]["kind"], "tour");
    assert_eq!(v["path"]["optimal"], true);
    let n = v["cells"].as_array().unwrap().len();
    assert_eq!(v["path"]["order"].as_array().unwrap().len(), n);
    assert!(v["cells"][0]["footprint_m"].is_array());
    let inline: Value = app.post("/v1/plans", &plan_inline(circle())).await.json().await.unwrap();
    assert_eq!(inline["metrics"]["cell_count"], n);

    let mut unknown = req.clone();
    unknown["profile_id"] = json!("no-such-profile");
    let v = problem(app.post("/v1/plans", &unknown).await, 404).await;
    assert!(v["detail"].as_str().unwrap().contains("no-such-profile"));
    let mut both = req.clone();
    both["profile"] = json!({"camera": camera()});
    assert_eq!(problem(app.post("/v1/plans", &both).await, 422).await["errors"][0]["field"], "profile_id");
}

#[tokio::test]
async fn every_error_class_is_a_problem() {
    let mut limits = Limits::default();
    limits.coverage.max_cells = 20;
    let cfg = ServiceConfig { body_limit: 4096, limits, ..ServiceConfig::default() };
    let app = spawn_with(cfg).await;
    // 400 malformed JSON.
    let r = app.client.post(app.url("/v1/plans")).header("content-type", "application/json").body("{\"roi\":").send().await.unwrap();
    problem(r, 400).await;
    // 415 wrong or missing media type.
    let r = app.client.post(app.url("/v1/plans")).header("content-type", "text/plain").body("{}").send().await.unwrap();
    problem(r, 415).await;
    let r = app.client.post(app.url("/v1/plans")).body("{}").send().await.unwrap();
    problem(r, 415).await;
    // 413 body over the limit.
    let big = json!({"roi": {"type": "polygon", "vertices_m": vec![[1.0, 2.0]; 1000]}});
    problem(app.post("/v1/plans", &big).await, 413).await;
    // 422 invalid values, each naming its field.
    let cases = [
        (json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 0.0}), "roi.radius_m"),
        (json!({"type": "polygon", "vertices_m": [[0.0, 0.0], [100.0, 0.0]]}), "roi.vertices_m"),
        (json!({"type": "polygon", "vertices_m": [[0.0, 0.0], [400.0, 0.0], [0.0, 400.0], [400.0, 400.0]]}), "roi.vertices_m[1]"),
        (json!({"type": "circle", "center_m": [0.0, 0.0]}), "roi"),
        (json!({"type": "hexagon"}), "roi.type"),
    ];
    for (roi, field) in cases {
        let v = problem(app.post("/v1/plans", &plan_inline(roi.clone())).await, 422).await;
        assert_eq!(v["errors"][0]["field"], field, "{roi}: {v}");
    }
    let mut far = plan_inline(circle());
    far["profile"]["resolution_threshold_m"] = json!(2.0);
    far["roi"]["center_m"] = json!([6500.0, 0.0]);
    assert!(problem(app.post("/v1/plans", &far).await, 422).await["detail"].as_str().unwrap().contains("resolution disk"));
    let mut gimbal = plan_inline(circle());
    gimbal["profile"]["gimbal"] = json!({"roll_limits_deg": [-5.0, 5.0]});
    assert!(problem(app.post("/v1/plans", &gimbal).await, 422).await["detail"].as_str().unwrap().contains("roll limits"));
    let mut bad_cam = plan_inline(circle());
    bad_cam["profile"]["camera"]["pixel_size_um"] = json!(0.0);
    assert_eq!(problem(app.post("/v1/plans", &bad_cam).await, 422).await["errors"][0]["field"], "profile.camera.pixel_size_um");
    // An array where an object belongs is refused, not read positionally.
    let mut positional = plan_inline(circle());
    positional["profile"]["camera"] = json!([50.0, 12.0, 640, 480]);
    assert_eq!(problem(app.post("/v1/plans", &positional).await, 422).await["errors"][0]["field"], "profile.camera");
    let mut no_alt = plan_inline(circle());
    no_alt["platform"] = json!({"heading_deg": 3});
    assert_eq!(problem(app.post("/v1/plans", &no_alt).await, 422).await["errors"][0]["field"], "platform.altitude_m");
    // 422 too many cells.
    let huge = plan_inline(json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": 5000.0}));
    let v = problem(app.post("/v1/plans", &huge).await, 422).await;
    assert_eq!(v["type"], "/problems/too-many-cells");
    // It says how many cells the ROI needs and which setting would allow it.
    let message = v["errors"][0]["message"].as_str().unwrap();
    let number_after =
        |s: &str| -> usize { message.split(s).nth(1).and_then(|m| m.split([' ', ':']).next()).and_then(|n| n.parse().ok()).unwrap() };
    let (needed, cap) = (number_after("needs about "), number_after("over the cap of "));
    assert!(needed > cap && message.contains("--max-cells"), "{v}");
    // 404 unknown route, 405 with Allow.
    problem(app.client.get(app.url("/v2/nothing")).send().await.unwrap(), 404).await;
    let r = app.client.get(app.url("/v1/plans")).send().await.unwrap();
    assert_eq!(r.headers()["allow"], "POST");
    problem(r, 405).await;
    let r = app.client.patch(app.url("/v1/profiles/abc")).send().await.unwrap();
    let allow = r.headers()["allow"].to_str().unwrap().to_string();
    assert!(allow.contains("GET") && allow.contains("PUT") && allow.contains("DELETE"), "{allow}");
    problem(r, 405).await;
    // 500 on a panic, and the server keeps serving.
    problem(app.client.get(app.url("/test/panic")).send().await.unwrap(), 500).await;
    assert_eq!(app.client.get(app.url("/healthz")).send().await.unwrap().status(), StatusCode::OK);
}

#[tokio::test]
async fn slow_requests_time_out_with_504() {
    let app = spawn_with(ServiceConfig { request_timeout: Duration::from_millis(300), ..ServiceConfig::default() }).await;
    let v = problem(app.client.get(app.url("/test/slow")).send().await.unwrap(), 504).await;
    assert_eq!(v["type"], "/problems/timeout");
}

#[tokio::test]
async fn batch_answers_each_item() {
    let app = spawn_with(ServiceConfig { max_batch: 3, ..ServiceConfig::default() }).await;
    let bad = plan_inline(json!({"type": "circle", "center_m": [0.0, 0.0], "radius_m": -1.0}));
    let body = json!({"requests": [plan_inline(circle()), bad, {"roi": 3}]});
    let r = app.post("/v1/plans/batch", &body).await;
    assert_eq!(r.status(), StatusCode::OK);
    let v: Value = r.json().await.unwrap();
    let results = v["results"].as_array().unwrap();
    assert_eq!(results.len(), 3);
    assert!(results[0]["cells"].is_array());
    assert_eq!(results[1]["status"], 422);
    assert_eq!(results[1]["errors"][0]["field"], "requests[1].roi.radius_m");
    assert_eq!(results[2]["status"], 422);
    assert!(results[2]["errors"][0]["field"].as_str().unwrap().starts_with("requests[2]"));
    let over = json!({"requests": vec![plan_inline(circle()); 4]});
    assert_eq!(problem(app.post("/v1/plans/batch", &over).await, 422).await["errors"][0]["field"], "requests");
    problem(app.post("/v1/plans/batch", &json!({"requests": []})).await, 422).await;
    problem(app.post("/v1/plans/batch", &json!([1, 2])).await, 422).await;
}

#[tokio::test]
async fn token_guards_profile_writes_only() {
    let app = spawn_with(ServiceConfig { api_token: Some("s3cret".into()), ..ServiceConfig::default() }).await;
    let r = app.post("/v1/profiles", &profile("t")).await;
    assert_eq!(r.headers()["www-authenticate"], "Bearer");
    problem(r, 401).await;
    let r = app.client.post(app.url("/v1/profiles")).bearer_auth("wrong").json(&profile("t")).send().await.unwrap();
    problem(r, 401).await;
    let r = app.client.post(app.url("/v1/profiles")).bearer_auth("s3cret").json(&profile("t")).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let id = r.json::<Value>().await.unwrap()["id"].as_str().unwrap().to_string();
    let path = format!("/v1/profiles/{id}");
    problem(app.client.put(app.url(&path)).json(&profile("t2")).send().await.unwrap(), 401).await;
    problem(app.client.delete(app.url(&path)).send().await.unwrap(), 401).await;
    // Reads and planning stay open.
    assert_eq!(app.client.get(app.url(&path)).send().await.unwrap().status(), StatusCode::OK);
    assert_eq!(app.client.get(app.url("/v1/profiles")).send().await.unwrap().status(), StatusCode::OK);
    assert_eq!(app.post("/v1/plans", &plan_inline(circle())).await.status(), StatusCode::OK);
    let r = app.client.delete(app.url(&path)).bearer_auth("s3cret").send().await.unwrap();
    assert_eq!(r.status(), StatusCode::NO_CONTENT);
}

#[tokio::test]
async fn cors_preflight_allows_only_listed_origins() {
    let app = spawn_with(ServiceConfig { cors_origins: vec!["https://gcs.example".into()], ..ServiceConfig::default() }).await;
    let preflight = |origin: &'static str| {
        app.client
            .request(reqwest::Method::OPTIONS, app.url("/v1/plans"))
            .header("origin", origin)
            .header("access-control-request-method", "POST")
            .header("access-control-request-headers", "content-type")
            .send()
    };
    let ok = preflight("https://gcs.example").await.unwrap();
    assert_eq!(ok.headers()["access-control-allow-origin"], "https://gcs.example");
    assert!(ok.headers()["access-control-allow-methods"].to_str().unwrap().contains("POST"));
    let refused = preflight("https://evil.example").await.unwrap();
    assert!(refused.headers().get("access-control-allow-origin").is_none());
    // Nothing is allowed by default.
    let default = spawn_app().await;
    let r = default
        .client
        .request(reqwest::Method::OPTIONS, default.url("/v1/plans"))
        .header("origin", "https://gcs.example")
        .header("access-control-request-method", "POST")
        .send()
        .await
        .unwrap();
    assert!(r.headers().get("access-control-allow-origin").is_none());
}

#[tokio::test]
async fn operations_endpoints() {
    let app = spawn_app().await;
    let v: Value = app.client.get(app.url("/healthz")).send().await.unwrap().json().await.unwrap();
    assert_eq!(v["status"], "ok");
    let v: Value = app.client.get(app.url("/readyz")).send().await.unwrap().json().await.unwrap();
    assert_eq!(v["status"], "ready");
    let docs = app.client.get(app.url("/docs")).send().await.unwrap();
    assert_eq!(docs.status(), StatusCode::OK);
    assert!(docs.headers()["content-type"].to_str().unwrap().starts_with("text/html"));
    assert!(docs.text().await.unwrap().contains("swagger"));
    let css = app.client.get(app.url("/docs/swagger-ui.css")).send().await.unwrap();
    assert_eq!(css.status(), StatusCode::OK);
    let init = app.client.get(app.url("/docs/swagger-initializer.js")).send().await.unwrap().text().await.unwrap();
    assert!(init.contains("/openapi.json"));
    let r = app.client.get(app.url("/v1/profiles")).header("x-request-id", "abc-123").send().await.unwrap();
    assert_eq!(r.headers()["x-request-id"], "abc-123");
    assert!(app.client.get(app.url("/healthz")).send().await.unwrap().headers().contains_key("x-request-id"));
}

/// Requests without an id get distinct random (version 4, RFC 4122
/// variant) UUIDs in lower-case hyphenated form, whichever worker thread
/// answers them (uuid's `fast-rng`: a per-thread generator, not a system
/// call per id).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn generated_request_ids_are_distinct_version_4_uuids() {
    let app = std::sync::Arc::new(spawn_app().await);
    let tasks: Vec<_> = (0..3)
        .map(|_| {
            let app = app.clone();
            tokio::spawn(async move {
                let mut ids = Vec::new();
                for _ in 0..300 {
                    let r = app.client.get(app.url("/healthz")).send().await.unwrap();
                    ids.push(r.headers()["x-request-id"].to_str().unwrap().to_string());
                }
                ids
            })
        })
        .collect();
    let mut seen = std::collections::HashSet::new();
    for t in tasks {
        for id in t.await.unwrap() {
            let groups: Vec<&str> = id.split('-').collect();
            assert_eq!(groups.iter().map(|g| g.len()).collect::<Vec<_>>(), [8, 4, 4, 4, 12], "{id}");
            assert!(id.chars().all(|c| c == '-' || c.is_ascii_digit() || ('a'..='f').contains(&c)), "{id}");
            assert!(groups[2].starts_with('4'), "version 4: {id}");
            assert!(groups[3].starts_with(['8', '9', 'a', 'b']), "RFC 4122 variant: {id}");
            assert!(seen.insert(id), "a repeated id");
        }
    }
    assert_eq!(seen.len(), 900);
}

#[tokio::test]
async fn served_spec_equals_the_checked_in_file() {
    let app = spawn_app().await;
    let served = app.client.get(app.url("/openapi.json")).send().await.unwrap().text().await.unwrap();
    assert_eq!(served, openapi_json());
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/openapi.json");
    let file = std::fs::read_to_string(path).unwrap_or_default();
    assert!(file == served, "openapi/openapi.json is stale: regenerate it with `cargo run --release -- openapi > openapi/openapi.json`");
    let spec: Value = serde_json::from_str(&served).unwrap();
    assert_eq!(spec["openapi"], "3.1.0");
    assert!(spec.get("servers").is_none());
    for p in ["/v1/profiles", "/v1/profiles/{id}", "/v1/plans", "/v1/plans/batch", "/healthz", "/readyz"] {
        assert!(spec["paths"][p].is_object(), "missing path {p}");
    }
    let problem_ct = &spec["paths"]["/v1/plans"]["post"]["responses"]["422"]["content"]["application/problem+json"];
    assert!(problem_ct.is_object(), "422 must be documented as application/problem+json");
    assert!(spec["components"]["securitySchemes"]["bearer"].is_object());
    // Every reference resolves: a generated client refuses the whole
    // document over one that does not (openapi-typescript did, over the
    // batch's `order` parameter).
    let mut refs = Vec::new();
    collect_refs(&spec, &mut refs);
    assert!(refs.len() > 20, "{refs:?}");
    for r in refs {
        let pointer = r.strip_prefix('#').unwrap_or_else(|| panic!("{r} is not a local reference"));
        assert!(spec.pointer(pointer).is_some(), "{r} does not resolve");
    }
}

fn collect_refs(v: &Value, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            if let Some(Value::String(r)) = m.get("$ref") {
                out.push(r.clone());
            }
            m.values().for_each(|x| collect_refs(x, out));
        }
        Value::Array(a) => a.iter().for_each(|x| collect_refs(x, out)),
        _ => {}
    }
}

#[tokio::test]
async fn profiles_survive_kill_9() {
    let dir = std::env::temp_dir().join(format!("stepstare-restart-{}", std::process::id()));
    let db = format!("sqlite://{}/profiles.db", dir.display());
    let (mut child, base) = crate::common::start_binary(&db);
    let client = Client::new();
    let r = client.post(format!("{base}/v1/profiles")).json(&profile("durable")).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let created: Value = r.json().await.unwrap();
    child.kill().unwrap(); // SIGKILL: no shutdown path runs
    child.wait().unwrap();
    let (mut child, base) = crate::common::start_binary(&db);
    let r = client.get(format!("{base}/v1/profiles/{}", created["id"].as_str().unwrap())).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    assert_eq!(r.json::<Value>().await.unwrap(), created);
    // SIGTERM: a graceful stop.
    crate::common::sigterm(child.id());
    let status = child.wait().unwrap();
    assert!(status.success(), "graceful shutdown exits 0, got {status:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[tokio::test]
async fn plan_pictures_are_svg_with_one_footprint_per_cell() {
    let app = spawn_app().await;
    for (roi, path) in
        [(circle(), "tour"), (json!({"type": "polygon", "vertices_m": [[-900, -600], [1500, -500], [1200, 1100]]}), "boustrophedon")]
    {
        let mut req = plan_inline(roi);
        req["path"] = json!(path);
        let plan: Value = app.post("/v1/plans", &req).await.json().await.unwrap();
        let r = app.post("/v1/plans/svg", &req).await;
        assert_eq!(r.status(), StatusCode::OK);
        assert_eq!(r.headers()["content-type"], "image/svg+xml");
        let text = r.text().await.unwrap();
        let doc = roxmltree::Document::parse(&text).expect("the picture is well-formed XML");
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        let footprints = root.descendants().filter(|n| n.attribute("class") == Some("footprint")).count();
        assert_eq!(footprints, plan["cells"].as_array().unwrap().len());
        let centres = root.descendants().filter(|n| n.attribute("class") == Some("centre")).count();
        assert_eq!(centres, footprints);
        for id in ["roi", "path", "nadir", "scale", "metrics"] {
            assert!(root.descendants().any(|n| n.attribute("id") == Some(id)), "{id} missing");
        }
        let closed = root.descendants().any(|n| n.attribute("id") == Some("path") && n.tag_name().name() == "polygon");
        assert_eq!(closed, path == "tour");
    }
    let bad = plan_inline(json!({"type": "circle", "center_m": [0, 0], "radius_m": 0}));
    problem(app.post("/v1/plans/svg", &bad).await, 422).await;
}

/// The Zermatt platform of the geodetic tests: 5000 m up, heading 20°.
#[tokio::test]
async fn the_preview_page_is_served_at_the_root_with_a_closed_policy() {
    let app = spawn_app().await;
    let r = app.client.get(app.url("/")).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    assert_eq!(r.headers()["content-type"], "text/html; charset=utf-8");
    let csp = r.headers()["content-security-policy"].to_str().unwrap().to_string();
    assert!(csp.contains("default-src 'none'") && csp.contains("connect-src 'self'"), "{csp}");
    let page = r.text().await.unwrap();
    // One self-contained file: it calls the API and loads nothing else.
    for call in ["/v1/plans\"", "/v1/plans/svg", "/v1/profiles"] {
        assert!(page.contains(call), "{call}");
    }
    assert!(!page.contains("http://") && !page.contains("https://") && !page.contains("<script src"), "nothing from the network");
}

#[tokio::test]
async fn a_long_batch_gives_each_item_its_own_deadline() {
    // PSO stops searching at half of the 600 ms request timeout: one item
    // fits its deadline, twelve in the one expensive lane take seconds.
    let cfg = ServiceConfig { expensive_threads: 1, ..ServiceConfig::default() }.with_request_timeout(Duration::from_millis(600));
    let app = spawn_with(cfg).await;
    let mut item = plan_inline(json!({"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 1500.0}));
    item["method"] = json!("pso");
    let batch = json!({"requests": vec![item; 12]});
    let start = std::time::Instant::now();
    let r = app.post("/v1/plans/batch", &batch).await;
    let took = start.elapsed();
    assert_eq!(r.status(), StatusCode::OK);
    let body: Value = r.json().await.unwrap();
    let results = body["results"].as_array().unwrap();
    assert_eq!(results.len(), 12);
    // Waiting behind the batch's own items does not count: every item is
    // planned, though the whole took longer than one request may.
    assert!(took > Duration::from_millis(600), "{took:?}");
    for v in results {
        assert!(v["metrics"]["coverage_rate"].as_f64().unwrap() >= 0.98, "{v}");
    }
    // An item that cannot finish in its deadline says which setting that is.
    let app = spawn_with(ServiceConfig { plan_deadline: Duration::from_millis(50), ..ServiceConfig::default() }).await;
    let mut slow = plan_inline(json!({"type": "circle", "center_m": [1200.0, -300.0], "radius_m": 2500.0}));
    slow["method"] = json!("fewest_cells");
    let body: Value = app.post("/v1/plans/batch", &json!({"requests": [plan_inline(circle()), slow]})).await.json().await.unwrap();
    assert!(body["results"][0]["cells"].is_array(), "{body}");
    let late = &body["results"][1];
    assert_eq!(late["status"], 504, "{body}");
    let detail = late["detail"].as_str().unwrap();
    assert!(detail.starts_with("requests[1]: ") && detail.contains("--request-timeout-ms"), "{detail}");
}
