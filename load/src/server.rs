//! The server under test: the release binary on 127.0.0.1:0 with a
//! temporary SQLite database, stopped (SIGTERM, then kill) when dropped.

use std::io::BufRead;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub struct Server {
    child: Child,
    pub addr: String,
    /// The server's scratch directory (its database; the wrk rows' files),
    /// removed when the server is dropped.
    pub dir: PathBuf,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = Command::new("kill").args(["-TERM", &self.child.id().to_string()]).status();
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

impl Server {
    /// The server's process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }
}

pub fn server_binary(arg: Option<PathBuf>) -> Result<PathBuf, String> {
    if let Some(p) = arg {
        return Ok(p);
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let bin = root.join("target/release/stepstare");
    if !bin.exists() {
        eprintln!("building the release server…");
        let ok = Command::new(env!("CARGO"))
            .args(["build", "--release", "--locked", "--bin", "stepstare"])
            .current_dir(&root)
            .status()
            .map_err(|e| e.to_string())?;
        if !ok.success() {
            return Err("cargo build --release failed".into());
        }
    }
    Ok(bin)
}

pub fn start_server(bin: &PathBuf) -> Result<Server, String> {
    static STARTED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = STARTED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("stepstare-load-{}-{k}", std::process::id()));
    let db = format!("sqlite://{}/load.db", dir.display());
    let mut child = Command::new(bin)
        .args(["serve", "--listen", "127.0.0.1:0", "--database", &db])
        .env("STEPSTARE_LOG_FORMAT", "json")
        // Per-request log lines would cost the server more than some requests.
        .env("RUST_LOG", "warn,stepstare=info,stepstare::api::http::telemetry=warn")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", bin.display()))?;
    let stderr = child.stderr.take().ok_or("no stderr")?;
    let mut lines = std::io::BufReader::new(stderr).lines();
    let addr = loop {
        let Some(Ok(line)) = lines.next() else { return Err("the server exited before listening".into()) };
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(&line)
            && let Some(a) = v["fields"]["addr"].as_str()
        {
            break a.to_string();
        }
    };
    std::thread::spawn(move || for _ in lines {});
    Ok(Server { child, addr, dir })
}
