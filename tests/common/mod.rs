//! Helpers shared by the integration tests that run the real binary.
#![allow(dead_code)]

/// Start the real binary, read the address it reports.
pub fn start_binary(db: &str) -> (std::process::Child, String) {
    use std::io::{BufRead, BufReader};
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_stepstare"))
        .args(["serve", "--listen", "127.0.0.1:0", "--database", db])
        .env("STEPSTARE_LOG_FORMAT", "text")
        .env("NO_COLOR", "1")
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let addr = loop {
        let line = lines.next().expect("the server reports its address").unwrap();
        if let Some(i) = line.find("http://127.0.0.1:") {
            let rest = &line[i + 7..];
            break rest.split(|c: char| c.is_whitespace()).next().unwrap().to_string();
        }
    };
    // Keep draining stderr so the server never blocks on a full pipe.
    std::thread::spawn(move || for _ in lines {});
    (child, format!("http://{addr}"))
}

/// Send SIGTERM to `pid`.
pub fn sigterm(pid: u32) {
    let ok = std::process::Command::new("kill").args(["-TERM", &pid.to_string()]).status().unwrap();
    assert!(ok.success());
}
