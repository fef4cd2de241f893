//! Keep-alive HTTP/1.1 connections (hyper's client) and requests.

use bytes::Bytes;
use http_body_util::{BodyExt, Full};
use hyper::Request;
use hyper_util::rt::TokioIo;
use std::sync::Arc;

/// The sending half of one keep-alive connection.
pub type Sender = hyper::client::conn::http1::SendRequest<Full<Bytes>>;

/// One keep-alive connection.
pub async fn connect(addr: &str) -> Result<Sender, String> {
    let stream = tokio::net::TcpStream::connect(addr).await.map_err(|e| e.to_string())?;
    stream.set_nodelay(true).map_err(|e| e.to_string())?;
    let (sender, conn) = hyper::client::conn::http1::handshake(TokioIo::new(stream)).await.map_err(|e| e.to_string())?;
    tokio::spawn(conn);
    Ok(sender)
}

#[derive(Clone)]
pub enum Target {
    Get(&'static str),
    Post(&'static str, Arc<Vec<Bytes>>),
}

pub fn build(addr: &str, target: &Target, k: usize) -> Request<Full<Bytes>> {
    let b = Request::builder().header("host", addr);
    match target {
        Target::Get(path) => b.method("GET").uri(*path).body(Full::new(Bytes::new())),
        Target::Post(path, bodies) => {
            b.method("POST").uri(*path).header("content-type", "application/json").body(Full::new(bodies[k % bodies.len()].clone()))
        }
    }
    .expect("valid request")
}

pub async fn send(
    sender: &mut hyper::client::conn::http1::SendRequest<Full<Bytes>>,
    req: Request<Full<Bytes>>,
) -> Result<(u16, Bytes), String> {
    sender.ready().await.map_err(|e| e.to_string())?;
    let resp = sender.send_request(req).await.map_err(|e| e.to_string())?;
    let status = resp.status().as_u16();
    let body = resp.into_body().collect().await.map_err(|e| e.to_string())?.to_bytes();
    Ok((status, body))
}
