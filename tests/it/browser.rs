//! The preview page at `/` in a real browser: headless Chromium driven by
//! chromedriver over WebDriver (Debian's `chromium` and `chromium-driver`).
//! The page is loaded from the real binary, a polygon is drawn by clicks on
//! the ground canvas, the plan is asked for with the page's button, and the
//! page must show as many footprints as the API answers for the request the
//! page sent; then the same for a circle drawn by centre and rim and for a
//! pasted GeoJSON polygon. A screenshot lands in
//! `target/browser/preview.png`.
//!
//! It needs chromedriver on the PATH (or `STEPSTARE_CHROMEDRIVER`), so it is
//! `#[ignore]`d: a plain `cargo test` lists it as ignored, and CI, which
//! installs the browser, runs it with `--include-ignored`, where a missing
//! browser is a failure.

use fantoccini::actions::{InputSource, MOUSE_BUTTON_LEFT, MouseActions, PointerAction};
use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{Value, json};
use std::process::{Command, Stdio};
use std::time::Duration;

pub(crate) fn chromedriver() -> Option<String> {
    let exe = std::env::var("STEPSTARE_CHROMEDRIVER").unwrap_or_else(|_| "chromedriver".into());
    let found = Command::new(&exe).arg("--version").stdout(Stdio::null()).stderr(Stdio::null()).status().is_ok_and(|s| s.success());
    found.then_some(exe)
}

/// Kills the child processes however the test ends.
pub(crate) struct Reaper(pub(crate) Vec<std::process::Child>);

impl Drop for Reaper {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

pub(crate) async fn connect(port: u16) -> Client {
    let mut args = vec!["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1400,900"];
    args.push("--hide-scrollbars");
    let mut opts = json!({"args": args});
    if std::path::Path::new("/usr/bin/chromium").exists() {
        opts["binary"] = json!("/usr/bin/chromium");
    }
    let caps = json!({"goog:chromeOptions": opts}).as_object().unwrap().clone();
    let url = format!("http://127.0.0.1:{port}");
    let mut last = None;
    // chromedriver needs a moment to listen; a browser start can take seconds.
    for _ in 0..100 {
        match ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new()).capabilities(caps.clone()).connect(&url).await {
            Ok(c) => return c,
            Err(e) => last = Some(e.to_string()),
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    panic!("no WebDriver session: {last:?}");
}

#[tokio::test(flavor = "multi_thread")]
#[ignore = "needs chromedriver, chromium and gdal_translate (apt-get install chromium chromium-driver gdal-bin, or STEPSTARE_CHROMEDRIVER)"]
async fn the_preview_page_plans_what_is_drawn_or_pasted() {
    let driver = chromedriver().expect("no chromedriver: apt-get install chromium chromium-driver, or set STEPSTARE_CHROMEDRIVER");
    let db = std::env::temp_dir().join(format!("stepstare-browser-{}.db", std::process::id()));
    let (server, base) = crate::common::start_binary(&format!("sqlite://{}", db.display()));
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let cd = Command::new(driver).arg(format!("--port={port}")).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let _reaper = Reaper(vec![server, cd]);
    let terrain = upload_terrain(&base).await;
    let client = connect(port).await;
    let outcome = drive(&client, &base, &terrain).await;
    let _ = client.close().await;
    let _ = std::fs::remove_file(&db);
    outcome.unwrap();
}

/// A stored terrain under the page's GeoJSON polygon: hills on a 3″ grid
/// over 7.70–7.80° E, 45.98–46.06° N, made a GeoTIFF by GDAL and uploaded;
/// its id.
async fn upload_terrain(base: &str) -> String {
    let dir = std::env::temp_dir().join(format!("stepstare-browser-dem-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (cols, rows, cell) = (120, 96, 1.0 / 1200.0);
    let mut text = format!("ncols {cols}\nnrows {rows}\nxllcorner 7.7\nyllcorner 45.98\ncellsize {cell}\n");
    for r in 0..rows {
        let line: Vec<String> =
            (0..cols).map(|c| format!("{:.1}", 1500.0 + 150.0 * (f64::from(c) / 9.0).sin() * (f64::from(r) / 7.0).cos())).collect();
        text.push_str(&line.join(" "));
        text.push('\n');
    }
    let (asc, tif) = (dir.join("hills.asc"), dir.join("hills.tif"));
    std::fs::write(&asc, text).unwrap();
    crate::common::gdal("gdal_translate", &["-q", "-a_srs", "EPSG:4326", "-ot", "Float32", asc.to_str().unwrap(), tif.to_str().unwrap()]);
    let r = crate::common::post_terrain(&reqwest::Client::new(), base, &tif).await;
    assert_eq!(r.status(), 201);
    let _ = std::fs::remove_dir_all(&dir);
    r.json::<Value>().await.unwrap()["id"].as_str().unwrap().to_string()
}

async fn drive(client: &Client, base: &str, terrain: &str) -> Result<(), String> {
    let e = |x: fantoccini::error::CmdError| x.to_string();
    client.goto(&format!("{base}/")).await.map_err(|x| x.to_string())?;
    assert_eq!(client.title().await.map_err(e)?, "stepstare — plan preview");

    // At 1400 × 900 the Plan button is in view without scrolling, and the
    // empty plan panel says what to do first.
    let in_view = client
        .execute("const r = document.getElementById('plan-button').getBoundingClientRect(); return r.top >= 0 && r.bottom <= window.innerHeight;", vec![])
        .await
        .map_err(e)?;
    assert_eq!(in_view, json!(true), "the Plan button is below the fold");
    let hint = client.find(Locator::Id("hint")).await.map_err(e)?.text().await.map_err(e)?;
    assert!(hint.contains("Draw a region of interest") && hint.contains("Plan"), "{hint}");

    // Planning with nothing drawn says what is missing.
    client.find(Locator::Id("plan-button")).await.map_err(e)?.click().await.map_err(e)?;
    let status = client.find(Locator::Id("status")).await.map_err(e)?.text().await.map_err(e)?;
    assert!(status.contains("draw an ROI first"), "{status}");

    // Draw a triangle 1–2 km around the nadir by three clicks.
    let (centre, m_per_px) = ground(client).await?;
    let wanted = [[-900.0, -600.0], [1500.0, -500.0], [1200.0, 1100.0]];
    let mut mouse = MouseActions::new("mouse".into());
    for [x, y] in wanted {
        mouse = mouse
            .then(aim(centre, m_per_px, x, y))
            .then(PointerAction::Down { button: MOUSE_BUTTON_LEFT })
            .then(PointerAction::Up { button: MOUSE_BUTTON_LEFT });
    }
    client.perform_actions(mouse).await.map_err(e)?;
    // The request the page sent, and what the API answers for it.
    let (req, answer) = plan_and_compare(client, base).await?;
    let verts = req["roi"]["vertices_m"].as_array().expect("a polygon was drawn");
    assert_eq!(verts.len(), 3);
    for (v, w) in verts.iter().zip(wanted) {
        // A click lands within a pixel of where it was aimed.
        assert!(
            (v[0].as_f64().unwrap() - w[0]).abs() < 2.0 * m_per_px && (v[1].as_f64().unwrap() - w[1]).abs() < 2.0 * m_per_px,
            "{v} vs {w:?}"
        );
    }
    let cells = answer["cells"].as_array().expect("a plan").len();
    assert!(cells >= 3);

    let metrics = client.find(Locator::Id("metrics")).await.map_err(e)?.text().await.map_err(e)?;
    assert!(metrics.contains("coverage rate") && metrics.contains("100.0000 %"), "{metrics}");

    let png = client.screenshot().await.map_err(e)?;

    // A hole inside the triangle, then a second part: the page sends a
    // polygon with holes, then a multipolygon, and shows the API's cells.
    let click = |centre: [f64; 2], points: &[[f64; 2]], id: &str| {
        let mut m = MouseActions::new(id.into());
        for &[x, y] in points {
            m = m
                .then(aim(centre, m_per_px, x, y))
                .then(PointerAction::Down { button: MOUSE_BUTTON_LEFT })
                .then(PointerAction::Up { button: MOUSE_BUTTON_LEFT });
        }
        m
    };
    client.find(Locator::Id("mode-hole")).await.map_err(e)?.click().await.map_err(e)?;
    let (centre, _) = ground(client).await?;
    client.perform_actions(click(centre, &[[300.0, -200.0], [800.0, -200.0], [700.0, 300.0]], "hole")).await.map_err(e)?;
    let req = client.execute("return buildRequest();", vec![]).await.map_err(e)?;
    assert_eq!(req["roi"]["type"], "polygon", "{req}");
    assert_eq!(req["roi"]["holes_m"].as_array().map(Vec::len), Some(1), "{req}");
    client.find(Locator::Id("next-ring")).await.map_err(e)?.click().await.map_err(e)?;
    client.find(Locator::Id("mode-polygon")).await.map_err(e)?.click().await.map_err(e)?;
    let (centre, _) = ground(client).await?;
    client.perform_actions(click(centre, &[[-4000.0, 2000.0], [-3000.0, 2000.0], [-3500.0, 3000.0]], "part")).await.map_err(e)?;
    let req = client.execute("return buildRequest();", vec![]).await.map_err(e)?;
    assert_eq!(req["roi"]["type"], "multipolygon", "{req}");
    assert_eq!(req["roi"]["polygons"].as_array().map(Vec::len), Some(2), "{req}");
    let (_, answer) = plan_and_compare(client, base).await?;
    assert_eq!(answer["metrics"]["coverage_rate"], 1.0, "{answer}");

    // A circle by centre and rim, then a pasted GeoJSON polygon: the page
    // again shows exactly the API's cells for the request it sent.
    client.find(Locator::Id("clear")).await.map_err(e)?.click().await.map_err(e)?;
    client.find(Locator::Id("mode-circle")).await.map_err(e)?.click().await.map_err(e)?;
    let (centre, _) = ground(client).await?;
    let rim = MouseActions::new("mouse2".into())
        .then(aim(centre, m_per_px, 0.0, 1000.0))
        .then(PointerAction::Down { button: MOUSE_BUTTON_LEFT })
        .then(PointerAction::Up { button: MOUSE_BUTTON_LEFT })
        .then(aim(centre, m_per_px, 900.0, 1000.0))
        .then(PointerAction::Down { button: MOUSE_BUTTON_LEFT })
        .then(PointerAction::Up { button: MOUSE_BUTTON_LEFT });
    client.perform_actions(rim).await.map_err(e)?;
    let (req, _) = plan_and_compare(client, base).await?;
    assert_eq!(req["roi"]["type"], "circle");
    assert!((req["roi"]["radius_m"].as_f64().unwrap() - 900.0).abs() < 3.0 * m_per_px, "{}", req["roi"]);

    // A pan–tilt gimbal: the page sends its kind with the typed camera and
    // shows the API's cells, which give yaws; the rates name the yaw axis.
    client.find(Locator::Css("#kind option[value='yaw_pitch']")).await.map_err(e)?.click().await.map_err(e)?;
    let (req, answer) = plan_and_compare(client, base).await?;
    assert_eq!(req["profile"]["gimbal"]["kind"], "yaw_pitch", "{req}");
    assert!(answer["cells"].as_array().unwrap().iter().all(|c| c.get("yaw_deg").is_some() && c.get("roll_deg").is_none()), "{answer}");
    let axis = client.find(Locator::Css("label .outer-axis")).await.map_err(e)?.text().await.map_err(e)?;
    assert_eq!(axis, "yaw");
    client.find(Locator::Css("#kind option[value='roll_pitch']")).await.map_err(e)?.click().await.map_err(e)?;

    // Gimbal rates and a velocity: the page asks for the schedule of a moving
    // platform and shows its scan time and the platform's track.
    for (id, value) in
        [("rate-pitch", "60"), ("rate-roll", "60"), ("settle", "0.02"), ("exposure", "0.01"), ("vel-east", "30"), ("vel-north", "40")]
    {
        client.find(Locator::Id(id)).await.map_err(e)?.send_keys(value).await.map_err(e)?;
    }
    let (req, answer) = plan_and_compare(client, base).await?;
    let pair = |v: &Value| v.as_array().map(|a| a.iter().filter_map(Value::as_f64).collect::<Vec<_>>());
    assert_eq!(pair(&req["profile"]["gimbal"]["max_rate_deg_s"]), Some(vec![60.0, 60.0]));
    assert_eq!(pair(&req["platform"]["velocity_m_s"]), Some(vec![30.0, 40.0]));
    let scan = shown(client).await?.scan_time;
    assert_eq!(scan, format!("{:.3} s", answer["metrics"]["scan_time_s"].as_f64().unwrap()));
    assert_eq!(client.find_all(Locator::Css("#picture #track")).await.map_err(e)?.len(), 1);

    client.find(Locator::Id("lon")).await.map_err(e)?.send_keys("7.75").await.map_err(e)?;
    client.find(Locator::Id("lat")).await.map_err(e)?.send_keys("46.017").await.map_err(e)?;
    let ring = r#"{"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [[[7.735, 46.008], [7.768, 46.010], [7.762, 46.030], [7.735, 46.008]]]}}"#;
    client.find(Locator::Id("geojson")).await.map_err(e)?.send_keys(ring).await.map_err(e)?;
    let (req, _) = plan_and_compare(client, base).await?;
    assert_eq!(req["roi"]["type"], "geojson");
    assert_eq!(req["platform"]["position_wgs84"], json!([7.75, 46.017]));
    // With a geodetic platform the page offers the scan as a mission file.
    client.find(Locator::Id("download-plan")).await.map_err(e)?.click().await.map_err(e)?;
    client.wait().at_most(Duration::from_secs(20)).for_element(Locator::Id("plan-file")).await.map_err(e)?;
    let status = client.find(Locator::Id("status")).await.map_err(e)?.text().await.map_err(e)?;
    assert!(status.contains("stepstare.plan"), "{status}");
    let href = client.execute("return document.getElementById('plan-file').href;", vec![]).await.map_err(e)?;
    assert!(href.as_str().is_some_and(|h| h.starts_with("blob:")), "{href}");

    // On the stored terrain (the page lists it), still moving: the plan
    // flies over the terrain, its track drawn over the hillshade.
    client.find(Locator::Css(&format!("#terrain option[value='{terrain}']"))).await.map_err(e)?.click().await.map_err(e)?;
    let (req, _) = plan_and_compare(client, base).await?;
    assert_eq!(req["terrain"], json!({"type": "dem", "terrain_id": terrain}), "{req}");
    assert_eq!(pair(&req["platform"]["velocity_m_s"]), Some(vec![30.0, 40.0]));
    assert_eq!(client.find_all(Locator::Css("#picture #track")).await.map_err(e)?.len(), 1);
    assert!(client.find_all(Locator::Css("#picture #hillshade rect")).await.map_err(e)?.len() > 100);
    // A method that plans for a platform holding still is refused: the
    // page names the field once.
    client.find(Locator::Css("#method option[value='pso']")).await.map_err(e)?.click().await.map_err(e)?;
    client.execute("document.getElementById('status').textContent = '';", vec![]).await.map_err(e)?;
    client.find(Locator::Id("plan-button")).await.map_err(e)?.click().await.map_err(e)?;
    let mut status = String::new();
    for _ in 0..100 {
        status = client.find(Locator::Id("status")).await.map_err(e)?.text().await.map_err(e)?;
        if status.starts_with("422") {
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    assert!(status.starts_with("422") && status.matches("platform.velocity_m_s").count() == 1, "{status:?}");
    client.find(Locator::Css("#method option[value='ahg']")).await.map_err(e)?.click().await.map_err(e)?;
    // Holding still: the picture shows the hillshade under the footprints.
    for id in ["vel-east", "vel-north"] {
        client.find(Locator::Id(id)).await.map_err(e)?.clear().await.map_err(e)?;
    }
    let (req, answer) = plan_and_compare(client, base).await?;
    assert_eq!(req["terrain"], json!({"type": "dem", "terrain_id": terrain}), "{req}");
    assert!(answer["metrics"]["max_gsd_m"].is_number(), "{answer}");
    let shade = client.find_all(Locator::Css("#picture #hillshade rect")).await.map_err(e)?.len();
    assert!(shade > 100, "{shade} shade runs on the page");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/browser");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("preview.png"), png).unwrap();
    Ok(())
}

/// What the page shows of its last plan, read in one script so that no
/// element can be replaced between finding it and reading it (the page
/// rebuilds its picture and metrics on every answer).
struct Shown {
    status: String,
    cell_count: String,
    footprints: usize,
    scan_time: String,
}

async fn shown(client: &Client) -> Result<Shown, String> {
    let script = "const t = (id) => { const x = document.getElementById(id); return x ? x.textContent : ''; };
        return [t('status'), t('cell-count'), document.querySelectorAll('#picture .footprint').length, t('scan-time')];";
    let v = client.execute(script, vec![]).await.map_err(|x| x.to_string())?;
    let text = |i: usize| v[i].as_str().unwrap_or_default().to_string();
    Ok(Shown { status: text(0), cell_count: text(1), footprints: v[2].as_u64().unwrap_or_default() as usize, scan_time: text(3) })
}

/// The ground canvas's centre in viewport pixels, after scrolling it into
/// view, and its metres per pixel (it spans 12 km: HALF_M = 6000 m in the
/// page's script). Clicks are aimed from it in viewport coordinates rather
/// than from the element: with the element as origin, this machine's
/// Chromium (156) landed the first click two pixels off in y (the same test
/// and page at the commit that passed CI before fail the same way here).
async fn ground(client: &Client) -> Result<([f64; 2], f64), String> {
    let js = "const c = document.getElementById('ground'); c.scrollIntoView({block: 'center'}); \
              const r = c.getBoundingClientRect(); return [r.left + r.width / 2, r.top + r.height / 2, r.width];";
    let v = client.execute(js, vec![]).await.map_err(|x| x.to_string())?;
    let n = |i: usize| v[i].as_f64().ok_or_else(|| format!("canvas rect: {v}"));
    Ok(([n(0)?, n(1)?], 12000.0 / n(2)?))
}

/// A pointer move to world point (`x`, `y`) metres on the ground canvas
/// centred at `centre` (north up).
fn aim(centre: [f64; 2], m_per_px: f64, x: f64, y: f64) -> PointerAction {
    PointerAction::MoveTo { duration: None, x: centre[0] + x / m_per_px, y: centre[1] - y / m_per_px }
}

/// Press Plan, wait until the page reports the answer to that press (the
/// status is cleared first, so an earlier answer cannot pass for it), and
/// check that the page shows as many footprints as the API gives for the
/// request the page built. Returns that request and the API's answer.
async fn plan_and_compare(client: &Client, base: &str) -> Result<(Value, Value), String> {
    let e = |x: fantoccini::error::CmdError| x.to_string();
    client.execute("document.getElementById('status').textContent = '';", vec![]).await.map_err(e)?;
    client.find(Locator::Id("plan-button")).await.map_err(e)?.click().await.map_err(e)?;
    let mut page = shown(client).await?;
    for _ in 0..200 {
        if page.status.contains("stares") || page.status.contains(':') {
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
        page = shown(client).await?;
    }
    assert!(page.status.contains("stares"), "the page reported {:?}", page.status);
    let req = client.execute("return buildRequest();", vec![]).await.map_err(e)?;
    let answer: Value = reqwest::Client::new().post(format!("{base}/v1/plans")).json(&req).send().await.unwrap().json().await.unwrap();
    let cells = answer["cells"].as_array().unwrap_or_else(|| panic!("no plan: {answer}")).len();
    assert_eq!(page.footprints, cells, "footprints on the page vs cells in the API's answer for {req}");
    assert_eq!(page.cell_count, cells.to_string());
    Ok((req, answer))
}
