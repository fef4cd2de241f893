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

fn gdal(tool: &str, args: &[&str]) {
    let out = Command::new(tool).args(args).output().unwrap_or_else(|e| panic!("{tool}: {e} (apt-get install gdal-bin)"));
    assert!(out.status.success(), "{tool} {args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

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
