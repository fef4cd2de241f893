//! `stepstare reproduce`: the paper's experiments on a drawn dataset.

use stepstare::planner::Limits;

/// Draw the dataset, run every method, write `report.md` and `dataset.json` into `out`.
/// `regions` is the number of regions per family in the region table.
/// `dem`, a GeoTIFF, adds the terrain table. `quiet` hides the progress bar.
pub fn reproduce(
    seed: u64,
    per_group: usize,
    regions: usize,
    out: &std::path::Path,
    dem: Option<&std::path::Path>,
    quiet: bool,
) -> Result<(), String> {
    use stepstare::experiment::{RunInfo, report, run_sample};
    let start = std::time::Instant::now();
    // A DEM that cannot be read is refused before the long part.
    let terrain = dem.map(terrain_cases).transpose()?;
    eprintln!("drawing the dataset (seed {seed}, {per_group} per group and type)...");
    let data = stepstare::dataset::generate(seed, per_group).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    // Field order as in docs/api.md's "Dataset file".
    #[derive(serde::Serialize)]
    struct Entry {
        id: usize,
        group: usize,
        ahg_cells: usize,
        roi: stepstare::api::dto::RoiDto,
    }
    let dataset: Vec<Entry> = data
        .iter()
        .map(|s| Entry { id: s.id, group: s.group, ahg_cells: s.ahg_cells, roi: stepstare::api::dto::RoiDto::from_domain(&s.roi) })
        .collect();
    let path = out.join("dataset.json");
    let text = serde_json::to_string_pretty(&dataset).map_err(|e| e.to_string())?;
    std::fs::write(&path, text + "\n").map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let mut limits = Limits::default();
    limits.coverage.pso.seed = seed;
    // The budget is a safety net only: a run that hit it would not be
    // reproducible, and no Table 1 sample comes near it.
    limits.coverage.pso.time_budget = std::time::Duration::from_secs(60);
    let bar = super::progress::bar(Some(data.len() as u64), "samples", quiet);
    let mut results = Vec::with_capacity(data.len());
    for s in &data {
        bar.set_message(format!("{} group {}", s.kind.name(), s.group));
        results.push(run_sample(s, &limits));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let mut command = format!("stepstare reproduce --seed {seed} --per-group {per_group} --regions {regions} --out {}", out.display());
    if let Some(dem) = dem {
        command += &format!(" --dem {}", dem.display());
    }
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let info = RunInfo { command, seed, per_group, cpus, seconds: start.elapsed().as_secs_f64() };
    let path = out.join("report.md");
    eprintln!("planning the moving-platform table...");
    let mut text = report(&results, &info) + "\n" + &stepstare::experiment::motion::speed_table(&data, &limits);
    eprintln!("planning the region table...");
    let measured = stepstare::experiment::regions::run(seed, regions, &Limits::default());
    text += "\n";
    text += &stepstare::experiment::regions::table(&measured, &format!("{} (seed {seed}, {regions} per family)", info.command));
    eprintln!("planning the kinematics table...");
    text += "\n";
    text += &stepstare::experiment::kinds::table(&stepstare::experiment::kinds::run(&data, &Limits::default()), &info.command);
    if let Some((cases, source)) = terrain {
        eprintln!("planning the terrain table...");
        let rows = stepstare::experiment::terrain::run(&cases.0, &Limits::default(), cases.1)?;
        text += "\n";
        text += &stepstare::experiment::terrain::table(&rows, &source);
    }
    std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    eprintln!("wrote {} and {} ({} samples, {:.1} s)", path.display(), out.join("dataset.json").display(), data.len(), info.seconds);
    Ok(())
}

/// The terrain table's cases on the GeoTIFF at `path`, the platform over
/// its centre, with the sampling step of the visible points (a third of the
/// DEM's spacing) and the table's source line.
type TerrainCases = ((Vec<stepstare::experiment::terrain::Case>, f64), String);

fn terrain_cases(path: &std::path::Path) -> Result<TerrainCases, String> {
    use stepstare::experiment::terrain;
    use stepstare::terrain::{DemLimits, HeightGrid, decode};
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let dem = decode(&bytes, DemLimits::default()).map_err(|e| format!("{}: {e}", path.display()))?;
    let grid = std::sync::Arc::new(HeightGrid::from_dem(&dem).map_err(|e| format!("{}: {e}", path.display()))?);
    let [west, south, east, north] = dem.bounds_deg();
    let centre = [(west + east) / 2.0, (south + north) / 2.0];
    let cases = terrain::cases(&grid, centre)
        .ok_or_else(|| format!("{}: the table's ROIs (up to 5 km north-east of its centre) leave the DEM's data", path.display()))?;
    let spacing_m = dem.spacing_deg[1] * 111_132.0;
    let step = spacing_m / 3.0;
    let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
    let source = format!(
        "On `{name}` ({} × {} samples, {spacing_m:.1} m apart north–south), the platform over its centre ({:.4}°, {:.4}°); visible points every {step:.1} m",
        dem.width, dem.height, centre[0], centre[1]
    );
    Ok(((cases, step), source))
}
