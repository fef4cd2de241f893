//! `stepstare plan`: the service's planning without the service. Requests
//! carry their profile inline; answers are rendered exactly as over HTTP.

use super::progress;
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

/// How `stepstare plan` reads and reports.
pub struct PlanRun {
    /// Request file; standard input when absent or "-".
    pub file: Option<std::path::PathBuf>,
    /// One request per line.
    pub jsonl: bool,
    /// Also draw the plan into this file (one request only).
    pub svg: Option<std::path::PathBuf>,
    /// Lines planned at once with `jsonl`.
    pub jobs: usize,
    /// No progress bar.
    pub quiet: bool,
}

/// Run `stepstare plan`.
pub fn run(args: PlanRun, limits: &Limits) -> std::io::Result<ExitCode> {
    let from_file = args.file.as_deref().filter(|p| *p != std::path::Path::new("-"));
    let input: Box<dyn BufRead + Send> = match from_file {
        Some(p) => Box::new(std::io::BufReader::new(std::fs::File::open(p)?)),
        None => Box::new(std::io::BufReader::new(std::io::stdin())),
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if args.jsonl {
        let total = from_file.map(count_lines).transpose()?;
        let bar = progress::bar(total, "lines", args.quiet);
        let failures = jsonl(input, &mut out, args.jobs.max(1), limits, &bar)?;
        bar.finish_and_clear();
        if failures > 0 {
            eprintln!("{failures} request(s) failed");
        }
        return Ok(ExitCode::SUCCESS);
    }
    let mut text = String::new();
    let mut input = input;
    input.read_to_string(&mut text)?;
    match answer(&text, limits, args.svg.is_some()) {
        Ok((body, picture)) => {
            if let (Some(path), Some(picture)) = (args.svg, picture) {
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

/// The lines of the file at `path` (a last one without its newline counts).
fn count_lines(path: &std::path::Path) -> std::io::Result<u64> {
    let mut file = std::io::BufReader::with_capacity(1 << 16, std::fs::File::open(path)?);
    let (mut lines, mut last) = (0u64, b'\n');
    loop {
        let buf = file.fill_buf()?;
        let Some(&end) = buf.last() else { break };
        lines += buf.iter().filter(|&&b| b == b'\n').count() as u64;
        last = end;
        let n = buf.len();
        file.consume(n);
    }
    Ok(lines + u64::from(last != b'\n'))
}

/// One answer line (with its newline) for one input line; `Err` holds the
/// problem's line when the request failed.
fn answer_line(line: &str, limits: &Limits) -> Result<String, String> {
    // Keep one answer per input line, blank lines included.
    let result = if line.trim().is_empty() {
        Err(ApiError::Malformed("empty line: expected one plan request".into()))
    } else {
        answer(line, limits, false)
    };
    // Answers end with their newline already.
    result.map(|(body, _)| body).map_err(|e| e.problem().to_json() + "\n")
}

/// Plan every line of `input` on `jobs` threads and write the answers to
/// `out` in input order; the number of failed lines.
///
/// At most `4 × jobs` lines are read ahead of the last one written, so a
/// slow line holds back the memory of a few lines, not of the file.
fn jsonl(
    input: Box<dyn BufRead + Send>,
    out: &mut impl Write,
    jobs: usize,
    limits: &Limits,
    bar: &indicatif::ProgressBar,
) -> std::io::Result<usize> {
    let window = 4 * jobs;
    let (give, take) = std::sync::mpsc::sync_channel::<()>(window);
    for _ in 0..window {
        let _ = give.send(());
    }
    let take = std::sync::Mutex::new(take);
    let lines = std::sync::Mutex::new(input.lines().enumerate());
    let (done, answers) = std::sync::mpsc::channel::<(usize, std::io::Result<Result<String, String>>)>();
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            let done = done.clone();
            let (take, lines) = (&take, &lines);
            scope.spawn(move || {
                // A token per line read: the writer returns one per line
                // written.
                while take.lock().map(|t| t.recv().is_ok()).unwrap_or(false) {
                    let Some((n, line)) = lines.lock().ok().and_then(|mut l| l.next()) else { break };
                    let answer = line.map(|l| answer_line(&l, limits));
                    if done.send((n, answer)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(done);
        let mut waiting = std::collections::BTreeMap::new();
        let (mut next, mut failures) = (0usize, 0usize);
        for (n, answer) in answers {
            waiting.insert(n, answer);
            while let Some(answer) = waiting.remove(&next) {
                match answer? {
                    Ok(body) => out.write_all(body.as_bytes())?,
                    Err(problem) => {
                        failures += 1;
                        progress::note(bar, &format!("line {}: {}", next + 1, problem.trim_end()));
                        out.write_all(problem.as_bytes())?;
                    }
                }
                next += 1;
                bar.inc(1);
                let _ = give.send(());
            }
        }
        out.flush()?;
        Ok(failures)
    })
}
