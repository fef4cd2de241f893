//! The same rows driven by wrk (the issue's second load generator): a C
//! client whose own CPU per request is a fraction of ours, so on two
//! shared cores the server gets more of them.
//!
//! wrk runs `-t2 -c<connections>` against the server already started, with
//! a Lua script that cycles through the row's bodies (each thread from its
//! own offset, as the closed loops here do). Its latencies are its own
//! percentiles, not ours.

use bytes::Bytes;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

/// What wrk reports for one run.
#[derive(Debug)]
pub struct WrkOutcome {
    pub rps: f64,
    pub p50_ms: f64,
    pub p90_ms: f64,
    pub p99_ms: f64,
    /// Socket errors plus answers that were not 2xx or 3xx.
    pub errors: u64,
}

/// The Lua script: the bodies come from the file `BODIES` names, one per
/// line; each of wrk's threads starts at its own offset.
const SCRIPT: &str = r#"local bodies = {}
for line in io.lines(os.getenv("BODIES")) do bodies[#bodies + 1] = line end
local threads = 0
function setup(thread) thread:set("offset", threads * 7919); threads = threads + 1 end
local k = 0
function request()
  k = k + 1
  return wrk.format("POST", "/v1/plans", {["Content-Type"] = "application/json"}, bodies[((offset or 0) + k) % #bodies + 1])
end
"#;

/// Writes the script and each row's bodies (JSON without line breaks, one
/// per line) into `dir`: the script's path and, per row, its bodies' path.
pub fn write_files(dir: &Path, rows: &[(&str, &[Bytes])]) -> Result<(PathBuf, Vec<PathBuf>), String> {
    let write = |name: &str, text: &[u8]| {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok::<_, String>(path)
    };
    let script = write("cycle.lua", SCRIPT.as_bytes())?;
    let mut paths = Vec::with_capacity(rows.len());
    for (name, bodies) in rows {
        let mut text = Vec::new();
        for b in *bodies {
            if b.contains(&b'\n') {
                return Err(format!("a {name} body has a line break"));
            }
            text.extend_from_slice(b);
            text.push(b'\n');
        }
        paths.push(write(&format!("{name}.jsonl"), &text)?);
    }
    Ok((script, paths))
}

/// Runs wrk for `duration` (whole seconds, at least one, as wrk takes them)
/// on `connections` connections: `GET /healthz` without `bodies`, else
/// `script`'s `POST /v1/plans` of those bodies.
pub fn run(
    wrk: &Path,
    script: &Path,
    addr: &str,
    bodies: Option<&Path>,
    connections: usize,
    duration: Duration,
) -> Result<WrkOutcome, String> {
    let seconds = duration.as_secs_f64().ceil().max(1.0) as u64;
    let mut cmd = Command::new(wrk);
    cmd.args(["-t2", &format!("-c{connections}"), &format!("-d{seconds}s"), "--latency"]);
    match bodies {
        Some(b) => {
            cmd.env("BODIES", b).arg("-s").arg(script).arg(format!("http://{addr}/"));
        }
        None => {
            cmd.arg(format!("http://{addr}/healthz"));
        }
    }
    let out = cmd.output().map_err(|e| format!("cannot run {}: {e}", wrk.display()))?;
    let text = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        return Err(format!("{} failed: {}{}", wrk.display(), text, String::from_utf8_lossy(&out.stderr)));
    }
    parse(&text)
}

/// A wrk latency such as `339.00us`, `1.88ms` or `2.01s`, in ms.
fn latency_ms(s: &str) -> Option<f64> {
    let (num, factor) = if let Some(n) = s.strip_suffix("us") {
        (n, 1e-3)
    } else if let Some(n) = s.strip_suffix("ms") {
        (n, 1.0)
    } else if let Some(n) = s.strip_suffix('s') {
        (n, 1e3)
    } else if let Some(n) = s.strip_suffix('m') {
        (n, 60e3)
    } else {
        return None;
    };
    num.parse::<f64>().ok().map(|v| v * factor)
}

/// Reads wrk's `--latency` report.
fn parse(text: &str) -> Result<WrkOutcome, String> {
    let mut o = WrkOutcome { rps: f64::NAN, p50_ms: f64::NAN, p90_ms: f64::NAN, p99_ms: f64::NAN, errors: 0 };
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["Requests/sec:", v] => o.rps = v.parse().map_err(|_| format!("wrk: bad rate in {line:?}"))?,
            [q @ ("50%" | "90%" | "99%"), v] => {
                let ms = latency_ms(v).ok_or_else(|| format!("wrk: bad latency in {line:?}"))?;
                match *q {
                    "50%" => o.p50_ms = ms,
                    "90%" => o.p90_ms = ms,
                    _ => o.p99_ms = ms,
                }
            }
            ["Non-2xx", "or", "3xx", "responses:", n] => o.errors += n.parse::<u64>().map_err(|_| format!("wrk: bad count in {line:?}"))?,
            ["Socket", "errors:", rest @ ..] => {
                // "connect 0, read 0, write 0, timeout 0"
                for pair in rest.chunks(2) {
                    if let [_, n] = pair {
                        o.errors += n.trim_end_matches(',').parse::<u64>().map_err(|_| format!("wrk: bad count in {line:?}"))?;
                    }
                }
            }
            _ => {}
        }
    }
    if o.rps.is_nan() || o.p50_ms.is_nan() || o.p99_ms.is_nan() {
        return Err(format!("wrk's report lacks a rate or a latency: {text}"));
    }
    Ok(o)
}

#[cfg(test)]
mod tests {
    use super::*;

    const REPORT: &str = "Running 4s test @ http://127.0.0.1:18080/
  2 threads and 16 connections
  Thread Stats   Avg      Stdev     Max   +/- Stdev
    Latency     1.60ms    1.00ms  12.45ms   78.43%
    Req/Sec     5.45k   380.70     6.19k    72.50%
  Latency Distribution
     50%    1.40ms
     75%    1.91ms
     90%  862.00us
     99%    1.02s
  43525 requests in 4.01s, 94.40MB read
  Socket errors: connect 0, read 2, write 0, timeout 1
  Non-2xx or 3xx responses: 4
Requests/sec:  10848.57
Transfer/sec:     23.54MB
";

    #[test]
    fn reads_rates_latencies_in_every_unit_and_errors() {
        let o = parse(REPORT).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9 * b;
        assert!(close(o.rps, 10848.57) && close(o.p50_ms, 1.40) && close(o.p90_ms, 0.862) && close(o.p99_ms, 1020.0), "{o:?}");
        assert_eq!(o.errors, 7);
    }

    #[test]
    fn a_report_without_a_rate_is_an_error() {
        let cut: String = REPORT.lines().filter(|l| !l.starts_with("Requests/sec")).collect::<Vec<_>>().join("\n");
        assert!(parse(&cut).unwrap_err().contains("lacks"));
        assert!(parse(&REPORT.replace("1.40ms", "1.40parsecs")).unwrap_err().contains("bad latency"));
    }
}
