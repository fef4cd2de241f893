//! The ground-control page (`examples/ground-control`) in a real browser,
//! from its own origin: the built page served by `vite preview` on one
//! port, the service on another. A profile is saved through the page (a
//! write with the token, across origins), two parts, one with a hole, are
//! drawn by clicks on the map, the platform is placed by a click, and the
//! page must show what the API answers for the request it sent: as many
//! footprints, the same stare count, coverage and scan time, the track of a
//! moving platform; the mission downloads. Then a service that does not
//! allow the page's origin: the page must say so in words, with the
//! setting that fixes it, over a map that is still drawn. A screenshot
//! lands in `target/browser/ground-control.png`.
//!
//! Needs chromedriver and Chromium, and the page built (`npm ci && npm run
//! build` in `clients/typescript`, then in `examples/ground-control`;
//! `.ci/run` does both).

use super::browser::{Reaper, chromedriver, connect};
use fantoccini::actions::{InputSource, MOUSE_BUTTON_LEFT, MouseActions, PointerAction};
use fantoccini::{Client, Locator};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

fn page_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/ground-control")
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// `vite preview` of the built page on `port`.
fn serve_page(port: u16) -> std::process::Child {
    let dir = page_dir();
    assert!(
        dir.join("dist/index.html").exists() && dir.join("node_modules/.bin/vite").exists(),
        "the page is not built: npm ci && npm run build in clients/typescript, then in examples/ground-control"
    );
    Command::new(dir.join("node_modules/.bin/vite"))
        .args(["preview", "--host", "127.0.0.1", "--port", &port.to_string(), "--strictPort"])
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

async fn wait_http(url: &str) {
    for _ in 0..150 {
        if reqwest::get(url).await.is_ok_and(|r| r.status().is_success()) {
            return;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    panic!("{url} did not answer");
}

#[tokio::test(flavor = "multi_thread")]
#[ignore = "needs chromedriver, chromium and the built page (npm ci && npm run build in clients/typescript and examples/ground-control)"]
async fn the_ground_control_page_plans_from_its_own_origin() {
    let driver = chromedriver().expect("no chromedriver: apt-get install chromium chromium-driver, or set STEPSTARE_CHROMEDRIVER");
    let page_port = free_port();
    let origin = format!("http://127.0.0.1:{page_port}");
    let db = std::env::temp_dir().join(format!("stepstare-ground-control-{}.db", std::process::id()));
    let env = [("STEPSTARE_CORS_ORIGINS".to_string(), origin.clone()), ("STEPSTARE_API_TOKEN".to_string(), "page-token".to_string())];
    let (allowed, base) = crate::common::start_binary_env(&format!("sqlite://{}", db.display()), &[], &env);
    // The same service with no origin allowed (the default).
    let (refusing, refusing_base) = crate::common::start_binary("memory://");
    let page = serve_page(page_port);
    let cd_port = free_port();
    let cd = Command::new(driver).arg(format!("--port={cd_port}")).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let _reaper = Reaper(vec![allowed, refusing, page, cd]);
    wait_http(&format!("{origin}/")).await;
    let client = connect(cd_port).await;
    let outcome = drive(&client, &origin, &base, &refusing_base).await;
    let _ = client.close().await;
    let _ = std::fs::remove_file(&db);
    outcome.unwrap();
}

type R<T> = Result<T, String>;

fn e(x: fantoccini::error::CmdError) -> String {
    x.to_string()
}

async fn js(client: &Client, script: &str) -> R<Value> {
    client.execute(script, vec![]).await.map_err(e)
}

async fn click(client: &Client, id: &str) -> R<()> {
    client.find(Locator::Id(id)).await.map_err(e)?.click().await.map_err(e)
}

async fn text(client: &Client, id: &str) -> R<String> {
    Ok(js(client, &format!("return document.getElementById('{id}').textContent;")).await?.as_str().unwrap_or_default().to_string())
}

async fn set(client: &Client, id: &str, value: &str) -> R<()> {
    let field = client.find(Locator::Id(id)).await.map_err(e)?;
    field.clear().await.map_err(e)?;
    field.send_keys(value).await.map_err(e)
}

/// Clicks on the map at WGS84 `points`, aimed through the page's own
/// projection (`groundControl.pixel`).
async fn click_map(client: &Client, points: &[[f64; 2]]) -> R<()> {
    let mut mouse = MouseActions::new("mouse".into());
    for p in points {
        let px = js(client, &format!("return groundControl.pixel([{}, {}]);", p[0], p[1])).await?;
        let (x, y) = (px[0].as_f64().ok_or("pixel")?, px[1].as_f64().ok_or("pixel")?);
        mouse = mouse
            .then(PointerAction::MoveTo { duration: None, x: x.round(), y: y.round() })
            .then(PointerAction::Down { button: MOUSE_BUTTON_LEFT })
            .then(PointerAction::Up { button: MOUSE_BUTTON_LEFT })
            // Apart in time, so Leaflet takes no two clicks for a double click (a zoom).
            .then(PointerAction::Pause { duration: Duration::from_millis(350) });
    }
    client.perform_actions(mouse).await.map_err(e)?;
    client.release_actions().await.map_err(e)
}

/// Waits until the status line is no longer `from` and returns it.
async fn status_after(client: &Client, from: &str) -> R<String> {
    for _ in 0..300 {
        let s = text(client, "status").await?;
        if s != from && s != "Planning…" {
            return Ok(s);
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    Err(format!("the status stayed {from:?}"))
}

/// Presses Plan and checks the page against the API's answer to the
/// request the page sent; returns that request and answer.
async fn plan_and_compare(client: &Client, base: &str) -> R<(Value, Value)> {
    js(client, "document.getElementById('status').textContent = '';").await?;
    click(client, "plan-button").await?;
    let status = status_after(client, "").await?;
    assert!(status.starts_with("Planned"), "the page reported {status:?}");
    let last = js(client, "return groundControl.last();").await?;
    let req = last["request"].clone();
    let mut direct = req.clone();
    direct["format"] = json!("geojson");
    let answer: Value = reqwest::Client::new().post(format!("{base}/v1/plans")).json(&direct).send().await.unwrap().json().await.unwrap();
    let footprints = answer["features"]
        .as_array()
        .ok_or(format!("no plan: {answer}"))?
        .iter()
        .filter(|f| f["properties"]["kind"] == "footprint")
        .count();
    let drawn = js(client, "return document.querySelectorAll('#map path.footprint').length;").await?;
    assert_eq!(drawn, json!(footprints), "footprints on the map vs in the API's answer for {req}");
    let m = &answer["metrics"];
    assert_eq!(text(client, "cell-count").await?, m["cell_count"].to_string());
    assert_eq!(text(client, "coverage").await?, format!("{:.4} %", m["coverage_rate"].as_f64().unwrap() * 100.0));
    Ok((req, answer))
}

async fn drive(client: &Client, origin: &str, base: &str, refusing: &str) -> R<()> {
    client.goto(&format!("{origin}/?api={base}")).await.map_err(e)?;
    assert_eq!(client.title().await.map_err(e)?, "stepstare — ground control");
    // No tile server: a graticule and a scale bar over a plain background.
    assert!(js(client, "return document.querySelectorAll('#map path.graticule').length;").await?.as_u64() >= Some(4));
    assert_eq!(js(client, "return document.querySelectorAll('.leaflet-control-scale').length;").await?, json!(1));
    assert_eq!(js(client, "return document.querySelectorAll('.leaflet-tile').length;").await?, json!(0));

    // Planning with nothing drawn says what is missing.
    click(client, "plan-button").await?;
    assert!(text(client, "status").await?.contains("Draw a region of interest first"));

    // A profile saved through the page: a write with the token, from another origin.
    set(client, "token", "page-token").await?;
    set(client, "profile-name", "page-lwir").await?;
    click(client, "save-profile").await?;
    let saved = status_after(client, "Draw a region of interest first: “New part”, then three or more clicks on the map.").await?;
    assert!(saved.contains("page-lwir"), "{saved}");
    let stored: Value = reqwest::get(format!("{base}/v1/profiles")).await.unwrap().json().await.unwrap();
    let id = stored[0]["id"].as_str().ok_or(format!("{stored}"))?.to_string();
    let selected = js(client, "return document.getElementById('profile').value;").await?;
    assert_eq!(selected, json!(id));

    // Two parts, the first with a hole, around the platform at [7.75, 46.017].
    let outer = [[7.738, 46.006], [7.768, 46.008], [7.766, 46.026], [7.740, 46.024]];
    let hole = [[7.748, 46.012], [7.756, 46.012], [7.752, 46.018]];
    let second = [[7.700, 46.030], [7.712, 46.030], [7.706, 46.038]];
    click(client, "mode-part").await?;
    click_map(client, &outer).await?;
    click(client, "mode-hole").await?;
    click_map(client, &hole).await?;
    click(client, "mode-part").await?;
    click_map(client, &second).await?;
    let (req, answer) = plan_and_compare(client, base).await?;
    assert_eq!(req["profile_id"], json!(id), "{req}");
    let geometry = &req["roi"]["geometry"];
    assert_eq!(geometry["type"], "MultiPolygon", "{req}");
    let polygons = geometry["coordinates"].as_array().unwrap();
    assert_eq!(polygons.len(), 2);
    assert_eq!(polygons[0].as_array().unwrap().len(), 2, "outer ring and hole");
    // Each corner lands within a few metres of where it was aimed (a pixel at zoom 13 is ~13 m).
    for (ring, wanted) in [(&polygons[0][0], &outer[..]), (&polygons[0][1], &hole[..]), (&polygons[1][0], &second[..])] {
        let ring = ring.as_array().unwrap();
        assert_eq!(ring.len(), wanted.len() + 1, "closed ring of {wanted:?}");
        for (got, want) in ring.iter().zip(wanted) {
            let (dx, dy) = ((got[0].as_f64().unwrap() - want[0]) * 77_000.0, (got[1].as_f64().unwrap() - want[1]) * 111_000.0);
            assert!(dx.hypot(dy) < 30.0, "{got} vs {want:?}");
        }
    }
    assert_eq!(answer["metrics"]["coverage_rate"], 1.0, "{answer}");
    assert_eq!(text(client, "coverage").await?, "100.0000 %");

    // Inline camera with a timing model, the platform placed by a click and moving.
    js(client, "document.getElementById('profile').value = '';").await?;
    set(client, "rate", "60").await?;
    set(client, "vel-east", "30").await?;
    set(client, "vel-north", "40").await?;
    click(client, "mode-platform").await?;
    click_map(client, &[[7.745, 46.010]]).await?;
    let (req, answer) = plan_and_compare(client, base).await?;
    let at = &req["platform"]["position_wgs84"];
    let (dx, dy) = ((at[0].as_f64().unwrap() - 7.745) * 77_000.0, (at[1].as_f64().unwrap() - 46.010) * 111_000.0);
    assert!(dx.hypot(dy) < 30.0, "{at}");
    let velocity: Vec<f64> = req["platform"]["velocity_m_s"].as_array().unwrap().iter().filter_map(Value::as_f64).collect();
    assert_eq!(velocity, [30.0, 40.0]);
    let scan = answer["metrics"]["scan_time_s"].as_f64().ok_or(format!("{}", answer["metrics"]))?;
    assert_eq!(text(client, "scan-time").await?, format!("{scan:.3} s"));
    assert_eq!(js(client, "return document.querySelectorAll('#map path.track').length;").await?, json!(1));

    js(client, "document.getElementById('panel').scrollTop = 1e6;").await?;
    let png = client.screenshot().await.map_err(e)?;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/browser");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("ground-control.png"), png).unwrap();

    // The mission downloads as a file.
    click(client, "download-plan").await?;
    client.wait().at_most(Duration::from_secs(20)).for_element(Locator::Id("download-link")).await.map_err(e)?;
    let link = js(client, "const a = document.getElementById('download-link'); return [a.download, a.href];").await?;
    assert_eq!(link[0], "stepstare.plan");
    assert!(link[1].as_str().is_some_and(|h| h.starts_with("blob:")), "{link}");

    // A service that does not allow this origin: the browser refuses its
    // answers, and the page says why and what to set, over a drawn map.
    client.goto(&format!("{origin}/?api={refusing}")).await.map_err(e)?;
    let listing = status_after(client, "").await?;
    assert!(listing.contains(&format!("STEPSTARE_CORS_ORIGINS={origin}")), "{listing}");
    click(client, "mode-part").await?;
    click_map(client, &outer).await?;
    js(client, "document.getElementById('status').textContent = '';").await?;
    click(client, "plan-button").await?;
    let refused = status_after(client, "").await?;
    assert!(
        refused.contains(&format!("No answer from {refusing}")) && refused.contains(&format!("STEPSTARE_CORS_ORIGINS={origin}")),
        "{refused}"
    );
    assert_eq!(js(client, "return document.getElementById('status').className;").await?, "error");
    assert!(
        js(client, "return document.querySelectorAll('#map path.graticule').length;").await?.as_u64() >= Some(4),
        "the map is still drawn"
    );
    // The same request from outside a browser is planned: only CORS stood in the way.
    let req = js(client, "return groundControl.buildRequest();").await?;
    let r = reqwest::Client::new().post(format!("{refusing}/v1/plans")).json(&req).send().await.unwrap();
    assert_eq!(r.status(), 200);
    Ok(())
}
