//! `stepstare plan`: the service's planning without the service. Requests
//! carry their profile inline; answers are rendered exactly as over HTTP.

use std::io::{BufRead, Read, Write};
use std::process::ExitCode;
use stepstare::api::plan::{Limits, ProfileSource, plan, profile_source};
use stepstare::api::{ApiError, Planned, parse_plan_request, render};
use stepstare::budget::Budget;

/// Plan one request line; `Err` is the problem of a failed one.
fn planned(text: &str, limits: &Limits) -> Result<Planned, ApiError> {
    let req = parse_plan_request(text)?;
    let profile = match profile_source(&req)? {
        ProfileSource::Inline(p) => p,
        ProfileSource::Stored(id) => {
            return Err(ApiError::NotFound(format!(
                "no stored profile {id:?} here: the command line has no profile store; give the profile inline as \"profile\""
            )));
        }
    };
    plan(&req, profile, limits, &Budget::unlimited())
}

/// One answer line and whether it is a plan.
fn answer(text: &str, limits: &Limits, svg: Option<&std::path::Path>) -> std::io::Result<(String, bool)> {
    let rendered = planned(text, limits).and_then(|p| {
        let body = render(&p, p.format)?.body;
        let picture = svg.map(|_| stepstare::api::svg::render(&p)).transpose()?;
        Ok((body, picture))
    });
    match rendered {
        Ok((body, picture)) => {
            if let (Some(path), Some(picture)) = (svg, picture) {
                std::fs::write(path, picture)?;
            }
            Ok((body, true))
        }
        Err(e) => Ok((e.problem().to_json(), false)),
    }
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
            let (text, ok) = if line.trim().is_empty() {
                // Keep one answer per input line, blank lines included.
                (ApiError::Malformed("empty line: expected one plan request".into()).problem().to_json(), false)
            } else {
                answer(&line, limits, None)?
            };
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
        let (body, ok) = answer(&text, limits, svg.as_deref())?;
        writeln!(out, "{body}")?;
        out.flush()?;
        if !ok {
            eprintln!("the request failed: {body}");
        }
        Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(2) })
    }
}
