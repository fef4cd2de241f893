//! The streamed batch: `n` plan requests as one NDJSON body through one
//! connection, read back line by line as they arrive, with the server's
//! resident memory sampled throughout and one more connection planning
//! single requests beside it.

use crate::client::{Target, build, connect, send};
use crate::ms;
use bytes::{Bytes, BytesMut};
use hdrhistogram::Histogram;
use http_body_util::{BodyExt, StreamBody};
use hyper::body::Frame;
use hyper_util::rt::TokioIo;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// What one streamed batch measured.
pub struct Streamed {
    pub lines: u64,
    pub failed: u64,
    pub seconds: f64,
    pub max_rss_kb: u64,
    /// Before the batch began.
    pub start_rss_kb: u64,
    /// Single plans sent beside the batch, one at a time on one connection
    /// (the curl row sends none).
    pub beside: Option<Histogram<u64>>,
}

/// The resident set of process `pid`, kB (0 where /proc cannot tell).
pub fn rss_kb(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| s.lines().find_map(|l| l.strip_prefix("VmRSS:").and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())))
        .unwrap_or(0)
}

/// CPU seconds process `pid` has used, user and system (0 where /proc
/// cannot tell): fields 14 and 15 of `/proc/PID/stat`, in the kernel's
/// user-visible ticks of 1/100 s.
pub fn cpu_seconds(pid: u32) -> f64 {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .ok()
        .and_then(|s| {
            // After the command's name, which may hold spaces: state is field 3.
            let fields: Vec<u64> = s.rsplit_once(')')?.1.split_whitespace().skip(11).take(2).filter_map(|f| f.parse().ok()).collect();
            (fields.len() == 2).then(|| (fields[0] + fields[1]) as f64 / 100.0)
        })
        .unwrap_or(0.0)
}

/// Stream `n` requests (cycling through `bodies`, one per line) to
/// `/v1/plans/batch` and read every answer line; check that each is the
/// next index with status 200.
pub async fn stream_batch(addr: &str, pid: u32, bodies: Arc<Vec<Bytes>>, n: usize) -> Result<Streamed, String> {
    let stream = tokio::net::TcpStream::connect(addr).await.map_err(|e| e.to_string())?;
    stream.set_nodelay(true).map_err(|e| e.to_string())?;
    let (mut sender, conn) = hyper::client::conn::http1::handshake::<_, StreamBody<futures_lines::Lines>>(TokioIo::new(stream))
        .await
        .map_err(|e| e.to_string())?;
    tokio::spawn(conn);
    let body = StreamBody::new(futures_lines::Lines::new(bodies.clone(), n));
    let req = hyper::Request::post("/v1/plans/batch")
        .header("host", addr)
        .header("content-type", "application/x-ndjson")
        .body(body)
        .map_err(|e| e.to_string())?;
    let done = Arc::new(AtomicBool::new(false));
    let start_rss_kb = rss_kb(pid);
    let max_rss = Arc::new(AtomicU64::new(start_rss_kb));
    let sampler = {
        let (done, max_rss) = (done.clone(), max_rss.clone());
        tokio::spawn(async move {
            while !done.load(Ordering::Relaxed) {
                max_rss.fetch_max(rss_kb(pid), Ordering::Relaxed);
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
        })
    };
    let beside = {
        let (done, addr, bodies) = (done.clone(), addr.to_string(), bodies.clone());
        let mut single = connect(&addr).await?;
        tokio::spawn(async move {
            let mut hist = Histogram::<u64>::new_with_bounds(1, 60_000_000, 3).expect("histogram bounds");
            let target = Target::Post("/v1/plans", bodies);
            let mut k = 0;
            while !done.load(Ordering::Relaxed) {
                let t = Instant::now();
                if let Ok((200, _)) = send(&mut single, build(&addr, &target, k)).await {
                    let _ = hist.record((t.elapsed().as_micros() as u64).clamp(1, 60_000_000));
                }
                k += 1;
                tokio::time::sleep(Duration::from_millis(5)).await;
            }
            hist
        })
    };
    let start = Instant::now();
    let resp = sender.send_request(req).await.map_err(|e| e.to_string())?;
    if resp.status() != 200 {
        return Err(format!("the streamed batch answered {}", resp.status()));
    }
    let mut body = resp.into_body();
    let (mut lines, mut failed) = (0u64, 0u64);
    let mut buf = BytesMut::new();
    while let Some(frame) = body.frame().await {
        let frame = frame.map_err(|e| e.to_string())?;
        let Ok(data) = frame.into_data() else { continue };
        buf.extend_from_slice(&data);
        while let Some(nl) = buf.iter().position(|&b| b == b'\n') {
            let line = buf.split_to(nl + 1);
            // The head of a line names its index and status; the plan
            // after it is not parsed (the client must keep up).
            let head = std::str::from_utf8(&line[..line.len().min(64)]).unwrap_or("");
            if !is_next(head.as_bytes(), lines) {
                failed += 1;
                if failed <= 3 {
                    eprintln!("streamed line {lines}: {}", String::from_utf8_lossy(&line[..line.len().min(300)]));
                }
            }
            lines += 1;
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    done.store(true, Ordering::Relaxed);
    let _ = sampler.await;
    let beside = beside.await.map_err(|e| e.to_string())?;
    Ok(Streamed { lines, failed, seconds, max_rss_kb: max_rss.load(Ordering::Relaxed), start_rss_kb, beside: Some(beside) })
}

/// Whether `line` answers input line `k` with a plan.
fn is_next(line: &[u8], k: u64) -> bool {
    line.starts_with(format!("{{\"index\":{k},\"status\":200,").as_bytes())
}

/// Print the streamed row `label` and check it against single POSTs at
/// `singles_rps`: all `n` lines the next index with 200, throughput at
/// least `min_ratio` of theirs, memory at most `max_rss_mb`, single plans
/// beside it (where sent) within `p99_max` ms.
pub fn report(label: &str, s: &Streamed, n: usize, singles_rps: f64, min_ratio: f64, max_rss_mb: f64, p99_max: f64) -> bool {
    let rps = s.lines as f64 / s.seconds;
    let rss_mb = s.max_rss_kb as f64 / 1024.0;
    println!(
        "{label}: {} lines in {:.2} s = {:.0} plans/s ({:.1} % of single POSTs at {:.0} req/s), {} failed, server RSS {:.1} MB before, max {:.1} MB",
        s.lines,
        s.seconds,
        rps,
        100.0 * rps / singles_rps,
        singles_rps,
        s.failed,
        s.start_rss_kb as f64 / 1024.0,
        rss_mb
    );
    let mut ok = true;
    if s.failed > 0 || s.lines != n as u64 {
        eprintln!("FAIL: {label}: {} of {} lines ({n} sent) not the next index with status 200", s.failed, s.lines);
        ok = false;
    }
    if rps < min_ratio * singles_rps {
        eprintln!("FAIL: {label} {rps:.0} plans/s < {min_ratio} × single POSTs ({singles_rps:.0} req/s)");
        ok = false;
    }
    if rss_mb > max_rss_mb {
        eprintln!("FAIL: server RSS {rss_mb:.1} MB > {max_rss_mb} MB during the {label}");
        ok = false;
    }
    if let Some(beside) = &s.beside {
        let p99 = ms(beside.value_at_quantile(0.99));
        println!(
            "  single plans beside it: {} answered, p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms",
            beside.len(),
            ms(beside.value_at_quantile(0.5)),
            p99,
            ms(beside.max())
        );
        if p99 > p99_max {
            eprintln!("FAIL: single plans beside the {label}: p99 {p99:.3} ms > {p99_max} ms");
            ok = false;
        }
    }
    ok
}

/// `curl --data-binary @file` to the batch path; its answer lines counted.
pub fn curl_batch(curl: &std::path::Path, addr: &str, pid: u32, file: &std::path::Path) -> Result<Streamed, String> {
    let out = file.with_extension("answers");
    let start = Instant::now();
    let mut child = std::process::Command::new(curl)
        .args(["-sS", "--fail", "--data-binary"])
        .arg(format!("@{}", file.display()))
        .args(["-H", "content-type: application/x-ndjson", "-o"])
        .arg(&out)
        .arg(format!("http://{addr}/v1/plans/batch"))
        .spawn()
        .map_err(|e| format!("cannot run curl: {e}"))?;
    let start_rss_kb = rss_kb(pid);
    let mut max_rss_kb = start_rss_kb;
    let status = loop {
        if let Some(s) = child.try_wait().map_err(|e| e.to_string())? {
            break s;
        }
        max_rss_kb = max_rss_kb.max(rss_kb(pid));
        std::thread::sleep(Duration::from_millis(50));
    };
    let seconds = start.elapsed().as_secs_f64();
    if !status.success() {
        return Err(format!("curl failed: {status}"));
    }
    let text = std::fs::read(&out).map_err(|e| e.to_string())?;
    let _ = std::fs::remove_file(&out);
    let (mut lines, mut failed) = (0, 0);
    for line in text.split(|&b| b == b'\n').filter(|l| !l.is_empty()) {
        failed += u64::from(!is_next(line, lines));
        lines += 1;
    }
    Ok(Streamed { lines, failed, seconds, max_rss_kb, start_rss_kb, beside: None })
}

/// The request body: lines made as hyper asks for them, a few dozen per
/// frame, so the client holds no more of the body than the socket does.
mod futures_lines {
    use super::*;
    use std::pin::Pin;
    use std::task::{Context, Poll};

    pub struct Lines {
        bodies: Arc<Vec<Bytes>>,
        next: usize,
        n: usize,
    }

    impl Lines {
        pub fn new(bodies: Arc<Vec<Bytes>>, n: usize) -> Self {
            Lines { bodies, next: 0, n }
        }
    }

    impl futures_core::Stream for Lines {
        type Item = Result<Frame<Bytes>, std::convert::Infallible>;

        fn poll_next(mut self: Pin<&mut Self>, _: &mut Context<'_>) -> Poll<Option<Self::Item>> {
            if self.next >= self.n {
                return Poll::Ready(None);
            }
            let mut chunk = BytesMut::new();
            let end = (self.next + 32).min(self.n);
            for k in self.next..end {
                chunk.extend_from_slice(&self.bodies[k % self.bodies.len()]);
                chunk.extend_from_slice(b"\n");
            }
            self.next = end;
            Poll::Ready(Some(Ok(Frame::data(chunk.freeze()))))
        }
    }
}
