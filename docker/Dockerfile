# stepstare service image. Build from the repository root:
#   docker build -f docker/Dockerfile -t stepstare .
#   podman build --format docker -f docker/Dockerfile -t stepstare .
# Without an image registry, docker/local-images.sh makes the two base
# images first; tests/it/container.rs builds and runs this file with podman.

# --- build stage: dependencies first, so source edits reuse their layer ---
FROM rust:1.95-slim-bookworm AS build
WORKDIR /src
# The image's binary carries no debug information (the local release
# profile keeps line tables): 88 MB against 17 MB in the runtime image.
ENV CARGO_PROFILE_RELEASE_DEBUG=0 \
    CARGO_PROFILE_RELEASE_STRIP=symbols
COPY Cargo.toml Cargo.lock rustfmt.toml ./
# The workspace's other member (the load test) must be present for cargo to
# read the workspace; `cargo build` builds only the root package.
COPY load/Cargo.toml ./load/Cargo.toml
# Dummy targets with the manifest's names (every [[bench]] read from it, so
# a new bench needs no change here) let `cargo build` compile and cache
# every dependency before the real sources are copied in.
RUN mkdir -p src benches load/src \
 && echo 'fn main() {}' > src/main.rs \
 && echo 'fn main() {}' > load/src/main.rs \
 && echo '' > src/lib.rs \
 && for b in $(awk '/^\[\[bench\]\]/ { bench = 1; next } bench && /^name/ { gsub(/"/, "", $3); print $3; bench = 0 }' Cargo.toml); do \
      echo 'fn main() {}' > "benches/$b.rs"; \
    done \
 && cargo build --release --locked \
 && rm -rf src benches load/src
COPY src ./src
COPY load/src ./load/src
COPY benches ./benches
COPY openapi ./openapi
COPY migrations ./migrations
# Touch so cargo sees the real sources as newer than the dummy build.
RUN touch src/main.rs src/lib.rs load/src/main.rs && cargo build --release --locked

# --- runtime stage: a small Debian with the binary, as a non-root user ---
FROM debian:bookworm-slim AS runtime
# uid and gid 10001: the Kubernetes manifests' runAsUser, runAsGroup and
# fsGroup (tests/it/kubernetes.rs checks that they agree).
RUN groupadd --system --gid 10001 stepstare \
 && useradd --system --uid 10001 --gid 10001 --home-dir /data --shell /usr/sbin/nologin stepstare \
 && mkdir -p /data && chown stepstare:stepstare /data
COPY --from=build /src/target/release/stepstare /usr/local/bin/stepstare
ENV STEPSTARE_LISTEN=0.0.0.0:8080 \
    STEPSTARE_DATABASE=sqlite:///data/stepstare.db \
    STEPSTARE_LOG_FORMAT=json
VOLUME ["/data"]
EXPOSE 8080
USER stepstare
WORKDIR /data
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["/usr/local/bin/stepstare", "healthcheck", "--url", "http://127.0.0.1:8080/healthz"]
ENTRYPOINT ["/usr/local/bin/stepstare"]
CMD ["serve"]
