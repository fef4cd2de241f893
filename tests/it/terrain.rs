//! GeoTIFF terrains as GDAL writes them: every sample type, layout,
//! compression and predictor the terrain reader takes, read back sample
//! for sample against the ASCII grid GDAL started from; and what it refuses
//! (a projected CRS, several bands, bytes, too many samples), each with a
//! reason that says what to do. Needs GDAL's command-line tools
//! (`apt-get install gdal-bin`).

use std::path::{Path, PathBuf};
use std::process::Command;
use stepstare::terrain::{Dem, DemLimits, GeoTiffError, decode};

struct Dir(PathBuf);

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn scratch(name: &str) -> Dir {
    let d = std::env::temp_dir().join(format!("stepstare-terrain-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    Dir(d)
}

/// A 7 × 5 ASCII grid west of Zermatt: cell 1/1200°, lower-left corner
/// (7.7, 46.0), heights `1000 + 10·column − 3·row` with one no-data cell.
const COLS: usize = 7;
const ROWS: usize = 5;
const CELL: f64 = 1.0 / 1200.0;

fn height(col: usize, row: usize) -> Option<f64> {
    (!(col == 3 && row == 2)).then_some(1000.0 + 10.0 * col as f64 - 3.0 * row as f64)
}

fn ascii_grid(dir: &Path) -> PathBuf {
    let mut text = format!("ncols {COLS}\nnrows {ROWS}\nxllcorner 7.7\nyllcorner 46.0\ncellsize {CELL}\nNODATA_value -9999\n");
    for row in 0..ROWS {
        let line: Vec<String> = (0..COLS).map(|c| height(c, row).map_or("-9999".into(), |h| h.to_string())).collect();
        text.push_str(&line.join(" "));
        text.push('\n');
    }
    let p = dir.join("grid.asc");
    std::fs::write(&p, text).unwrap();
    p
}

use crate::common::gdal;

fn translate(dir: &Path, name: &str, options: &[&str]) -> Vec<u8> {
    let src = ascii_grid(dir);
    let out = dir.join(name);
    let mut args = vec!["-q", "-a_srs", "EPSG:4326"];
    args.extend_from_slice(options);
    args.extend_from_slice(&[src.to_str().unwrap(), out.to_str().unwrap()]);
    gdal("gdal_translate", &args);
    std::fs::read(out).unwrap()
}

/// `gdalinfo -json`'s no-data value of band 1.
fn gdal_nodata(file: &Path) -> Option<f64> {
    let out = Command::new("gdalinfo").args(["-json", file.to_str().unwrap()]).output().unwrap();
    let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    info["bands"][0]["noDataValue"].as_f64()
}

fn assert_grid(dem: &Dem, scale: f64) {
    assert_eq!((dem.width, dem.height), (COLS, ROWS));
    // Heights at pixel centres: half a cell in from the grid's corner.
    let [west, south, east, north] = dem.bounds_deg();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
    assert!(close(west, 7.7 + CELL / 2.0) && close(north, 46.0 + (ROWS as f64 - 0.5) * CELL), "{:?}", dem.bounds_deg());
    assert!(close(east, 7.7 + (COLS as f64 - 0.5) * CELL) && close(south, 46.0 + CELL / 2.0), "{:?}", dem.bounds_deg());
    for row in 0..ROWS {
        for col in 0..COLS {
            match height(col, row) {
                Some(h) => assert_eq!(dem.sample(col, row), Some((h * scale).trunc() / scale), "({col}, {row})"),
                None => assert_eq!(dem.sample(col, row), None, "({col}, {row}) has no data"),
            }
        }
    }
}

#[test]
#[ignore = "needs GDAL's tools (apt-get install gdal-bin)"]
fn reads_what_gdal_writes() {
    let dir = scratch("formats");
    let mut n = 0;
    for ty in ["Int16", "UInt16", "Int32", "Float32", "Float64"] {
        for (compress, predictors) in
            [("NONE", &["1"][..]), ("LZW", &["1", "2", "3"][..]), ("DEFLATE", &["1", "2", "3"][..]), ("PACKBITS", &["1"][..])]
        {
            for predictor in predictors {
                // Predictor 3 is for floating point only.
                if *predictor == "3" && !ty.starts_with("Float") {
                    continue;
                }
                for tiled in [false, true] {
                    let mut opts = vec!["-ot", ty, "-co"];
                    let c = format!("COMPRESS={compress}");
                    let p = format!("PREDICTOR={predictor}");
                    opts.push(&c);
                    if compress != "NONE" && compress != "PACKBITS" {
                        opts.extend_from_slice(&["-co", &p]);
                    }
                    if tiled {
                        opts.extend_from_slice(&["-co", "TILED=YES", "-co", "BLOCKXSIZE=16", "-co", "BLOCKYSIZE=16"]);
                    } else {
                        opts.extend_from_slice(&["-co", "BLOCKYSIZE=2"]);
                    }
                    let name = format!("t{n}.tif");
                    let bytes = translate(&dir.0, &name, &opts);
                    let dem =
                        decode(&bytes, DemLimits::default()).unwrap_or_else(|e| panic!("{ty} {compress} {predictor} tiled {tiled}: {e}"));
                    // The no-data value as GDAL reports it (UInt16 cannot hold -9999: GDAL writes 0).
                    assert_eq!(dem.nodata, gdal_nodata(&dir.0.join(&name)), "{ty}");
                    assert_grid(&dem, 1.0);
                    assert_eq!(dem.height_range_m(), Some([1000.0 - 12.0, 1060.0]));
                    n += 1;
                }
            }
        }
    }
    // Integers: none, LZW and DEFLATE with predictors 1 and 2, PackBits;
    // floats also predictor 3; each in strips and in tiles.
    assert_eq!(n, 3 * (1 + 2 + 2 + 1) * 2 + 2 * (1 + 3 + 3 + 1) * 2, "every combination ran");
}

#[test]
#[ignore = "needs GDAL's tools (apt-get install gdal-bin)"]
fn pixel_is_point_puts_the_samples_on_the_tie_point() {
    let dir = scratch("point");
    let bytes = translate(&dir.0, "point.tif", &["-ot", "Float32", "-mo", "AREA_OR_POINT=Point"]);
    let dem = decode(&bytes, DemLimits::default()).unwrap();
    // GDAL keeps the corner where the ASCII grid put it and stores the
    // first sample half a pixel in: either way, samples at cell centres.
    let [west, _, _, north] = dem.bounds_deg();
    assert!((west - (7.7 + CELL / 2.0)).abs() < 1e-9, "{west}");
    assert!((north - (46.0 + (ROWS as f64 - 0.5) * CELL)).abs() < 1e-9, "{north}");
    assert_eq!(dem.sample(0, 0), height(0, 0));
}

#[test]
#[ignore = "needs GDAL's tools (apt-get install gdal-bin)"]
fn refusals_say_what_was_found_and_what_to_do() {
    let dir = scratch("refusals");
    let src = translate(&dir.0, "src.tif", &["-ot", "Float32"]);
    std::fs::write(dir.0.join("src.tif"), &src).unwrap();
    let path = |n: &str| dir.0.join(n).to_str().unwrap().to_string();

    gdal("gdalwarp", &["-q", "-t_srs", "EPSG:32632", &path("src.tif"), &path("utm.tif")]);
    let e = decode(&std::fs::read(path("utm.tif")).unwrap(), DemLimits::default()).unwrap_err();
    assert!(matches!(&e, GeoTiffError::Unsupported(m) if m.contains("EPSG:32632") && m.contains("gdalwarp -t_srs EPSG:4326")), "{e}");

    gdal("gdal_translate", &["-q", "-b", "1", "-b", "1", &path("src.tif"), &path("two.tif")]);
    let e = decode(&std::fs::read(path("two.tif")).unwrap(), DemLimits::default()).unwrap_err();
    assert!(matches!(&e, GeoTiffError::Unsupported(m) if m.contains("one band") && m.contains("-b 1")), "{e}");

    gdal("gdal_translate", &["-q", "-ot", "Byte", &path("src.tif"), &path("byte.tif")]);
    let e = decode(&std::fs::read(path("byte.tif")).unwrap(), DemLimits::default()).unwrap_err();
    assert!(matches!(&e, GeoTiffError::Unsupported(m) if m.contains("bytes") && m.contains("Float32")), "{e}");

    gdal("gdal_translate", &["-q", "-a_srs", "EPSG:4269", &path("src.tif"), &path("nad83.tif")]);
    let e = decode(&std::fs::read(path("nad83.tif")).unwrap(), DemLimits::default()).unwrap_err();
    assert!(matches!(&e, GeoTiffError::Unsupported(m) if m.contains("EPSG:4269")), "{e}");

    // Limits are checked from the header, before any sample is decoded.
    let few = DemLimits { max_samples: 34, ..DemLimits::default() };
    assert!(matches!(decode(&src, few), Err(GeoTiffError::TooLarge(m)) if m.contains("7 × 5 = 35 samples")));
    let small = DemLimits { max_grid_bytes: 100, ..DemLimits::default() };
    assert!(matches!(decode(&src, small), Err(GeoTiffError::TooLarge(_))));

    // A 40000 × 40000 raster of zeros compresses to a few hundred kB: it is
    // refused by its header, within bounded memory.
    gdal(
        "gdal_create",
        &[
            "-q",
            "-of",
            "GTiff",
            "-outsize",
            "40000",
            "40000",
            "-ot",
            "Float32",
            "-a_srs",
            "EPSG:4326",
            "-a_ullr",
            "7",
            "47",
            "8",
            "46",
            "-co",
            "COMPRESS=DEFLATE",
            "-co",
            "TILED=YES",
            "-co",
            "SPARSE_OK=TRUE",
            &path("bomb.tif"),
        ],
    );
    let bomb = std::fs::read(path("bomb.tif")).unwrap();
    assert!(bomb.len() < 16 << 20, "{} bytes", bomb.len());
    let e = decode(&bomb, DemLimits::default()).unwrap_err();
    assert!(matches!(&e, GeoTiffError::TooLarge(m) if m.contains("1600000000 samples")), "{e}");
    let e = decode(&bomb, DemLimits { max_samples: u64::MAX, ..DemLimits::default() }).unwrap_err();
    assert!(matches!(&e, GeoTiffError::TooLarge(m) if m.contains("MiB")), "{e}");
}

#[test]
fn what_is_not_a_geotiff() {
    assert!(matches!(decode(b"GIF89a", DemLimits::default()), Err(GeoTiffError::NotTiff(_))));
    assert!(matches!(decode(b"II*\0\x08\0\0\0", DemLimits::default()), Err(GeoTiffError::NotTiff(_) | GeoTiffError::Corrupt(_))));
    // A plain TIFF without GeoTIFF keys has no position.
    let mut plain = std::io::Cursor::new(Vec::new());
    let mut enc = tiff::encoder::TiffEncoder::new(&mut plain).unwrap();
    enc.write_image::<tiff::encoder::colortype::Gray32Float>(2, 2, &[1.0, 2.0, 3.0, 4.0]).unwrap();
    let e = decode(plain.get_ref(), DemLimits::default()).unwrap_err();
    assert!(matches!(&e, GeoTiffError::Unsupported(m) if m.contains("no GeoTIFF keys")), "{e}");
}

/// `POST /v1/terrains` and friends on a real binary with a SQLite file:
/// the answer agrees with `gdalinfo`, the file comes back byte for byte
/// (and after a `kill -9` and a restart), a file over the JSON body limit
/// is taken, writes need the token, and each refusal has its status.
#[tokio::test]
#[ignore = "needs GDAL's tools (apt-get install gdal-bin)"]
async fn terrains_over_http() {
    use reqwest::StatusCode;
    use serde_json::Value;
    let dir = scratch("http");
    let small = translate(&dir.0, "small.tif", &["-ot", "Int16", "-co", "COMPRESS=LZW", "-co", "PREDICTOR=2"]);
    let info = {
        let out = Command::new("gdalinfo").args(["-json", dir.0.join("small.tif").to_str().unwrap()]).output().unwrap();
        serde_json::from_slice::<Value>(&out.stdout).unwrap()
    };
    let db = format!("sqlite://{}", dir.0.join("store.db").display());
    let token = [("STEPSTARE_API_TOKEN".to_string(), "t0ken".to_string())];
    let (mut server, base) = crate::common::start_binary_env(&db, &["--max-terrain-mb", "8"], &token);
    let client = reqwest::Client::new();
    let upload = |body: Vec<u8>, media: &str| {
        client.post(format!("{base}/v1/terrains")).bearer_auth("t0ken").header("content-type", media).body(body).send()
    };

    let r = upload(small.clone(), "image/tiff").await.unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let location = r.headers()["location"].to_str().unwrap().to_string();
    let t: Value = r.json().await.unwrap();
    assert_eq!(location, format!("/v1/terrains/{}", t["id"].as_str().unwrap()));
    // gdalinfo's geotransform: pixel edges; the samples sit half a pixel in.
    let gt: Vec<f64> = info["geoTransform"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let want = [gt[0] + gt[1] / 2.0, gt[3] + gt[5] * (ROWS as f64 - 0.5), gt[0] + gt[1] * (COLS as f64 - 0.5), gt[3] + gt[5] / 2.0];
    for (got, want) in t["bounds_wgs84"].as_array().unwrap().iter().zip(want) {
        assert!((got.as_f64().unwrap() - want).abs() < 1e-12, "{} vs {want:?}", t["bounds_wgs84"]);
    }
    assert_eq!(t["size"], serde_json::json!(info["size"]));
    assert_eq!(t["nodata"].as_f64(), info["bands"][0]["noDataValue"].as_f64());
    assert_eq!(t["height_range_m"], serde_json::json!([988.0, 1060.0]));
    assert_eq!(t["file_bytes"], small.len());
    let id = t["id"].as_str().unwrap().to_string();

    // A file above the JSON body limit (2 MiB) but under --max-terrain-mb.
    let big = translate(&dir.0, "big.tif", &["-ot", "Float32", "-outsize", "1000", "800", "-r", "bilinear"]);
    assert!(big.len() > 3 << 20, "{}", big.len());
    let r = upload(big, "image/tiff").await.unwrap();
    assert_eq!(r.status(), StatusCode::CREATED, "{}", r.text().await.unwrap());

    // Over --max-terrain-mb: refused from the header alone, and when the
    // length is not given, once the limit is read.
    let addr = base.trim_start_matches("http://").to_string();
    for chunked in [false, true] {
        let answer = over_the_limit(&addr, 9 << 20, chunked);
        assert!(answer.starts_with("HTTP/1.1 413"), "{answer}");
        assert!(answer.contains("--max-terrain-mb"), "{answer}");
    }
    // Not TIFF, not image/tiff, projected, no token.
    let problem = |r: reqwest::Response| async move { (r.status(), r.json::<Value>().await.unwrap()) };
    let (s, p) = problem(upload(b"GIF89a...".to_vec(), "image/tiff").await.unwrap()).await;
    assert_eq!((s, p["errors"][0]["field"].as_str()), (StatusCode::UNPROCESSABLE_ENTITY, Some("body")), "{p}");
    let (s, _) = problem(upload(small.clone(), "application/octet-stream").await.unwrap()).await;
    assert_eq!(s, StatusCode::UNSUPPORTED_MEDIA_TYPE);
    gdal("gdalwarp", &["-q", "-t_srs", "EPSG:32632", dir.0.join("small.tif").to_str().unwrap(), dir.0.join("utm.tif").to_str().unwrap()]);
    let (s, p) = problem(upload(std::fs::read(dir.0.join("utm.tif")).unwrap(), "image/tiff").await.unwrap()).await;
    assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(p["detail"].as_str().unwrap().contains("gdalwarp -t_srs EPSG:4326"), "{p}");
    let r = client.post(format!("{base}/v1/terrains")).header("content-type", "image/tiff").body(small.clone()).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::UNAUTHORIZED);

    // Read back, list, survive kill -9, delete.
    let listed: Value = client.get(format!("{base}/v1/terrains")).send().await.unwrap().json().await.unwrap();
    assert_eq!(listed.as_array().map(Vec::len), Some(2));
    assert_eq!(listed[0], t);
    let one: Value = client.get(format!("{base}{location}")).send().await.unwrap().json().await.unwrap();
    assert_eq!(one, t);
    server.kill().unwrap();
    server.wait().unwrap();
    let (mut server, base) = crate::common::start_binary_env(&db, &[], &token);
    let r = client.get(format!("{base}{location}")).header("accept", "image/tiff").send().await.unwrap();
    assert_eq!(r.headers()["content-type"], "image/tiff");
    assert_eq!(r.bytes().await.unwrap().as_ref(), &small[..], "the file comes back as it went in");
    let r = client.delete(format!("{base}{location}")).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::UNAUTHORIZED);
    let r = client.delete(format!("{base}{location}")).bearer_auth("t0ken").send().await.unwrap();
    assert_eq!(r.status(), StatusCode::NO_CONTENT);
    let r = client.get(format!("{base}/v1/terrains/{id}")).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::NOT_FOUND);
    let r = client.delete(format!("{base}/v1/terrains/{id}")).bearer_auth("t0ken").send().await.unwrap();
    assert_eq!(r.status(), StatusCode::NOT_FOUND);
    server.kill().unwrap();
    let _ = server.wait();
}

/// POSTs `len` bytes to `/v1/terrains` over a raw connection (with a
/// `Content-Length`, or chunked) and returns what the server answered. The
/// body is written from another thread, whose write fails once the server
/// has answered and closed: that is how an over-long upload ends.
fn over_the_limit(addr: &str, len: usize, chunked: bool) -> String {
    use std::io::{Read, Write};
    let mut stream = std::net::TcpStream::connect(addr).unwrap();
    stream.set_read_timeout(Some(std::time::Duration::from_secs(20))).unwrap();
    let framing = if chunked { "transfer-encoding: chunked".to_string() } else { format!("content-length: {len}") };
    write!(
        stream,
        "POST /v1/terrains HTTP/1.1\r\nhost: {addr}\r\ncontent-type: image/tiff\r\nauthorization: Bearer t0ken\r\n{framing}\r\n\r\n"
    )
    .unwrap();
    let mut writer = stream.try_clone().unwrap();
    let body = std::thread::spawn(move || {
        let block = vec![0x49u8; 64 << 10];
        let mut sent = 0;
        while sent < len {
            let ok = if chunked {
                write!(writer, "{:x}\r\n", block.len()).and_then(|_| writer.write_all(&block)).and_then(|_| writer.write_all(b"\r\n"))
            } else {
                writer.write_all(&block)
            };
            if ok.is_err() {
                return;
            }
            sent += block.len();
        }
        if chunked {
            let _ = writer.write_all(b"0\r\n\r\n");
        }
    });
    let mut answer = Vec::new();
    let mut buf = [0u8; 4096];
    while let Ok(n) = stream.read(&mut buf) {
        if n == 0 {
            break;
        }
        answer.extend_from_slice(&buf[..n]);
        if answer.windows(4).any(|w| w == b"\r\n\r\n") && answer.ends_with(b"}") {
            break;
        }
    }
    let _ = stream.shutdown(std::net::Shutdown::Both);
    let _ = body.join();
    String::from_utf8_lossy(&answer).into_owned()
}
