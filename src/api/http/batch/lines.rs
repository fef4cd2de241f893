//! The lines of a streamed body, each numbered, none held longer than
//! [`MAX_LINE_BYTES`].

use super::MAX_LINE_BYTES;
use crate::api::error::ApiError;
use axum::body::Bytes;
use futures_util::stream::{Stream, StreamExt};

/// Why a line is not a request to plan.
pub(super) enum Broken {
    /// Longer than [`MAX_LINE_BYTES`] (its bytes were skipped).
    TooLong,
    /// The body could not be read on.
    Read(String),
}

impl Broken {
    pub(super) fn into_error(self) -> ApiError {
        match self {
            Broken::TooLong => ApiError::BodyTooLarge(format!(
                "the line is longer than {MAX_LINE_BYTES} bytes, the most one line of a streamed batch may hold"
            )),
            Broken::Read(e) => ApiError::Malformed(format!("the body could not be read on: {e}")),
        }
    }
}

/// The lines of a body stream, each numbered from 0, with at most
/// [`MAX_LINE_BYTES`] of one held at a time.
pub(super) struct Lines<S> {
    body: S,
    buf: Vec<u8>,
    chunk: Bytes,
    pub(super) index: u64,
    skipping: bool,
    done: bool,
}

impl<S: Stream<Item = Result<Bytes, axum::Error>> + Unpin> Lines<S> {
    pub(super) fn new(body: S) -> Self {
        Lines { body, buf: Vec::new(), chunk: Bytes::new(), index: 0, skipping: false, done: false }
    }

    pub(super) async fn next(&mut self) -> Option<(u64, Result<Bytes, Broken>)> {
        loop {
            if let Some(nl) = self.chunk.iter().position(|&b| b == b'\n') {
                let head = self.chunk.split_to(nl + 1);
                let line = &head[..nl];
                let skipped = std::mem::replace(&mut self.skipping, false);
                let whole = if self.buf.is_empty() {
                    Bytes::copy_from_slice(line)
                } else {
                    self.buf.extend_from_slice(line);
                    Bytes::from(std::mem::take(&mut self.buf))
                };
                let result = if skipped || whole.len() > MAX_LINE_BYTES { Err(Broken::TooLong) } else { Ok(whole) };
                return Some(self.numbered(result));
            }
            if !self.chunk.is_empty() {
                let rest = std::mem::take(&mut self.chunk);
                if self.skipping || self.buf.len() + rest.len() > MAX_LINE_BYTES {
                    self.skipping = true;
                    self.buf = Vec::new();
                } else {
                    self.buf.extend_from_slice(&rest);
                }
            }
            if self.done {
                return None;
            }
            match self.body.next().await {
                Some(Ok(chunk)) => self.chunk = chunk,
                Some(Err(e)) => {
                    self.done = true;
                    return Some(self.numbered(Err(Broken::Read(e.to_string()))));
                }
                None => {
                    self.done = true;
                    // A last line without its newline.
                    if self.skipping || !self.buf.is_empty() {
                        let result = if std::mem::take(&mut self.skipping) {
                            Err(Broken::TooLong)
                        } else {
                            Ok(Bytes::from(std::mem::take(&mut self.buf)))
                        };
                        return Some(self.numbered(result));
                    }
                    return None;
                }
            }
        }
    }

    fn numbered(&mut self, r: Result<Bytes, Broken>) -> (u64, Result<Bytes, Broken>) {
        let i = self.index;
        self.index += 1;
        (i, r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines_of(chunks: &[&[u8]]) -> Vec<(u64, Result<Vec<u8>, bool>)> {
        let chunks: Vec<Result<Bytes, axum::Error>> = chunks.iter().map(|c| Ok(Bytes::copy_from_slice(c))).collect();
        let mut lines = Lines::new(futures_util::stream::iter(chunks));
        let rt = tokio::runtime::Builder::new_current_thread().build().unwrap();
        rt.block_on(async {
            let mut out = Vec::new();
            while let Some((i, l)) = lines.next().await {
                out.push((i, l.map(|b| b.to_vec()).map_err(|e| matches!(e, Broken::TooLong))));
            }
            out
        })
    }

    /// Lines split anywhere across chunks come out whole and numbered; a
    /// last line without its newline counts; an overlong line is reported
    /// once and the next line is read whole.
    #[test]
    fn lines_across_chunks() {
        let got = lines_of(&[b"ab", b"c\n\nd", b"e\nf"]);
        assert_eq!(got, vec![(0, Ok(b"abc".to_vec())), (1, Ok(vec![])), (2, Ok(b"de".to_vec())), (3, Ok(b"f".to_vec()))]);
        let long = vec![b'x'; MAX_LINE_BYTES + 1];
        let mut second = long.clone();
        second.extend_from_slice(b"\nok\n");
        let got = lines_of(&[&long[..10], &long[10..], b"\nok\n"]);
        assert_eq!(got, vec![(0, Err(true)), (1, Ok(b"ok".to_vec()))]);
        let got = lines_of(&[&second]);
        assert_eq!(got, vec![(0, Err(true)), (1, Ok(b"ok".to_vec()))]);
        let exact = vec![b'y'; MAX_LINE_BYTES];
        let got = lines_of(&[&exact[..5], &exact[5..]]);
        assert_eq!(got, vec![(0, Ok(exact.clone()))]);
    }
}
