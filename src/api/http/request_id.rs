//! Request ids for requests that come without one.

use axum::http::{HeaderValue, Request};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use std::cell::RefCell;
use tower_http::request_id::{MakeRequestId, RequestId};

/// Random (version 4) UUIDs, like tower-http's `MakeRequestUuid`, but drawn
/// from a per-thread ChaCha8 generator seeded once from the OS: a
/// `getrandom` system call for every request cost about 0.7 µs, several
/// per cent of a `/healthz` answer.
#[derive(Debug, Clone, Copy, Default)]
pub struct RandomRequestId;

thread_local! {
    static IDS: RefCell<ChaCha8Rng> = RefCell::new({
        let (a, b) = (uuid::Uuid::new_v4().as_u128(), uuid::Uuid::new_v4().as_u128());
        let mut seed = [0u8; 32];
        seed[..16].copy_from_slice(&a.to_le_bytes());
        seed[16..].copy_from_slice(&b.to_le_bytes());
        ChaCha8Rng::from_seed(seed)
    });
}

/// The next id of this thread.
fn next_id() -> uuid::Uuid {
    let bits: u128 = IDS.with(|g| g.borrow_mut().random());
    uuid::Builder::from_random_bytes(bits.to_le_bytes()).into_uuid()
}

impl MakeRequestId for RandomRequestId {
    fn make_request_id<B>(&mut self, _request: &Request<B>) -> Option<RequestId> {
        let mut buf = uuid::Uuid::encode_buffer();
        HeaderValue::from_str(next_id().hyphenated().encode_lower(&mut buf)).ok().map(RequestId::new)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn ids_are_distinct_version_4_uuids_on_every_thread() {
        let on_a_thread = || {
            let req = Request::new(());
            (0..2000)
                .map(|_| {
                    let id = RandomRequestId.make_request_id(&req).unwrap();
                    let text = id.header_value().to_str().unwrap().to_string();
                    let parsed = uuid::Uuid::parse_str(&text).unwrap();
                    assert_eq!(parsed.get_version_num(), 4, "{text}");
                    assert_eq!(parsed.get_variant(), uuid::Variant::RFC4122, "{text}");
                    assert_eq!(text, parsed.hyphenated().to_string());
                    text
                })
                .collect::<Vec<_>>()
        };
        let mut seen = HashSet::new();
        for ids in [std::thread::spawn(on_a_thread).join().unwrap(), std::thread::spawn(on_a_thread).join().unwrap(), on_a_thread()] {
            for id in ids {
                assert!(seen.insert(id), "a repeated id");
            }
        }
        assert_eq!(seen.len(), 6000);
    }
}
