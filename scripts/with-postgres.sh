#!/usr/bin/env bash
# Run a command against a real PostgreSQL server, with XRL_TEST_DATABASE_URL pointing at it.
#
#   scripts/with-postgres.sh .venv/bin/pytest tests/service
#
# Uses $XRL_TEST_POSTGRES_URL when set. Otherwise starts a throwaway cluster (initdb + pg_ctl)
# on a free local port from the server binaries in /usr/lib/postgresql/*/bin, and removes it
# afterwards. With neither, it says so and exits 0, or 1 under CI=true, where the PostgreSQL
# pass must run (.ci/run installs the binaries first).
set -euo pipefail

if [ -n "${XRL_TEST_POSTGRES_URL:-}" ]; then
  XRL_TEST_DATABASE_URL="$XRL_TEST_POSTGRES_URL" exec "$@"
fi

pg_bin=$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n 1 || true)
if [ -z "$pg_bin" ] || [ ! -x "$pg_bin/initdb" ]; then
  case "${CI:-}" in
    true|TRUE|True|1|yes)
      echo "with-postgres: CI=true and no PostgreSQL server binaries (initdb in /usr/lib/postgresql/*/bin): apt-get install postgresql" >&2
      exit 1 ;;
  esac
  echo "with-postgres: no PostgreSQL server binaries (apt-get install postgresql); the suite ran on SQLite only" >&2
  exit 0
fi

data=$(mktemp -d /tmp/xrl-pg.XXXXXX)
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
as_pg=()
if [ "$(id -u)" = 0 ]; then
  # initdb refuses to run as root: the cluster belongs to the postgres user.
  id postgres >/dev/null 2>&1 || useradd --system --no-create-home postgres
  chown postgres "$data"
  as_pg=(runuser -u postgres --)
fi
cleanup() {
  "${as_pg[@]}" "$pg_bin/pg_ctl" -D "$data" -m immediate stop >/dev/null 2>&1 || true
  rm -rf "$data"
}
trap cleanup EXIT

"${as_pg[@]}" "$pg_bin/initdb" -D "$data" -U xrl -A trust -E UTF8 --no-sync >/dev/null
"${as_pg[@]}" "$pg_bin/pg_ctl" -D "$data" -l "$data/server.log" -w \
  -o "-p $port -k $data -c listen_addresses=127.0.0.1 -c fsync=off -c max_connections=200" \
  start >/dev/null
"$pg_bin/createdb" -h 127.0.0.1 -p "$port" -U xrl xrl_test
echo "with-postgres: PostgreSQL $("$pg_bin/postgres" --version | awk '{print $3}') on 127.0.0.1:$port" >&2
XRL_TEST_DATABASE_URL="postgresql+psycopg://xrl@127.0.0.1:$port/xrl_test" "$@"
