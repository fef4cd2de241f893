//! The `replicas` overlay played with `podman kube play`: two stepstare
//! pods and PostgreSQL from the local image, a profile written through one
//! replica read and planned with through the other, a replica killed under
//! load losing no acknowledged write, a replica stopped (SIGTERM) under
//! load failing no request, and `podman kube down` leaving nothing.
//!
//! podman is not a cluster; what stands in for what it lacks:
//! - Secrets: podman 4.3 stores a played `Secret` in a form its own
//!   `secretKeyRef` cannot read, so the test creates each one with
//!   `podman secret create` from the rendered data.
//! - The StatefulSet: podman plays none, so its pod template is played as a
//!   Deployment and its claim template as a PersistentVolumeClaim.
//! - Services: podman has none. The PostgreSQL Service's name is given to
//!   the stepstare pods as a host alias of the PostgreSQL pod; the client of
//!   the test is the stepstare Service: it sends to the pods by address,
//!   to those whose `/readyz` last answered 200 (polled every 100 ms, as
//!   the endpoints controller follows readiness).
//! - Container ports: podman 4.3 publishes every `containerPort` on the
//!   host, so two replicas would collide; they are removed (the pods are
//!   reached at their own addresses) and the probes' named port replaced by
//!   its number. podman runs no probes without systemd: the test runs the
//!   readiness checks itself.
//! - Not exercised: the autoscaler, the disruption budget, the network
//!   policies and the rolling update itself (Kubernetes controllers).

use super::{object, objects, render, scratch, secret_value};
use crate::common::wait_ready;
use crate::container::{image, local_images, podman, podman_ok};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const NETWORK: &str = "stepstare-kube-test";

/// What the test made, removed however it ends.
struct Played {
    files: Vec<PathBuf>,
    secrets: Vec<String>,
    volumes: Vec<String>,
}

impl Played {
    /// Removes all of it that exists.
    fn clean(&self) {
        for f in self.files.iter().rev() {
            let _ = podman(&["kube", "down", f.to_str().unwrap()]);
        }
        for s in &self.secrets {
            let _ = podman(&["secret", "rm", s]);
        }
        for v in &self.volumes {
            let _ = podman(&["volume", "rm", "-f", v]);
        }
        let _ = podman(&["network", "rm", "-f", NETWORK]);
    }
}

impl Drop for Played {
    fn drop(&mut self) {
        self.clean();
    }
}

/// The rendered objects changed where podman differs from a cluster (see
/// the module's comment): the PostgreSQL objects, the stepstare ones, the
/// secrets as `(name, JSON)` for `podman secret create`, and the claims'
/// names.
struct ForPodman {
    postgres: Vec<Value>,
    stepstare: Vec<Value>,
    secrets: Vec<(String, String)>,
    claims: Vec<String>,
}

fn for_podman(rendered: &[Value]) -> ForPodman {
    let mut out = ForPodman { postgres: vec![], stepstare: vec![], secrets: vec![], claims: vec![] };
    for o in rendered {
        let name = o["metadata"]["name"].as_str().unwrap().to_string();
        match o["kind"].as_str().unwrap() {
            "Secret" => {
                let data: serde_json::Map<String, Value> = o["data"]
                    .as_object()
                    .unwrap()
                    .iter()
                    .map(|(k, v)| (k.clone(), Value::String(v.as_str().unwrap().split_whitespace().collect())))
                    .collect();
                out.secrets.push((name, Value::Object(data).to_string()));
            }
            "StatefulSet" => {
                let mut template = o["spec"]["template"].clone();
                for claim in o["spec"]["volumeClaimTemplates"].as_array().unwrap() {
                    let claim_name = format!("{}-{name}-0", claim["metadata"]["name"].as_str().unwrap());
                    out.postgres.push(json!({"apiVersion": "v1", "kind": "PersistentVolumeClaim",
                        "metadata": {"name": claim_name}, "spec": claim["spec"]}));
                    template["spec"]["volumes"].as_array_mut().unwrap().push(json!({
                        "name": claim["metadata"]["name"], "persistentVolumeClaim": {"claimName": claim_name}}));
                    out.claims.push(claim_name);
                }
                unpublish(&mut template);
                out.postgres.push(json!({"apiVersion": "apps/v1", "kind": "Deployment", "metadata": o["metadata"],
                    "spec": {"replicas": 1, "selector": o["spec"]["selector"], "template": template}}));
            }
            "Deployment" => {
                let mut d = o.clone();
                unpublish(&mut d["spec"]["template"]);
                out.stepstare.push(d);
            }
            "ConfigMap" => out.stepstare.push(o.clone()),
            _ => {}
        }
    }
    out
}

/// Removes the containers' ports, the probes' named port becoming its number.
fn unpublish(template: &mut Value) {
    for c in template["spec"]["containers"].as_array_mut().unwrap() {
        let ports = c.as_object_mut().unwrap().remove("ports").unwrap_or(json!([]));
        for probe in ["startupProbe", "livenessProbe", "readinessProbe"] {
            if let Some(name) = c[probe]["httpGet"]["port"].as_str().map(str::to_string) {
                let number = ports.as_array().unwrap().iter().find(|p| p["name"] == name.as_str()).unwrap()["containerPort"].clone();
                c[probe]["httpGet"]["port"] = number;
            }
        }
    }
}

fn write_yaml(path: &Path, objects: &[Value]) {
    let docs: Vec<String> = objects.iter().map(|o| serde_norway::to_string(o).unwrap()).collect();
    std::fs::write(path, docs.join("---\n")).unwrap();
}

/// The pods podman made for `deployment`, by name.
fn pods(deployment: &str) -> Vec<String> {
    let all = podman_ok(&["pod", "ps", "--format", "{{.Name}}"]);
    let mut pods: Vec<String> = all.lines().filter(|p| p.starts_with(&format!("{deployment}-pod"))).map(str::to_string).collect();
    pods.sort();
    pods
}

/// A pod's address on the test's network.
fn address(pod: &str) -> String {
    let infra = podman_ok(&["pod", "inspect", pod, "--format", "{{.InfraContainerID}}"]);
    let ip = podman_ok(&["inspect", &infra, "--format", &format!("{{{{(index .NetworkSettings.Networks \"{NETWORK}\").IPAddress}}}}")]);
    assert!(!ip.is_empty(), "{pod} has no address on {NETWORK}");
    ip
}

/// `until` every 200 ms for at most `within`.
fn wait(what: &str, within: Duration, mut until: impl FnMut() -> bool) {
    let deadline = Instant::now() + within;
    while !until() {
        assert!(Instant::now() < deadline, "{what} within {within:?}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// `/proc/1/status` of a container, as `field → value`.
fn status_of(container: &str) -> std::collections::HashMap<String, String> {
    podman_ok(&["exec", container, "cat", "/proc/1/status"])
        .lines()
        .filter_map(|l| l.split_once(':').map(|(k, v)| (k.to_string(), v.trim().to_string())))
        .collect()
}

#[test]
#[ignore = "needs kubectl, podman (root, runc) and debootstrap or registry access: .ci/run installs them"]
fn the_replicas_overlay_runs_under_podman_kube_play() {
    let stepstare_image = image();
    local_images(true);
    // The overlay as an operator would use it: a kustomization of their
    // own that names it and their image.
    let dir = scratch("podman");
    let (name, tag) = stepstare_image.rsplit_once(':').unwrap();
    std::fs::write(
        dir.join("kustomization.yaml"),
        format!("resources:\n  - ../../../deploy/kubernetes/overlays/replicas\nimages:\n  - name: stepstare\n    newName: {name}\n    newTag: {tag}\n"),
    )
    .unwrap();
    let rendered = objects(&render(&dir));
    let deployment = object(&rendered, "Deployment", "stepstare");
    let pod_spec = &deployment["spec"]["template"]["spec"];
    let container = &pod_spec["containers"][0];
    let token_ref =
        &container["env"].as_array().unwrap().iter().find(|e| e["name"] == "STEPSTARE_API_TOKEN").unwrap()["valueFrom"]["secretKeyRef"];
    let token = secret_value(&rendered, token_ref["name"].as_str().unwrap(), token_ref["key"].as_str().unwrap());
    let grace = pod_spec["terminationGracePeriodSeconds"].as_u64().unwrap();
    let settings = super::settings(&rendered, container);
    let delay = Duration::from_millis(super::setting(&settings, "STEPSTARE_SHUTDOWN_DELAY_MS").parse().unwrap());
    let database = object(&rendered, "StatefulSet", "stepstare-postgresql");
    let database_service = object(&rendered, "Service", "stepstare-postgresql")["metadata"]["name"].as_str().unwrap().to_string();

    // The images' own users are the manifests' (not only forced by them).
    for (img, spec) in [
        (stepstare_image, pod_spec),
        (database["spec"]["template"]["spec"]["containers"][0]["image"].as_str().unwrap(), &database["spec"]["template"]["spec"]),
    ] {
        let uid = podman_ok(&["run", "--rm", "--entrypoint", "id", img, "-u"]);
        let gid = podman_ok(&["run", "--rm", "--entrypoint", "id", img, "-g"]);
        assert_eq!(
            (uid, gid),
            (spec["securityContext"]["runAsUser"].to_string(), spec["securityContext"]["runAsGroup"].to_string()),
            "{img}"
        );
    }

    let podman_form = for_podman(&rendered);
    let (pg_file, app_file) = (dir.join("postgresql.yaml"), dir.join("stepstare.yaml"));
    let played = Played {
        files: vec![pg_file.clone(), app_file.clone()],
        secrets: podman_form.secrets.iter().map(|s| s.0.clone()).collect(),
        volumes: podman_form.claims.clone(),
    };
    // Whatever an earlier run left.
    played.clean();
    podman_ok(&["network", "create", NETWORK]);
    for (secret, data) in &podman_form.secrets {
        let file = dir.join(format!("{secret}.json"));
        std::fs::write(&file, data).unwrap();
        podman_ok(&["secret", "create", secret, file.to_str().unwrap()]);
    }

    // PostgreSQL first, ready by the manifest's own readiness command.
    write_yaml(&pg_file, &podman_form.postgres);
    podman_ok(&["kube", "play", "--network", NETWORK, pg_file.to_str().unwrap()]);
    let pg_pod = pods("stepstare-postgresql").pop().expect("a PostgreSQL pod");
    let pg_container = format!("{pg_pod}-postgresql");
    let ready_cmd: Vec<String> = database["spec"]["template"]["spec"]["containers"][0]["readinessProbe"]["exec"]["command"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap().to_string())
        .collect();
    let mut exec = vec!["exec".to_string(), pg_container.clone()];
    exec.extend(ready_cmd);
    let exec: Vec<&str> = exec.iter().map(String::as_str).collect();
    wait("PostgreSQL ready", Duration::from_secs(60), || podman(&exec).status.success());

    // The stepstare replicas, the database's Service name resolving to it.
    let mut app = podman_form.stepstare.clone();
    for o in app.iter_mut().filter(|o| o["kind"] == "Deployment") {
        o["spec"]["template"]["spec"]["hostAliases"] = json!([{"ip": address(&pg_pod), "hostnames": [database_service]}]);
    }
    write_yaml(&app_file, &app);
    podman_ok(&["kube", "play", "--network", NETWORK, app_file.to_str().unwrap()]);
    let replicas = pods("stepstare");
    assert_eq!(replicas.len(), deployment["spec"]["replicas"].as_u64().unwrap() as usize, "pods {replicas:?}");
    assert_eq!(replicas.len(), 2);
    let bases: Vec<String> = replicas.iter().map(|p| format!("http://{}:8080", address(p))).collect();
    let rt = tokio::runtime::Runtime::new().unwrap();
    let client = reqwest::Client::builder().timeout(Duration::from_secs(10)).build().unwrap();
    for base in &bases {
        rt.block_on(wait_ready(&client, base, Duration::from_secs(60)));
    }

    // The securityContext holds in the running pod.
    let (uid, gid) = (pod_spec["securityContext"]["runAsUser"].to_string(), pod_spec["securityContext"]["runAsGroup"].to_string());
    for pod in &replicas {
        let container = format!("{pod}-stepstare");
        let status = status_of(&container);
        assert!(status["Uid"].split_whitespace().all(|u| u == uid), "{container}: uid {} (want {uid})", status["Uid"]);
        assert!(status["Gid"].split_whitespace().all(|g| g == gid), "{container}: gid {} (want {gid})", status["Gid"]);
        assert_eq!(status["CapEff"], "0000000000000000", "{container}: capabilities");
        assert_eq!(status["NoNewPrivs"], "1", "{container}: no privilege escalation");
        assert_eq!(status["Seccomp"], "2", "{container}: a seccomp filter");
        let write = podman(&["exec", &container, "touch", "/usr/local/bin/written"]);
        assert!(String::from_utf8_lossy(&write.stderr).contains("Read-only file system"), "{container}: the root is writable");
    }

    rt.block_on(super::load::shared_profiles(&client, &bases, &token));
    rt.block_on(super::load::kill_one_under_load(&client, &bases, &replicas[0], &token));
    // Back again (at a new address, as a replaced pod would be).
    podman_ok(&["pod", "start", &replicas[0]]);
    let bases = vec![format!("http://{}:8080", address(&replicas[0])), bases[1].clone()];
    rt.block_on(wait_ready(&client, &bases[0], Duration::from_secs(60)));
    rt.block_on(super::load::stop_one_under_load(&client, &bases, &replicas, &token, grace, delay));

    // Down: nothing of the play is left.
    for f in [&app_file, &pg_file] {
        podman_ok(&["kube", "down", f.to_str().unwrap()]);
    }
    let left_pods = podman_ok(&["pod", "ps", "--format", "{{.Name}}"]);
    assert!(!left_pods.lines().any(|p| p.starts_with("stepstare")), "pods left: {left_pods}");
    let left_containers = podman_ok(&["ps", "-a", "--format", "{{.Names}}"]);
    assert!(!left_containers.lines().any(|c| c.starts_with("stepstare")), "containers left: {left_containers}");
    // The claim's volume stays, as a StatefulSet's claims outlive it in
    // Kubernetes (their default retention); nothing else does.
    let volumes = || podman_ok(&["volume", "ls", "--format", "{{.Name}}"]).lines().map(str::to_string).collect::<Vec<_>>();
    let left: Vec<String> = volumes().into_iter().filter(|v| v.contains("stepstare")).collect();
    assert_eq!(left, podman_form.claims, "volumes left by kube down");
    let secrets = played.secrets.clone();
    drop(played);
    assert!(!volumes().iter().any(|v| v.contains("stepstare")), "volumes left: {:?}", volumes());
    let left_secrets = podman_ok(&["secret", "ls", "--format", "{{.Name}}"]);
    assert!(!secrets.iter().any(|s| left_secrets.lines().any(|l| l == s)), "secrets left: {left_secrets}");
    let networks = podman_ok(&["network", "ls", "--format", "{{.Name}}"]);
    assert!(!networks.lines().any(|n| n == NETWORK), "network left: {networks}");
}
