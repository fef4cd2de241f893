//! docker/compose.yaml run for real with podman-compose: the default
//! service keeps a profile on its volume across `down` and `up`; the
//! `replicas` profile's two servers share one PostgreSQL; `down -v` leaves
//! nothing behind. The image is the container test's; PostgreSQL's is the
//! local one where no registry answers (docker/local-images.sh).

use crate::common::{profile, wait_ready};
use crate::container::{image, local_images, podman_ok};
use serde_json::Value;
use std::process::Command;
use std::time::Duration;

/// One podman-compose project of this test, with its published ports.
struct Project {
    name: String,
    ports: [u16; 3],
    image: &'static str,
}

impl Project {
    fn compose(&self, args: &[&str]) -> std::process::Output {
        Command::new("podman-compose")
            .args(["-f", "docker/compose.yaml", "-p", &self.name])
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env("STEPSTARE_IMAGE", self.image)
            .env("STEPSTARE_HOST_PORT", self.ports[0].to_string())
            .env("STEPSTARE_REPLICA_A_PORT", self.ports[1].to_string())
            .env("STEPSTARE_REPLICA_B_PORT", self.ports[2].to_string())
            .output()
            .unwrap_or_else(|e| panic!("podman-compose (pip install podman-compose): {e}"))
    }

    fn compose_ok(&self, args: &[&str]) {
        let out = self.compose(args);
        assert!(
            out.status.success(),
            "podman-compose {args:?}: {}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }

    fn base(&self, i: usize) -> String {
        format!("http://127.0.0.1:{}", self.ports[i])
    }

    /// Names of podman's `kind` objects (`ps -a`, `volume`, `network`) of this project.
    fn left(&self, kind: &[&str]) -> Vec<String> {
        let mut args = kind.to_vec();
        args.extend(["--format", if kind[0] == "ps" { "{{.Names}}" } else { "{{.Name}}" }]);
        podman_ok(&args).lines().filter(|n| n.starts_with(&self.name)).map(str::to_string).collect()
    }
}

impl Drop for Project {
    fn drop(&mut self) {
        let _ = self.compose(&["--profile", "replicas", "down", "-v"]);
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

#[test]
#[ignore = "needs podman (root, runc), podman-compose (pip) and debootstrap or registry access: .ci/run installs them"]
fn the_compose_file_runs_the_service_and_its_replicas() {
    let project = Project {
        name: format!("stepstare-compose-{}", std::process::id()),
        ports: [free_port(), free_port(), free_port()],
        image: image(),
    };
    local_images(true);
    let rt = tokio::runtime::Runtime::new().unwrap();
    let client = reqwest::Client::builder().timeout(Duration::from_secs(10)).build().unwrap();

    // The default service: a profile survives down and up on the volume.
    project.compose_ok(&["up", "-d", "--no-build"]);
    let created: Value = rt.block_on(async {
        wait_ready(&client, &project.base(0), Duration::from_secs(60)).await;
        let r = client.post(format!("{}/v1/profiles", project.base(0))).json(&profile("compose")).send().await.unwrap();
        assert_eq!(r.status(), 201);
        r.json().await.unwrap()
    });
    project.compose_ok(&["down"]);
    assert!(project.left(&["ps", "-a"]).is_empty(), "containers after down: {:?}", project.left(&["ps", "-a"]));
    project.compose_ok(&["up", "-d", "--no-build"]);
    rt.block_on(async {
        wait_ready(&client, &project.base(0), Duration::from_secs(60)).await;
        let r = client.get(format!("{}/v1/profiles/{}", project.base(0), created["id"].as_str().unwrap())).send().await.unwrap();
        assert_eq!(r.status(), 200, "the profile is still on the volume");
        assert_eq!(r.json::<Value>().await.unwrap(), created);
    });

    // The replicas: one writes, the other reads.
    project.compose_ok(&["--profile", "replicas", "up", "-d", "--no-build"]);
    rt.block_on(async {
        // The servers exit until PostgreSQL answers; the restart policy
        // brings them back.
        wait_ready(&client, &project.base(1), Duration::from_secs(90)).await;
        wait_ready(&client, &project.base(2), Duration::from_secs(90)).await;
        let r = client.post(format!("{}/v1/profiles", project.base(1))).json(&profile("shared")).send().await.unwrap();
        assert_eq!(r.status(), 201);
        let shared: Value = r.json().await.unwrap();
        let r = client.get(format!("{}/v1/profiles/{}", project.base(2), shared["id"].as_str().unwrap())).send().await.unwrap();
        assert_eq!(r.status(), 200);
        assert_eq!(r.json::<Value>().await.unwrap(), shared, "the replicas share the registry");
        let r = client.get(format!("{}/v1/profiles/{}", project.base(1), created["id"].as_str().unwrap())).send().await.unwrap();
        assert_eq!(r.status(), 404, "the SQLite service's profile is not in PostgreSQL");
    });

    project.compose_ok(&["--profile", "replicas", "down", "-v"]);
    for kind in [&["ps", "-a"][..], &["volume", "ls"], &["network", "ls"]] {
        assert!(project.left(kind).is_empty(), "{kind:?} after down -v: {:?}", project.left(kind));
    }
}
