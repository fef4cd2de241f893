//! The Kubernetes manifests of `deploy/kubernetes/`: each overlay rendered
//! by `kubectl kustomize` and validated against the Kubernetes API's own
//! schemas (PyPI's `kubernetes-validate`, 1.30 and the newest it carries);
//! what the manifests share with the binary and the image (probe paths,
//! the port, the uid and gid, the setting names, the shutdown timings, the
//! database's address) checked against the binary and the Dockerfile; and
//! the `replicas` overlay played for real with podman (`podman.rs`).

mod load;
mod podman;

use serde::Deserialize;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A scratch directory of these tests under `target/` (inside the
/// repository, so that a kustomization there may name the overlays by
/// relative path: kustomize refuses absolute ones).
fn scratch(name: &str) -> PathBuf {
    let dir = root().join("target/kubernetes-test").join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `kubectl kustomize DIR` (DIR relative to the repository's root).
pub fn render(dir: &Path) -> String {
    let out = Command::new("kubectl")
        .arg("kustomize")
        .arg(root().join(dir))
        .output()
        .unwrap_or_else(|e| panic!("kubectl (for `kubectl kustomize`): {e}"));
    assert!(out.status.success(), "kubectl kustomize {}: {}", dir.display(), String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// The objects of a multi-document YAML stream.
pub fn objects(yaml: &str) -> Vec<Value> {
    serde_norway::Deserializer::from_str(yaml).map(|doc| Value::deserialize(doc).expect("rendered YAML parses")).collect()
}

/// The object of `kind` whose name is `name` or `name-<kustomize hash>`.
pub fn object<'a>(objects: &'a [Value], kind: &str, name: &str) -> &'a Value {
    objects
        .iter()
        .find(|o| {
            let n = o["metadata"]["name"].as_str().unwrap_or_default();
            o["kind"] == kind && (n == name || n.strip_prefix(name).is_some_and(|rest| rest.starts_with('-') && rest.len() == 11))
        })
        .unwrap_or_else(|| panic!("no {kind} {name} among {:?}", names(objects)))
}

fn names(objects: &[Value]) -> Vec<String> {
    objects.iter().map(|o| format!("{}/{}", o["kind"].as_str().unwrap(), o["metadata"]["name"].as_str().unwrap())).collect()
}

const OVERLAYS: [&str; 2] = ["single", "replicas"];

fn overlay(name: &str) -> PathBuf {
    Path::new("deploy/kubernetes/overlays").join(name)
}

/// `kubernetes-validate --strict` of `file` against `version`: its exit
/// status and what it printed.
fn validate(file: &Path, version: &str) -> (bool, String) {
    let out = Command::new("kubernetes-validate")
        .args(["--strict", "--quiet", "-k", version])
        .arg(file)
        .output()
        .unwrap_or_else(|e| panic!("kubernetes-validate (pip install kubernetes-validate): {e}"));
    (out.status.success(), String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr))
}

/// The newest Kubernetes version whose schemas `kubernetes-validate` has.
fn newest_schema_version() -> String {
    let out =
        Command::new("python3").args(["-c", "import kubernetes_validate.utils as u; print(u.latest_version())"]).output().expect("python3");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap().trim().to_string()
}

#[test]
#[ignore = "needs kubectl and kubernetes-validate (pip): .ci/run installs the latter"]
fn each_overlay_renders_and_validates_against_kubernetes_1_30_and_the_newest() {
    let newest = newest_schema_version();
    let minor = |v: &str| v.split('.').nth(1).and_then(|m| m.parse::<u32>().ok()).unwrap();
    assert!(minor(&newest) >= 30, "kubernetes-validate's newest schemas are {newest}");
    let dir = scratch("validate");
    for name in OVERLAYS {
        let yaml = render(&overlay(name));
        let file = dir.join(format!("{name}.yaml"));
        std::fs::write(&file, &yaml).unwrap();
        for version in ["1.30.0", newest.as_str()] {
            let (ok, said) = validate(&file, version);
            assert!(ok, "{name} against {version}:\n{said}");
        }
        let mut kinds: Vec<String> = names(&objects(&yaml)).iter().map(|n| n.split('/').next().unwrap().to_string()).collect();
        kinds.sort();
        let want: &[&str] = match name {
            "single" => &["ConfigMap", "Deployment", "NetworkPolicy", "PersistentVolumeClaim", "Service"],
            _ => &[
                "ConfigMap",
                "Deployment",
                "HorizontalPodAutoscaler",
                "NetworkPolicy",
                "NetworkPolicy",
                "PodDisruptionBudget",
                "Secret",
                "Service",
                "Service",
                "StatefulSet",
            ],
        };
        assert_eq!(kinds, want, "the objects of {name}");
    }
    // The validator is not a formality: a misspelt field fails it.
    let broken = render(&overlay("replicas")).replace("terminationGracePeriodSeconds:", "terminationGracePeriodSecond:");
    let file = dir.join("broken.yaml");
    std::fs::write(&file, broken).unwrap();
    let (ok, said) = validate(&file, "1.30.0");
    assert!(!ok && said.contains("terminationGracePeriodSecond"), "a misspelt field passed:\n{said}");
}

/// The settings of the stepstare container: the ConfigMap it reads in
/// full, then its own `env` entries with a literal value.
fn settings(objects: &[Value], container: &Value) -> Vec<(String, String)> {
    let config = container["envFrom"][0]["configMapRef"]["name"].as_str().expect("settings come from a ConfigMap");
    let map = objects.iter().find(|o| o["kind"] == "ConfigMap" && o["metadata"]["name"] == config).expect("the ConfigMap is rendered");
    map["data"].as_object().unwrap().iter().map(|(k, v)| (k.clone(), v.as_str().unwrap().to_string())).collect()
}

fn setting<'a>(settings: &'a [(String, String)], name: &str) -> &'a str {
    settings.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str()).unwrap_or_else(|| panic!("no {name} among the settings"))
}

/// The `key` of the rendered Secret `name`, decoded.
pub fn secret_value(objects: &[Value], name: &str, key: &str) -> String {
    use base64::Engine as _;
    let secret = objects.iter().find(|o| o["kind"] == "Secret" && o["metadata"]["name"] == name).expect("the Secret is rendered");
    // A long value is folded over lines, which YAML reads back with spaces.
    let raw: String = secret["data"][key].as_str().unwrap_or_else(|| panic!("no {key} in {name}")).split_whitespace().collect();
    String::from_utf8(base64::engine::general_purpose::STANDARD.decode(raw).unwrap()).unwrap()
}

/// `N` in a Dockerfile line's `FLAG N` (e.g. `--uid 10001`).
fn dockerfile_number(dockerfile: &str, command: &str, flag: &str) -> u64 {
    let line = dockerfile.lines().find(|l| l.contains(command) && l.contains(flag)).unwrap_or_else(|| panic!("no `{command} {flag}`"));
    let after = line.split(flag).nth(1).unwrap().split_whitespace().next().unwrap();
    after.parse().unwrap()
}

#[tokio::test]
#[ignore = "needs kubectl"]
async fn the_manifests_agree_with_the_binary_and_the_image() {
    let dockerfile = std::fs::read_to_string(root().join("docker/Dockerfile")).unwrap();
    let help = Command::new(env!("CARGO_BIN_EXE_stepstare")).args(["serve", "--help"]).output().unwrap();
    let help = String::from_utf8(help.stdout).unwrap();
    for name in OVERLAYS {
        let objects = objects(&render(&overlay(name)));
        let deployment = object(&objects, "Deployment", "stepstare");
        let pod = &deployment["spec"]["template"]["spec"];
        let container = &pod["containers"][0];
        assert_eq!(container["name"], "stepstare");
        let settings = settings(&objects, container);

        // Every setting is one the binary reads.
        let named: Vec<&str> = settings
            .iter()
            .map(|(k, _)| k.as_str())
            .chain(container["env"].as_array().unwrap().iter().map(|e| e["name"].as_str().unwrap()))
            .collect();
        for n in &named {
            assert!(help.contains(&format!("[env: {n}")), "{name}: `stepstare serve` reads no {n}");
        }

        // One port: the image's, the settings', the container's, the Service's and the NetworkPolicy's.
        let listen = setting(&settings, "STEPSTARE_LISTEN");
        let port: u64 = listen.rsplit(':').next().unwrap().parse().unwrap();
        assert!(
            dockerfile.contains(&format!("EXPOSE {port}")) && dockerfile.contains(&format!("STEPSTARE_LISTEN={listen}")),
            "the image listens elsewhere than {listen}"
        );
        assert_eq!(container["ports"][0]["name"], "http");
        assert_eq!(container["ports"][0]["containerPort"], port);
        let service = object(&objects, "Service", "stepstare");
        assert_eq!(service["spec"]["ports"][0]["targetPort"], "http");
        assert_eq!(service["spec"]["selector"], deployment["spec"]["selector"]["matchLabels"], "the Service selects the pods");
        let policy = object(&objects, "NetworkPolicy", "stepstare");
        assert_eq!(policy["spec"]["ingress"][0]["ports"][0]["port"], "http");
        assert_eq!(policy["spec"]["podSelector"]["matchLabels"], deployment["spec"]["selector"]["matchLabels"]);

        // The image's user.
        let security = &pod["securityContext"];
        assert_eq!(security["runAsUser"], dockerfile_number(&dockerfile, "useradd", "--uid"), "{name}: runAsUser");
        assert_eq!(security["runAsGroup"], dockerfile_number(&dockerfile, "useradd", "--gid"), "{name}: runAsGroup");
        assert_eq!(security["fsGroup"], dockerfile_number(&dockerfile, "groupadd", "--gid"), "{name}: fsGroup");

        // The grace period outlasts the shutdown delay and the drain deadline.
        let ms = |k: &str| setting(&settings, k).parse::<u64>().unwrap();
        let grace_ms = pod["terminationGracePeriodSeconds"].as_u64().unwrap() * 1000;
        assert!(grace_ms > ms("STEPSTARE_SHUTDOWN_DELAY_MS") + ms("STEPSTARE_DRAIN_TIMEOUT_MS") + 2000, "{name}: grace {grace_ms} ms");

        // The probes: on the named port, the paths the issue fixes, answered
        // 200 by the binary run with these settings.
        let (mut child, base) = crate::common::start_binary_env("memory://", &[], &settings);
        for (probe, path) in [("startupProbe", "/healthz"), ("livenessProbe", "/healthz"), ("readinessProbe", "/readyz")] {
            let get = &container[probe]["httpGet"];
            assert_eq!((get["path"].as_str(), get["port"].as_str()), (Some(path), Some("http")), "{name}: {probe}");
            let r = reqwest::get(format!("{base}{path}")).await.unwrap();
            assert_eq!(r.status(), 200, "{name}: {probe} {path}");
        }
        let _ = child.kill();
        let _ = child.wait();

        match name {
            "single" => {
                assert_eq!(deployment["spec"]["replicas"], 1);
                assert_eq!(deployment["spec"]["strategy"]["type"], "Recreate");
                let database = setting(&settings, "STEPSTARE_DATABASE");
                let mount = container["volumeMounts"].as_array().unwrap().iter().find(|m| m["name"] == "data").unwrap();
                let file = database.strip_prefix("sqlite://").expect("SQLite");
                assert!(file.starts_with(&format!("{}/", mount["mountPath"].as_str().unwrap())), "{database} is not on the volume");
            }
            _ => {
                // The database URL names the PostgreSQL Service, its port and the password it was made with.
                let from = &container["env"].as_array().unwrap().iter().find(|e| e["name"] == "STEPSTARE_DATABASE").unwrap()["valueFrom"]["secretKeyRef"];
                let url = secret_value(&objects, from["name"].as_str().unwrap(), from["key"].as_str().unwrap());
                let postgres = object(&objects, "Service", "stepstare-postgresql");
                let sts = object(&objects, "StatefulSet", "stepstare-postgresql");
                let db = &sts["spec"]["template"]["spec"]["containers"][0];
                let env = |k: &str| db["env"].as_array().unwrap().iter().find(|e| e["name"] == k).unwrap().clone();
                let password_ref = &env("POSTGRES_PASSWORD")["valueFrom"]["secretKeyRef"];
                let password = secret_value(&objects, password_ref["name"].as_str().unwrap(), password_ref["key"].as_str().unwrap());
                let want = format!(
                    "postgres://{}:{password}@{}:{}/{}",
                    env("POSTGRES_USER")["value"].as_str().unwrap(),
                    postgres["metadata"]["name"].as_str().unwrap(),
                    postgres["spec"]["ports"][0]["port"],
                    env("POSTGRES_DB")["value"].as_str().unwrap()
                );
                assert_eq!(url, want, "the database URL and the database agree");
                assert_eq!(sts["spec"]["serviceName"], postgres["metadata"]["name"]);
                let hpa = object(&objects, "HorizontalPodAutoscaler", "stepstare");
                assert_eq!(hpa["spec"]["scaleTargetRef"]["name"], deployment["metadata"]["name"]);
            }
        }
    }
}
