//! `stepstare plan`: the service's planning without the service. Requests
//! carry their profile inline; answers are rendered exactly as over HTTP.

use std::io::{BufRead, Read, Write};
use std::process::ExitCode;
use stepstare::api::render::{render, svg};
use stepstare::api::{self, ApiError, ProfileSource, parse_plan_request, profile_source};
use stepstare::budget::Budget;
use stepstare::planner::Limits;

/// One answer (the rendered body, and the picture when `svg` asks for
/// one), or the problem of a failed request.
fn answer(text: &str, limits: &Limits, svg: bool) -> Result<(String, Option<String>), ApiError> {
    let req = parse_plan_request(text)?;
    let profile = match profile_source(&req)? {
        ProfileSource::Inline(p) => p,
        ProfileSource::Stored(id) => {
            return Err(ApiError::NotFound(format!(
                "no stored profile {id:?} here: the command line has no profile store; give the profile inline as \"profile\""
            )));
        }
    };
    let (planned, output) = api::plan(&req, profile, None, limits, &Budget::unlimited())?;
    let picture = svg.then(|| svg::render(&planned)).transpose()?;
    Ok((render(&planned, &output)?.body, picture))
}

/// Run `stepstare plan`.
pub fn run(file: Option<std::path::PathBuf>, jsonl: bool, svg: Option<std::path::PathBuf>, limits: &Limits) -> std::io::Result<ExitCode> {
    let input: Box<dyn BufRead> = match file.as_deref() {
        Some(p) if p != std::path::Path::new("-") => Box::new(std::io::BufReader::new(std::fs::File::open(p)?)),
        _ => Box::new(std::io::BufReader::new(std::io::stdin())),
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if jsonl {
        let mut failures = 0usize;
        for (n, line) in input.lines().enumerate() {
            let line = line?;
            // Keep one answer per input line, blank lines included.
            let result = if line.trim().is_empty() {
                Err(ApiError::Malformed("empty line: expected one plan request".into()))
            } else {
                answer(&line, limits, false)
            };
            match result {
                // Answers end with their newline already.
                Ok((body, _)) => write!(out, "{body}")?,
                Err(e) => {
                    let text = e.problem().to_json();
                    failures += 1;
                    eprintln!("line {}: {}", n + 1, text);
                    writeln!(out, "{text}")?;
                }
            }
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
        match answer(&text, limits, svg.is_some()) {
            Ok((body, picture)) => {
                if let (Some(path), Some(picture)) = (svg, picture) {
                    std::fs::write(path, picture)?;
                }
                write!(out, "{body}")?;
                out.flush()?;
                Ok(ExitCode::SUCCESS)
            }
            Err(e) => {
                let text = e.problem().to_json();
                writeln!(out, "{text}")?;
                out.flush()?;
                eprintln!("the request failed: {text}");
                Ok(ExitCode::from(2))
            }
        }
    }
}
