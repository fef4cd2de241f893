//! What `podman.rs` asks of two running replicas: one shared registry, a
//! replica killed under load, a replica stopped under load. The test's
//! client plays the Service: it spreads requests over the replicas it
//! believes in (see `podman.rs`).

use crate::common::{circle, profile};
use crate::container::{podman, podman_ok};
use serde_json::{Value, json};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Clients sending at once.
const CLIENTS: usize = 8;

fn plan_request(profile: Value) -> Value {
    let mut body = json!({"platform": {"altitude_m": 5000.0},
                          "roi": circle(), "path": "tour"});
    if let Some(id) = profile["id"].as_str() {
        body["profile_id"] = json!(id);
    } else {
        body["profile"] = profile;
    }
    body
}

async fn ready(client: &reqwest::Client, base: &str) -> bool {
    client.get(format!("{base}/readyz")).timeout(Duration::from_secs(1)).send().await.is_ok_and(|r| r.status() == 200)
}

/// A profile written through one replica is read, and planned with,
/// through the other; writes need the token the Secret holds.
pub async fn shared_profiles(client: &reqwest::Client, bases: &[String], token: &str) {
    let url = format!("{}/v1/profiles", bases[0]);
    let r = client.post(&url).json(&profile("shared")).send().await.unwrap();
    assert_eq!(r.status(), 401, "a write without the Secret's token");
    let r = client.post(&url).bearer_auth(token).json(&profile("shared")).send().await.unwrap();
    assert_eq!(r.status(), 201);
    let created: Value = r.json().await.unwrap();
    let id = created["id"].as_str().unwrap();
    let r = client.get(format!("{}/v1/profiles/{id}", bases[1])).send().await.unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(r.json::<Value>().await.unwrap(), created, "the other replica reads the same profile");
    let r = client.post(format!("{}/v1/plans", bases[1])).json(&plan_request(created.clone())).send().await.unwrap();
    assert_eq!(r.status(), 200);
    let plan: Value = r.json().await.unwrap();
    assert!(!plan["cells"].as_array().unwrap().is_empty());
    assert!(plan["metrics"]["coverage_rate"].as_f64().unwrap() >= 1.0 - 1e-9, "{}", plan["metrics"]);
}

/// What the clients saw.
#[derive(Default)]
struct Seen {
    /// Profiles created (201), with the replica that answered.
    acknowledged: Vec<(usize, Instant, Value)>,
    /// Requests answered with success, by replica and time.
    served: Vec<(usize, Instant)>,
    /// Requests that should have succeeded and did not.
    failures: Vec<String>,
}

/// SIGKILL to `victim` (the pod of `bases[0]`) while the clients write
/// profiles through both: the other replica answers every request, and
/// every write acknowledged by either is there afterwards.
pub async fn kill_one_under_load(client: &reqwest::Client, bases: &[String], victim: &str, token: &str) {
    let alive = Arc::new([AtomicBool::new(true), AtomicBool::new(true)]);
    let killed = Arc::new(AtomicBool::new(false));
    let stop = Arc::new(AtomicBool::new(false));
    let seen = Arc::new(Mutex::new(Seen::default()));
    let next = Arc::new(AtomicUsize::new(0));
    let mut clients = tokio::task::JoinSet::new();
    for task in 0..CLIENTS {
        let (client, bases, token) = (client.clone(), bases.to_vec(), token.to_string());
        let (alive, killed, stop, seen, next) = (alive.clone(), killed.clone(), stop.clone(), seen.clone(), next.clone());
        clients.spawn(async move {
            let mut n = 0;
            while !stop.load(Ordering::Relaxed) {
                let mut i = next.fetch_add(1, Ordering::Relaxed) % 2;
                if !alive[i].load(Ordering::Relaxed) {
                    i = 1 - i;
                }
                n += 1;
                let name = format!("kill-{task}-{n}");
                let sent = client.post(format!("{}/v1/profiles", bases[i])).bearer_auth(&token).json(&profile(&name)).send().await;
                let answer = match sent {
                    Ok(r) if r.status() == 201 => r.json::<Value>().await.map_err(|e| e.to_string()),
                    Ok(r) => Err(format!("status {}", r.status())),
                    Err(e) => Err(e.to_string()),
                };
                let mut seen = seen.lock().unwrap();
                match answer {
                    Ok(created) => seen.acknowledged.push((i, Instant::now(), created)),
                    // The victim's requests fail once it is killed; the
                    // client drops it, as endpoints drop a pod that fails
                    // its readiness.
                    Err(_) if i == 0 && killed.load(Ordering::Relaxed) => alive[0].store(false, Ordering::Relaxed),
                    Err(e) => seen.failures.push(format!("replica {i}, {name}: {e}")),
                }
            }
        });
    }
    tokio::time::sleep(Duration::from_millis(1500)).await;
    killed.store(true, Ordering::Relaxed);
    let kill_at = Instant::now();
    let victim_name = victim.to_string();
    tokio::task::spawn_blocking(move || podman_ok(&["pod", "kill", &victim_name])).await.unwrap();
    tokio::time::sleep(Duration::from_secs(2)).await;
    stop.store(true, Ordering::Relaxed);
    while clients.join_next().await.is_some() {}

    let seen = std::mem::take(&mut *seen.lock().unwrap());
    assert!(seen.failures.is_empty(), "failed requests: {:?}", seen.failures);
    let by = |i: usize, after: bool| seen.acknowledged.iter().filter(|(r, t, _)| *r == i && (*t > kill_at) == after).count();
    eprintln!(
        "kill: {} writes acknowledged by the victim before the kill, {} by the other replica before and {} after",
        by(0, false),
        by(1, false),
        by(1, true)
    );
    assert!(by(0, false) > 0 && by(1, true) > 0, "both replicas took writes");
    assert!(!alive[0].load(Ordering::Relaxed), "the kill was seen by the clients");
    for (_, _, created) in &seen.acknowledged {
        let r = client.get(format!("{}/v1/profiles/{}", bases[1], created["id"].as_str().unwrap())).send().await.unwrap();
        assert_eq!(r.status(), 200, "an acknowledged write was lost: {created}");
        assert_eq!(&r.json::<Value>().await.unwrap(), created);
    }
}

/// SIGTERM to the stepstare container of `bases[1]` (`podman stop` with
/// the manifest's grace period) while the clients plan and write through the replicas
/// whose `/readyz` last answered 200: no request fails, the stopping
/// replica goes on serving through its shutdown delay, and it exits 0
/// after the delay and within the grace period.
pub async fn stop_one_under_load(client: &reqwest::Client, bases: &[String], pods: &[String], token: &str, grace_s: u64, delay: Duration) {
    let readiness = Arc::new([AtomicBool::new(true), AtomicBool::new(true)]);
    let stop = Arc::new(AtomicBool::new(false));
    let poller = {
        let (client, bases, readiness, stop) = (client.clone(), bases.to_vec(), readiness.clone(), stop.clone());
        tokio::spawn(async move {
            while !stop.load(Ordering::Relaxed) {
                for (i, base) in bases.iter().enumerate() {
                    readiness[i].store(ready(&client, base).await, Ordering::Relaxed);
                }
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
        })
    };
    let seen = Arc::new(Mutex::new(Seen::default()));
    let next = Arc::new(AtomicUsize::new(0));
    let mut clients = tokio::task::JoinSet::new();
    for task in 0..CLIENTS {
        let (client, bases, token) = (client.clone(), bases.to_vec(), token.to_string());
        let (readiness, stop, seen, next) = (readiness.clone(), stop.clone(), seen.clone(), next.clone());
        clients.spawn(async move {
            let mut n = 0;
            while !stop.load(Ordering::Relaxed) {
                let first = next.fetch_add(1, Ordering::Relaxed) % 2;
                let Some(i) = [first, 1 - first].into_iter().find(|&i| readiness[i].load(Ordering::Relaxed)) else {
                    tokio::time::sleep(Duration::from_millis(10)).await;
                    continue;
                };
                n += 1;
                let sent = if n % 2 == 0 {
                    client.post(format!("{}/v1/plans", bases[i])).json(&plan_request(profile("inline"))).send().await
                } else {
                    let name = format!("stop-{task}-{n}");
                    client.post(format!("{}/v1/profiles", bases[i])).bearer_auth(&token).json(&profile(&name)).send().await
                };
                let mut seen = seen.lock().unwrap();
                match sent {
                    Ok(r) if r.status().is_success() => seen.served.push((i, Instant::now())),
                    Ok(r) => seen.failures.push(format!("replica {i}: status {}", r.status())),
                    Err(e) => seen.failures.push(format!("replica {i}: {e}")),
                }
            }
        });
    }
    tokio::time::sleep(Duration::from_secs(1)).await;
    let stopping = Instant::now();
    // The container, as the kubelet stops it: `podman pod stop` would stop
    // the pod's infra container at once too, taking its network away while
    // the server still serves its delay (a pod's sandbox outlives its
    // containers in Kubernetes).
    let container = format!("{}-stepstare", pods[1]);
    let (name, grace) = (container.clone(), grace_s.to_string());
    tokio::task::spawn_blocking(move || podman_ok(&["stop", "-t", &grace, &name])).await.unwrap();
    let stopped_in = stopping.elapsed();
    tokio::time::sleep(Duration::from_secs(1)).await;
    stop.store(true, Ordering::Relaxed);
    while clients.join_next().await.is_some() {}
    poller.await.unwrap();

    let seen = std::mem::take(&mut *seen.lock().unwrap());
    let after = |i: usize| seen.served.iter().filter(|(r, t)| *r == i && *t > stopping).count();
    eprintln!(
        "stop: {} requests served in all, {} by the stopping replica after SIGTERM, {} by the other; stopped in {:.2} s (delay {:?}, grace {grace_s} s)",
        seen.served.len(),
        after(1),
        after(0),
        stopped_in.as_secs_f64(),
        delay
    );
    assert!(seen.failures.is_empty(), "failed requests: {:?}", seen.failures);
    assert!(after(1) > 0, "the stopping replica served nothing after SIGTERM");
    assert!(after(0) > 0);
    assert!(stopped_in >= delay && stopped_in < Duration::from_secs(grace_s), "stopped in {stopped_in:?}");
    assert_eq!(podman_ok(&["inspect", "--format", "{{.State.ExitCode}}", &container]), "0", "exit status after SIGTERM");
    let logs = podman(&["logs", &container]);
    let logs = String::from_utf8_lossy(&logs.stderr).into_owned() + &String::from_utf8_lossy(&logs.stdout);
    assert!(logs.contains("still serving") && logs.contains("\"stopped\""), "{logs}");
}
