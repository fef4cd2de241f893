//! `stepstare healthcheck URL`: exit 0 when the service answers 2xx, for
//! container health checks where no curl is installed. hyper's client
//! does the HTTP: default ports, every resolved address in turn, the
//! whole answer read.

use http_body_util::{BodyExt, Empty};
use hyper::body::Bytes;
use hyper_util::client::legacy::Client;
use hyper_util::client::legacy::connect::HttpConnector;
use hyper_util::rt::TokioExecutor;
use std::process::ExitCode;
use std::time::Duration;

async fn check(url: &str, timeout: Duration) -> Result<(), String> {
    let uri: hyper::Uri = url.parse().map_err(|e| format!("{url:?} is not a URL: {e}"))?;
    if uri.scheme_str() != Some("http") {
        return Err("only http:// URLs are supported".into());
    }
    let mut connector = HttpConnector::new();
    connector.set_connect_timeout(Some(timeout));
    let client: Client<_, Empty<Bytes>> = Client::builder(TokioExecutor::new()).build(connector);
    let work = async {
        let resp = client.get(uri).await.map_err(|e| format!("cannot reach {url}: {e}"))?;
        let status = resp.status();
        // Read the whole body, so a server that dies mid-answer fails the check.
        resp.into_body().collect().await.map_err(|e| format!("the answer broke off: {e}"))?;
        if status.is_success() { Ok(()) } else { Err(format!("{url} answered {status}")) }
    };
    tokio::time::timeout(timeout, work).await.map_err(|_| format!("no answer within {} s", timeout.as_secs()))?
}

/// Run the check with a 2 s budget.
pub fn run(url: &str) -> ExitCode {
    let rt = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("healthcheck: {e}");
            return ExitCode::FAILURE;
        }
    };
    match rt.block_on(check(url, Duration::from_secs(2))) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("healthcheck: {e}");
            ExitCode::FAILURE
        }
    }
}
