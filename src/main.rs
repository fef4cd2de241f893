//! `stepstare` command line: thin argument parsing over the library, one
//! command per file under `cli/`.

// An `ApiError` travels only on the error path, once per request (see src/api).
#![allow(clippy::result_large_err)]

mod cli;

// A plan answer makes hundreds of small allocations (cells, footprints,
// clipped pieces, JSON): mimalloc cut the load test's CPU per plan by about
// a fifth against glibc's malloc (docs/performance.md).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use clap::{Parser, Subcommand};
use cli::serve::ServeArgs;
use std::process::ExitCode;
use stepstare::coverage::PlanOptions;
use stepstare::planner::Limits;

#[derive(Parser)]
#[command(name = "stepstare", version, about = "Coverage path planning for step-stare imaging systems")]
struct Cli {
    /// What to do; `serve` when absent.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run the HTTP planning service.
    Serve(ServeArgs),
    /// Print the OpenAPI document (as served at /openapi.json).
    Openapi,
    /// Exit 0 when the service answers 2xx at URL (for container health checks).
    Healthcheck {
        /// The URL to GET.
        #[arg(long, default_value = "http://127.0.0.1:8080/healthz")]
        url: String,
    },
    /// Plan one request (the body of POST /v1/plans, with the profile inline)
    /// from FILE or standard input and print the answer; with --jsonl, one
    /// request per line.
    Plan {
        /// Request file; standard input when absent or "-".
        file: Option<std::path::PathBuf>,
        /// Read one request per line and write one answer (or problem) per line.
        #[arg(long)]
        jsonl: bool,
        /// Also draw the plan as an SVG picture into this file (one request only).
        #[arg(long, conflicts_with = "jsonl")]
        svg: Option<std::path::PathBuf>,
        /// With --jsonl, lines planned at once (default: the machine's
        /// cores); answers stay in input order.
        #[arg(long, requires = "jsonl", value_parser = clap::value_parser!(u16).range(1..))]
        jobs: Option<u16>,
        /// No progress bar (it is drawn on standard error only when that is
        /// a terminal).
        #[arg(long)]
        quiet: bool,
        /// Refuse plans with more cells than this.
        #[arg(long, env = "STEPSTARE_MAX_CELLS", default_value_t = PlanOptions::default().max_cells)]
        max_cells: usize,
        /// Refuse `sidewinder` plans estimated at more cells than this (its
        /// time grows with the square of its cells: 150 take about a second).
        #[arg(long, env = "STEPSTARE_SIDEWINDER_MAX_CELLS", default_value_t = PlanOptions::default().sidewinder_max_cells)]
        sidewinder_max_cells: usize,
    },
    /// Regenerate the paper's experiments: draw the Sec. 5.1 dataset, run
    /// every method with both paths, write DIR/report.md (Tables 2-7,
    /// Fig. 13, headline claims) and DIR/dataset.json.
    Reproduce {
        /// Seed of the dataset (and of PSO).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Samples per group and ROI type (the paper: 40).
        #[arg(long, default_value_t = 40, value_parser = clap::value_parser!(u32).range(1..=10_000))]
        per_group: u32,
        /// Regions per family in the region table (each is planned with
        /// AHG and `fewest_cells`: a few hundred milliseconds a family).
        #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u32).range(1..=10_000))]
        regions: u32,
        /// Output directory (created when missing).
        #[arg(long, default_value = "reproduction")]
        out: std::path::PathBuf,
        /// A GeoTIFF DEM (EPSG:4326) for the terrain table: 12 ROIs north-east
        /// of a platform over the DEM's centre, planned on the terrain and on
        /// the plane at their mean height (without it, no terrain table).
        #[arg(long, value_name = "GEOTIFF")]
        dem: Option<std::path::PathBuf>,
        /// No progress bar (it is drawn on standard error only when that is
        /// a terminal).
        #[arg(long)]
        quiet: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = match cli.command {
        Some(c) => c,
        // No subcommand: serve with the defaults (and the environment).
        None => match Cli::try_parse_from(["stepstare", "serve"]) {
            Ok(Cli { command: Some(c) }) => c,
            Ok(_) => unreachable!("serve parses to a command"),
            Err(e) => e.exit(),
        },
    };
    match command {
        Command::Serve(args) => cli::serve::run(args),
        Command::Healthcheck { url } => cli::healthcheck::run(&url),
        Command::Openapi => {
            print!("{}", stepstare::api::http::openapi_json());
            ExitCode::SUCCESS
        }
        Command::Reproduce { seed, per_group, regions, out, dem, quiet } => {
            match cli::reproduce::reproduce(seed, per_group as usize, regions as usize, &out, dem.as_deref(), quiet) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("stepstare reproduce: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Plan { file, jsonl, svg, jobs, quiet, max_cells, sidewinder_max_cells } => {
            let mut limits = Limits::default();
            limits.coverage.max_cells = max_cells;
            limits.coverage.sidewinder_max_cells = sidewinder_max_cells;
            let jobs = jobs.map_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()), usize::from);
            match cli::plan::run(cli::plan::PlanRun { file, jsonl, svg, jobs, quiet }, &limits) {
                Ok(code) => code,
                Err(e) => {
                    eprintln!("stepstare plan: {e}");
                    ExitCode::FAILURE
                }
            }
        }
    }
}
