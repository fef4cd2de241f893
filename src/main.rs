//! `stepstare` command line: thin argument parsing over the library.

use clap::{Parser, Subcommand};
use std::io::{BufRead, Read, Write};
use std::process::ExitCode;
use stepstare::api::{self, PlanConfig, Problem};
use stepstare::coverage::PlanOptions;

#[derive(Parser)]
#[command(
    name = "stepstare",
    version,
    about = "Coverage path planning for step-stare imaging systems"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plan one request (JSON of api.md with the profile inline) from FILE or
    /// standard input and print the answer; with --jsonl, one request per line.
    Plan {
        /// Request file; standard input when absent or "-".
        file: Option<std::path::PathBuf>,
        /// Read one request per line and write one answer (or problem) per line.
        #[arg(long)]
        jsonl: bool,
        /// Refuse plans with more cells than this.
        #[arg(long, env = "STEPSTARE_MAX_CELLS", default_value_t = PlanOptions::default().max_cells)]
        max_cells: usize,
    },
}

fn answer(line: &str, cfg: &PlanConfig) -> (String, bool) {
    let result = match api::parse_plan_request(line) {
        Ok(req) => api::plan_inline(&req, cfg),
        Err(p) => Err(p),
    };
    match result {
        Ok(plan) => (
            serde_json::to_string(&plan).expect("answers serialise"),
            true,
        ),
        Err(p) => (problem_json(&p), false),
    }
}

fn problem_json(p: &Problem) -> String {
    serde_json::to_string(p).expect("problems serialise")
}

fn run_plan(
    file: Option<std::path::PathBuf>,
    jsonl: bool,
    cfg: &PlanConfig,
) -> std::io::Result<ExitCode> {
    let input: Box<dyn BufRead> = match file.as_deref() {
        Some(p) if p != std::path::Path::new("-") => {
            Box::new(std::io::BufReader::new(std::fs::File::open(p)?))
        }
        _ => Box::new(std::io::BufReader::new(std::io::stdin())),
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if jsonl {
        let mut failures = 0usize;
        for (n, line) in input.lines().enumerate() {
            let line = line?;
            if line.trim().is_empty() {
                // Keep one answer per input line, blank lines included.
                let p = Problem::malformed("empty line: expected one plan request");
                writeln!(out, "{}", problem_json(&p))?;
                failures += 1;
                continue;
            }
            let (text, ok) = answer(&line, cfg);
            if !ok {
                failures += 1;
                eprintln!("line {}: {}", n + 1, text);
            }
            writeln!(out, "{text}")?;
        }
        out.flush()?;
        if failures > 0 {
            eprintln!("{failures} request(s) failed");
        }
        Ok(ExitCode::SUCCESS)
    } else {
        let mut text = String::new();
        let mut input = input;
        input.read_to_string(&mut text)?;
        let (answer, ok) = answer(&text, cfg);
        writeln!(out, "{answer}")?;
        out.flush()?;
        if !ok {
            eprintln!("the request failed: {answer}");
        }
        Ok(if ok {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(2)
        })
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Plan {
            file,
            jsonl,
            max_cells,
        } => {
            let cfg = PlanConfig {
                plan: PlanOptions { max_cells },
                ..PlanConfig::default()
            };
            match run_plan(file, jsonl, &cfg) {
                Ok(code) => code,
                Err(e) => {
                    eprintln!("stepstare plan: {e}");
                    ExitCode::FAILURE
                }
            }
        }
    }
}
