#!/usr/bin/env bash
# Make docker/Dockerfile's two base images locally when no image registry
# answers, under the names the Dockerfile asks for:
#   debian:bookworm-slim       debootstrap --variant=minbase bookworm from the
#                              Debian mirror apt uses here, slimmed, imported
#   rust:<version>-slim-bookworm  that base + gcc/libc6-dev + this machine's
#                              own Rust toolchain (the same version, copied in)
# and, when asked for with `postgres`, the PostgreSQL image that
# deploy/kubernetes/overlays/replicas runs:
#   postgres:<major>-bookworm  that base + Debian's postgresql-<major>, the
#                              postgres user as uid 999 and an entry point
#                              with the official image's variables
#                              (docker/postgres-entrypoint.sh)
# Idempotent: an image that exists (or can be pulled) is left alone. With
# registry access, plain `docker build` needs none of this.
#
# Usage: docker/local-images.sh [podman|docker] [postgres]   (default: podman)
# Needs root (debootstrap), debootstrap, and the container tool.
set -euo pipefail
cd "$(dirname "$0")/.."
tool=${1:-podman}
want_postgres=${2:-}

# The names, read from the Dockerfile so the two cannot drift apart.
rust_image=$(awk '/^FROM .* AS build/ {print $2}' docker/Dockerfile)
debian_image=$(awk '/^FROM .* AS runtime/ {print $2}' docker/Dockerfile)
[[ $rust_image == rust:*-slim-bookworm && $debian_image == debian:bookworm-slim ]] || {
  echo "local-images.sh: unexpected base images '$rust_image' / '$debian_image' in docker/Dockerfile" >&2
  exit 1
}
postgres_image=$(awk '$1 == "image:" && $2 ~ /^postgres:/ {print $2}' deploy/kubernetes/overlays/replicas/postgresql.yaml)
[[ $postgres_image =~ ^postgres:[0-9]+-bookworm$ ]] || {
  echo "local-images.sh: unexpected image '$postgres_image' in deploy/kubernetes/overlays/replicas/postgresql.yaml" >&2
  exit 1
}
# Short names resolve to Docker Hub's library; tag them so, so that a
# `FROM rust:…` finds the local image exactly as it would the pulled one.
qualified() { echo "docker.io/library/$1"; }

have() {
  if "$tool" image inspect "$(qualified "$1")" >/dev/null 2>&1; then
    echo "local-images.sh: $1 exists"
    return 0
  fi
  if timeout 120 "$tool" pull -q "$(qualified "$1")" >/dev/null 2>&1; then
    echo "local-images.sh: $1 pulled"
    return 0
  fi
  return 1
}

work=$(mktemp -d /var/tmp/stepstare-images.XXXXXX)
trap 'rm -rf "$work"' EXIT

# The Debian mirror as configured in apt (deb822 sources first, then the
# one-line format), and its security archive if one is configured.
apt_uri() {
  local pattern=$1
  {
    grep -h '^URIs:' /etc/apt/sources.list.d/*.sources 2>/dev/null | awk '{print $2}'
    grep -h '^deb ' /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null | awk '{for (i = 2; i <= NF; i++) if ($i ~ /^[a-z]+:\/\//) {print $i; break}}'
  } | grep -E "$pattern" | head -n 1
}

if ! have "$debian_image"; then
  mirror=$(apt_uri '/debian/?$' || true)
  mirror=${mirror:-http://deb.debian.org/debian}
  security=$(apt_uri 'debian-security/?$' || true)
  echo "local-images.sh: debootstrap bookworm from $mirror"
  debootstrap --variant=minbase bookworm "$work/rootfs" "$mirror" >"$work/debootstrap.log" 2>&1 || {
    tail -n 20 "$work/debootstrap.log" >&2
    exit 1
  }
  root=$work/rootfs
  {
    echo "deb $mirror bookworm main"
    echo "deb $mirror bookworm-updates main"
    if [[ -n $security ]]; then echo "deb $security bookworm-security main"; fi
  } >"$root/etc/apt/sources.list"
  # As in Debian's own slim images: no documentation, manual pages or
  # translations now, nor from packages installed later.
  cat >"$root/etc/dpkg/dpkg.cfg.d/slim" <<'EOF'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/info/*
path-exclude /usr/share/locale/*
path-include /usr/share/locale/locale.alias
EOF
  find "$root/usr/share/doc" -mindepth 2 ! -name copyright ! -type d -delete
  rm -rf "$root"/usr/share/man/* "$root"/usr/share/info/* "$root"/var/cache/apt/*.bin \
    "$root"/var/cache/apt/archives/*.deb "$root"/var/lib/apt/lists/* "$root"/var/log/*.log
  find "$root/usr/share/locale" -mindepth 1 -maxdepth 1 ! -name locale.alias -exec rm -rf {} +
  tar --numeric-owner -C "$root" -c . | "$tool" import -q \
    --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
    --change 'CMD ["bash"]' - "$(qualified "$debian_image")" >/dev/null
  echo "local-images.sh: made $debian_image"
fi

if ! have "$rust_image"; then
  want=${rust_image#rust:}
  want=${want%%-*}
  host=$(rustc --version | awk '{print $2}')
  [[ $host == "$want" || $host == "$want".* ]] || {
    echo "local-images.sh: docker/Dockerfile asks for Rust $want, this machine has $host" >&2
    exit 1
  }
  sysroot=$(rustc --print sysroot)
  triple=$(rustc -vV | awk '/^host:/ {print $2}')
  # The toolchain without its documentation (share/ is mostly HTML).
  mkdir -p "$work/ctx/toolchain"
  cp -a "$sysroot/bin" "$sysroot/lib" "$work/ctx/toolchain/"
  if [[ -d $sysroot/libexec ]]; then cp -a "$sysroot/libexec" "$work/ctx/toolchain/"; fi
  # This machine's own trust anchors beyond Debian's (a TLS-inspecting
  # egress proxy's CA, say), so that cargo in the build stage reaches the
  # registry as the host's cargo does. Build stage only: not in the runtime.
  mkdir -p "$work/ctx/ca"
  if compgen -G '/usr/local/share/ca-certificates/*.crt' >/dev/null; then
    cp /usr/local/share/ca-certificates/*.crt "$work/ctx/ca/"
  fi
  cat >"$work/ctx/Containerfile" <<EOF
FROM $(qualified "$debian_image")
RUN apt-get update \\
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends ca-certificates gcc libc6-dev \\
 && rm -rf /var/lib/apt/lists/*
COPY ca /usr/local/share/ca-certificates/
RUN update-ca-certificates >/dev/null
COPY toolchain /usr/local/rustup/toolchains/$host-$triple
ENV RUSTUP_HOME=/usr/local/rustup \\
    CARGO_HOME=/usr/local/cargo \\
    PATH=/usr/local/cargo/bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \\
    RUST_VERSION=$host
RUN mkdir -p /usr/local/cargo/bin \\
 && for b in cargo rustc rustdoc; do ln -s /usr/local/rustup/toolchains/$host-$triple/bin/\$b /usr/local/cargo/bin/\$b; done \\
 && cargo --version && rustc --version
EOF
  "$tool" build --network host -q -t "$(qualified "$rust_image")" "$work/ctx" >/dev/null
  echo "local-images.sh: made $rust_image (Rust $host from this machine)"
fi

if [[ $want_postgres == postgres ]] && ! have "$postgres_image"; then
  major=${postgres_image#postgres:}
  major=${major%%-*}
  mkdir -p "$work/pg"
  cp docker/postgres-entrypoint.sh "$work/pg/entrypoint.sh"
  # As in the official image: the postgres user is uid and gid 999 (made
  # before the package, which then keeps it), no cluster made at install,
  # the server's binaries on the PATH.
  cat >"$work/pg/Containerfile" <<EOF
FROM $(qualified "$debian_image")
RUN groupadd --system --gid 999 postgres \\
 && useradd --system --uid 999 --gid 999 --home-dir /var/lib/postgresql --shell /bin/bash postgres \\
 && mkdir -p /etc/postgresql-common \\
 && echo 'create_main_cluster = false' >/etc/postgresql-common/createcluster.conf \\
 && apt-get update \\
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends postgresql-$major \\
 && rm -rf /var/lib/apt/lists/* \\
 && mkdir -p /var/lib/postgresql/data /var/run/postgresql \\
 && chown -R postgres:postgres /var/lib/postgresql /var/run/postgresql
COPY entrypoint.sh /usr/local/bin/postgres-entrypoint
ENV PATH=/usr/lib/postgresql/$major/bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \\
    PGDATA=/var/lib/postgresql/data
USER postgres
EXPOSE 5432
ENTRYPOINT ["/usr/local/bin/postgres-entrypoint"]
EOF
  "$tool" build --network host -q -t "$(qualified "$postgres_image")" "$work/pg" >/dev/null
  echo "local-images.sh: made $postgres_image (Debian's postgresql-$major)"
fi
