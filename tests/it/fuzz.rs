//! Property test of request decoding and planning: generated requests,
//! well-formed and not, from plausible to hostile, through the same entry
//! points as the service and the CLI. Every one must end in a plan whose
//! numbers are all finite and whose coverage is what it claims, or in a
//! 4xx problem (a 504 only for the searching baselines and moving
//! platforms); never a panic or a 500. A quarter of the requests stand on
//! a terrain: a flat plane at a height, a small height grid, or a DEM.
//!
//! CI runs the default number of cases; locally, for a long run:
//! `PROPTEST_CASES=1000000 cargo test --release --test it fuzz::`.

use proptest::prelude::*;
use serde_json::{Value, json};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;
use stepstare::api::{ApiError, ProfileSource, parse_plan_request, profile_source, render};
use stepstare::budget::Budget;
use stepstare::planner::Limits;

/// Numbers that matter at the edges: ordinary sizes most of the time, and
/// zero, negatives, tiny and astronomically large values.
fn num(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        40 => lo..hi,
        1 => Just(0.0),
        1 => prop_oneof![Just(-1.0), Just(1e-300), Just(1e300), Just(-1e308), Just(1.7e308), Just(1e9), Just(1e10)],
        1 => any::<f64>().prop_filter("JSON has no NaN or infinity", |v| v.is_finite()),
    ]
}

fn pair(lo: f64, hi: f64) -> impl Strategy<Value = Value> {
    (num(lo, hi), num(lo, hi)).prop_map(|(a, b)| json!([a, b]))
}

/// A star-shaped ring: radii at sorted angles around a centre (concave in
/// general, simple unless radii degenerate).
fn star() -> impl Strategy<Value = Vec<Value>> {
    (pair(-4000.0, 4000.0), prop::collection::vec((0.0..std::f64::consts::TAU, 10.0..2500.0f64), 3..14)).prop_map(|(c, mut pts)| {
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (cx, cy) = (c[0].as_f64().unwrap_or(0.0), c[1].as_f64().unwrap_or(0.0));
        pts.iter().map(|(t, r)| json!([cx + r * t.cos(), cy + r * t.sin()])).collect()
    })
}

fn roi() -> impl Strategy<Value = Value> {
    prop_oneof![
        3 => (pair(-8000.0, 8000.0), num(10.0, 6000.0)).prop_map(|(c, r)| json!({"type": "circle", "center_m": c, "radius_m": r})),
        1 => prop::collection::vec(pair(-8000.0, 8000.0), 0..14).prop_map(|v| json!({"type": "polygon", "vertices_m": v})),
        // Convex: points on a circle in angle order.
        3 => (pair(-3000.0, 3000.0), 50.0..3000.0f64, prop::collection::vec(0.0..std::f64::consts::TAU, 3..12)).prop_map(|(c, r, mut a)| {
            a.sort_by(f64::total_cmp);
            let (cx, cy) = (c[0].as_f64().unwrap_or(0.0), c[1].as_f64().unwrap_or(0.0));
            let v: Vec<Value> = a.iter().map(|t| json!([cx + r * t.cos(), cy + r * t.sin()])).collect();
            json!({"type": "polygon", "vertices_m": v})
        }),
        1 => (pair(-180.0, 180.0), num(10.0, 5000.0)).prop_map(|(c, r)| json!({"type": "circle", "center_wgs84": c, "radius_m": r})),
        1 => prop::collection::vec(pair(-0.1, 0.1), 0..8).prop_map(|v| {
            let mut ring: Vec<Value> = v.into_iter().map(|p| json!([7.75 + p[0].as_f64().unwrap_or(0.0), 46.0 + p[1].as_f64().unwrap_or(0.0)])).collect();
            if let Some(first) = ring.first().cloned() {
                ring.push(first);
            }
            json!({"type": "geojson", "geometry": {"type": "Polygon", "coordinates": [ring]}})
        }),
        // Regions: star-shaped (concave) rings with random holes, and
        // several of them as parts; most holes and parts land badly, which
        // is the point.
        2 => (star(), prop::collection::vec(star(), 0..3)).prop_map(|(outer, holes)| json!({"type": "polygon", "vertices_m": outer, "holes_m": holes})),
        2 => prop::collection::vec((star(), prop::collection::vec(star(), 0..2)), 0..5).prop_map(|parts| {
            let polygons: Vec<Value> = parts.into_iter().map(|(v, h)| json!({"vertices_m": v, "holes_m": h})).collect();
            json!({"type": "multipolygon", "polygons": polygons})
        }),
        1 => prop::collection::vec(prop::collection::vec(prop::collection::vec(pair(-0.1, 0.1), 0..6), 0..3), 0..3).prop_map(|polys| {
            let coords: Vec<Value> = polys
                .into_iter()
                .map(|rings| {
                    let rings: Vec<Value> = rings
                        .into_iter()
                        .map(|v| {
                            let mut ring: Vec<Value> =
                                v.into_iter().map(|p| json!([7.75 + p[0].as_f64().unwrap_or(0.0), 46.0 + p[1].as_f64().unwrap_or(0.0)])).collect();
                            if let Some(first) = ring.first().cloned() {
                                ring.push(first);
                            }
                            Value::Array(ring)
                        })
                        .collect();
                    Value::Array(rings)
                })
                .collect();
            json!({"type": "geojson", "geometry": {"type": "MultiPolygon", "coordinates": coords}})
        }),
        1 => any::<u8>().prop_map(|k| {
            let kind = ["circle", "polygon", "square", "geojson", "multipolygon"][usize::from(k % 5)];
            json!({"type": kind})
        }),
    ]
}

fn limits_deg() -> impl Strategy<Value = Value> {
    prop_oneof![
        3 => (-90.0..0.0f64, 0.0..90.0f64).prop_map(|(a, b)| json!([a, b])),
        1 => pair(-100.0, 100.0),
    ]
}

fn profile() -> impl Strategy<Value = Value> {
    (
        num(5.0, 300.0),
        num(2.0, 30.0),
        0u32..4000,
        0u32..4000,
        prop::option::of((limits_deg(), limits_deg())),
        prop::option::of(num(0.3, 20.0)),
    )
        .prop_map(|(f, p, nx, ny, g, t)| {
            let mut v = json!({"camera": {"focal_length_mm": f, "pixel_size_um": p, "pixels_x": nx, "pixels_y": ny}});
            if let Some((pl, rl)) = g {
                v["gimbal"] = json!({"pitch_limits_deg": pl, "roll_limits_deg": rl});
            }
            // A timing model on about half of the profiles.
            if nx % 2 == 0 {
                let r = 10.0 + f64::from(ny % 200);
                v["gimbal"]["max_rate_deg_s"] = json!([r, r * 0.7]);
                if ny % 3 == 0 {
                    v["gimbal"]["max_accel_deg_s2"] = json!([4.0 * r, 3.0 * r]);
                }
                v["gimbal"]["settle_s"] = json!(f64::from(nx % 7) * 0.01);
                v["camera"]["exposure_s"] = json!(f64::from(ny % 5) * 0.01);
            }
            if let Some(t) = t {
                v["resolution_threshold_m"] = json!(t);
            }
            // Every gimbal kind, and a name that is none; a pan-tilt gimbal
            // mostly with a yaw range instead of a roll range.
            match (nx / 7) % 8 {
                4 => v["gimbal"]["kind"] = json!("pitch_roll"),
                5 | 6 => {
                    v["gimbal"]["kind"] = json!("yaw_pitch");
                    if let Some(obj) = v["gimbal"].as_object_mut()
                        && ny % 4 != 0
                        && let Some(rl) = obj.remove("roll_limits_deg")
                    {
                        obj.insert("yaw_limits_deg".into(), if ny % 3 == 0 { json!([-400.0, 400.0]) } else { rl });
                    }
                }
                7 => v["gimbal"]["kind"] = json!(if ny % 2 == 0 { "pan_tilt" } else { "" }),
                _ => {}
            }
            v
        })
}

/// Mostly the methods, the cheap ones most; now and then a name that is none.
const METHODS: [&str; 16] = [
    "ahg",
    "ahg",
    "ahg",
    "ahg",
    "grid_fill",
    "shg_fill",
    "grid_dco",
    "ahg",
    "grid_dco",
    "shg_fill",
    "flood_fill",
    "pso",
    "sidewinder",
    "fewest_cells",
    "grid_fill",
    "AHG",
];
const PATHS: [&str; 7] = ["none", "boustrophedon", "tour", "tour", "none", "tour", "circle"];

/// A plan request's ground: a flat plane at some height, or a small height
/// grid (rows of 2–9 samples, some without data, spacings from hostile to
/// kilometres) placed where the ROIs are, or a stored DEM.
fn terrain() -> impl Strategy<Value = Value> {
    let height = prop_oneof![12 => num(-100.0, 2500.0).prop_map(|h| json!(h)), 1 => Just(Value::Null)];
    let rows = (2usize..10, 2usize..10).prop_flat_map(move |(nx, ny)| prop::collection::vec(prop::collection::vec(height.clone(), nx), ny));
    prop_oneof![
        1 => num(-500.0, 4000.0).prop_map(|z| json!({"type": "flat", "elevation_m": z})),
        4 => (pair(-8000.0, -2000.0), num(1.0, 1500.0), num(1.0, 1500.0), rows)
            .prop_map(|(o, dx, dy, rows)| json!({"type": "grid", "origin_m": o, "spacing_m": [dx, dy], "heights_m": rows})),
        1 => Just(json!({"type": "dem", "terrain_id": "nope"})),
    ]
}

fn request() -> impl Strategy<Value = Value> {
    let seed = prop_oneof![4 => (0..i64::MAX).prop_map(|s| s as u64), 1 => any::<u64>()];
    let wgs84 = prop_oneof![4 => (-179.0..179.0f64, -80.0..80.0f64).prop_map(|(a, b)| json!([a, b])), 1 => pair(-400.0, 400.0)];
    let position = prop_oneof![
        2 => Just(None),
        2 => pair(-3000.0, 3000.0).prop_map(|p| Some(("position_m", p))),
        1 => wgs84.prop_map(|p| Some(("position_wgs84", p))),
    ];
    let parts = (profile(), num(100.0, 20000.0), num(-360.0, 360.0), position, roi(), 0usize..METHODS.len(), 0usize..PATHS.len());
    (parts, any::<bool>(), seed, 0u8..16, terrain(), 0u8..4)
        .prop_map(|((prof, alt, heading, pos, roi, m, p), fp, seed, extra, terrain, altitude)| {
            let mut platform = json!({"altitude_m": alt, "heading_deg": heading});
            if let Some((key, pos)) = pos {
                platform[key] = pos;
            }
            if extra % 3 == 0 {
                let (a, b) = ((seed % 161) as f64 - 80.0, ((seed >> 8) % 161) as f64 - 80.0);
                platform["velocity_m_s"] = json!([a, b]);
            }
            let mut v = json!({"profile": prof, "platform": platform, "roi": roi, "method": METHODS[m], "path": PATHS[p], "include_footprints": fp});
            if extra % 4 == 1 {
                v["path_cost"] = json!(["angle", "time", "fast"][(seed % 3) as usize]);
            }
            match extra {
                3 => v["seed"] = json!(seed),
                4 => v["format"] = json!("geojson"),
                13 => v["format"] = json!("qgc_plan"),
                14 => {
                    v["format"] = json!("qgc_plan");
                    v["mission"] = json!({"pointing": "mount_control"});
                }
                5 => v["profile_id"] = json!("x"),
                6 => v["roi"] = json!([1, 2, 3]),
                7 => v["platform"]["altitude_m"] = json!("high"),
                8 | 10 | 11 | 15 => {
                    // Mostly one height, above the datum or the ground,
                    // sometimes both or neither (a 422 on a terrain).
                    let a = v["platform"].as_object_mut().unwrap();
                    match altitude {
                        0 | 1 => {
                            a.remove("altitude_m");
                            a.insert("altitude_amsl_m".into(), json!(alt));
                        }
                        2 => {
                            a.insert("altitude_amsl_m".into(), json!(alt));
                        }
                        _ if extra == 15 => {
                            a.remove("altitude_m");
                        }
                        _ => {}
                    }
                    v["terrain"] = terrain;
                    if extra == 11
                        && let Some(last) = v["terrain"]["heights_m"].as_array_mut().and_then(|r| r.last_mut()).and_then(Value::as_array_mut)
                    {
                        // Rows of unequal length.
                        last.pop();
                    }
                }
                _ => {}
            }
            v
        })
}

/// Every number finite, and no `null` (which is how serde writes a NaN),
/// except where a mission's unused params are `null` by the format.
fn all_finite(v: &Value, null_ok: bool) -> bool {
    match v {
        Value::Null => null_ok,
        Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        Value::Array(a) => a.iter().all(|x| all_finite(x, null_ok)),
        Value::Object(o) => o.values().all(|x| all_finite(x, null_ok)),
        _ => true,
    }
}

fn limits() -> Limits {
    let mut l = Limits::default();
    l.coverage.max_cells = 400;
    l.coverage.pso.particles = 6;
    l.coverage.pso.iterations = 15;
    l.coverage.pso.time_budget = Duration::from_millis(300);
    l
}

/// Outcomes so far: plans, problems by status class (printed every 10 000 cases).
static PLANS: AtomicUsize = AtomicUsize::new(0);
static PROBLEMS: AtomicUsize = AtomicUsize::new(0);
/// Plans made on a terrain grid (printed with the others).
static TERRAIN_PLANS: AtomicUsize = AtomicUsize::new(0);

fn tally(plan: bool) {
    let (p, q) = if plan {
        (PLANS.fetch_add(1, Ordering::Relaxed) + 1, PROBLEMS.load(Ordering::Relaxed))
    } else {
        (PLANS.load(Ordering::Relaxed), PROBLEMS.fetch_add(1, Ordering::Relaxed) + 1)
    };
    if (p + q).is_multiple_of(10_000) {
        eprintln!("{} requests: {p} plans ({} on a terrain), {q} problems", p + q, TERRAIN_PLANS.load(Ordering::Relaxed));
    }
}

fn check(text: &str) -> Result<(), TestCaseError> {
    let outcome = parse_plan_request(text).and_then(|req| {
        let profile = match profile_source(&req)? {
            ProfileSource::Inline(p) => p.clone(),
            ProfileSource::Stored(_) => return Err(ApiError::NotFound("no store".into())),
        };
        let (planned, output) = stepstare::api::plan(&req, &profile, None, &limits(), &Budget::within(Duration::from_secs(3)))?;
        Ok((output, planned))
    });
    match outcome {
        Ok((output, planned)) => {
            tally(true);
            let format = output.format;
            let body = render(&planned, &output).map_err(|e| TestCaseError::fail(format!("render failed: {e:?}")))?;
            let v: Value = serde_json::from_str(&body.body).map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert!(all_finite(&v, format == stepstare::api::dto::OutputFormat::QgcPlan), "a non-finite number in {body:?}");
            prop_assert!((0.0..=1.0).contains(&planned.coverage_rate));
            prop_assert_eq!(planned.footprints.len(), planned.coverage.cells.len());
            if let Some(t) = &planned.terrain {
                prop_assert!((0.0..=1.0).contains(&t.occluded_fraction), "occluded {}", t.occluded_fraction);
                prop_assert_eq!(t.aims.len(), planned.coverage.cells.len());
                prop_assert_eq!(t.footprints.len(), planned.coverage.cells.len());
                prop_assert!(t.max_gsd.is_finite() && t.max_gsd > 0.0, "max_gsd {}", t.max_gsd);
                TERRAIN_PLANS.fetch_add(1, Ordering::Relaxed);
            }
            if let Some(p) = &planned.path {
                let mut order = p.order.clone();
                order.sort_unstable();
                prop_assert_eq!(order, (0..planned.coverage.cells.len()).collect::<Vec<_>>());
            }
        }
        Err(e) => {
            tally(false);
            let p = e.clone().problem();
            if std::env::var_os("FUZZ_SHOW_PROBLEMS").is_some() {
                eprintln!("problem: {}", p.errors.first().map_or(p.detail.as_str(), |e| e.field.as_str()));
            }
            // The searching baselines and the moving-platform loop may run
            // out of the 3 s budget on big ROIs.
            let searching = text.contains("\"pso\"") || text.contains("\"sidewinder\"") || text.contains("velocity_m_s");
            prop_assert!(matches!(p.status, 400 | 404 | 422) || (p.status == 504 && searching), "{} for {text}: {}", p.status, p.detail);
            prop_assert!(!p.detail.is_empty());
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn every_generated_request_is_a_plan_or_a_problem(req in request()) {
        check(&req.to_string())?;
    }

    #[test]
    fn arbitrary_text_is_a_problem_never_a_panic(text in "\\PC{0,200}") {
        let parsed = parse_plan_request(&text);
        prop_assert!(parsed.is_err() || text.trim_start().starts_with('{'), "{:?}", parsed);
    }
}
