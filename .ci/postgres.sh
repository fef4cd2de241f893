#!/usr/bin/env bash
# A throwaway PostgreSQL server on a loopback port for the tests.
#   source .ci/postgres.sh; pg_up; ...; pg_down
# Exports STEPSTARE_TEST_POSTGRES (admin URL) and STEPSTARE_TEST_PGDATA.
# Needs Debian's postgresql package (installed by .ci/run) and root, which
# runs the server as the `postgres` user.
# Sourced: leaves the caller's shell options alone.

PG_PORT="${PG_PORT:-55432}"
PG_BIN="$(ls -d /usr/lib/postgresql/*/bin | sort -V | tail -n 1)"

pg_as() {
  if [ "$(id -u)" = 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi
}

pg_up() {
  export STEPSTARE_TEST_PGDATA="$(mktemp -d /tmp/stepstare-pg.XXXXXX)"
  chown postgres "$STEPSTARE_TEST_PGDATA" 2>/dev/null || true
  pg_as "$PG_BIN/initdb" -D "$STEPSTARE_TEST_PGDATA" -U postgres --auth=trust >/dev/null
  cat >> "$STEPSTARE_TEST_PGDATA/postgresql.conf" <<CONF
port = $PG_PORT
listen_addresses = '127.0.0.1'
unix_socket_directories = '$STEPSTARE_TEST_PGDATA'
fsync = off
CONF
  pg_as "$PG_BIN/pg_ctl" -D "$STEPSTARE_TEST_PGDATA" -w -l "$STEPSTARE_TEST_PGDATA/server.log" start >/dev/null
  export STEPSTARE_TEST_POSTGRES="postgres://postgres@127.0.0.1:$PG_PORT/postgres"
  export STEPSTARE_TEST_PG_CTL="$PG_BIN/pg_ctl"
}

pg_down() {
  if [ -n "${STEPSTARE_TEST_PGDATA:-}" ] && [ -d "$STEPSTARE_TEST_PGDATA" ]; then
    pg_as "$PG_BIN/pg_ctl" -D "$STEPSTARE_TEST_PGDATA" -w -m fast stop >/dev/null 2>&1 || true
    rm -rf "$STEPSTARE_TEST_PGDATA"
  fi
}
