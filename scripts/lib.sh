# Shared by the scripts in scripts/: a release server on a free loopback port.
# Source it; then `start_server [laserkin serve options...]` sets SERVER_PID, SERVER_PORT and
# SERVER_URL, and `stop_server` ends that server (only that one, by its PID). Everything here
# stays on 127.0.0.1.

LASERKIN_BIN=${LASERKIN_BIN:-target/release/laserkin}

build_server() {
  if [[ -z ${LASERKIN_NO_BUILD:-} ]]; then
    cargo build --release --quiet --bin laserkin
  fi
}

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()'
}

# start_server [options...]: starts the server, waits for /healthz (10 s at most).
start_server() {
  SERVER_PORT=$(free_port)
  SERVER_URL="http://127.0.0.1:${SERVER_PORT}"
  SERVER_LOG=$(mktemp "${TMPDIR:-/tmp}/laserkin-server.XXXXXX.log")
  RUST_LOG=${RUST_LOG:-warn} "$LASERKIN_BIN" serve --addr "127.0.0.1:${SERVER_PORT}" "$@" >"$SERVER_LOG" 2>&1 &
  SERVER_PID=$!
  for _ in $(seq 100); do
    if curl -fsS --max-time 1 "${SERVER_URL}/healthz" >/dev/null 2>&1; then
      return 0
    fi
    if ! kill -0 "$SERVER_PID" 2>/dev/null; then
      echo "the server exited:" >&2
      cat "$SERVER_LOG" >&2
      return 1
    fi
    sleep 0.1
  done
  echo "the server did not answer /healthz within 10 s" >&2
  cat "$SERVER_LOG" >&2
  return 1
}

stop_server() {
  if [[ -n ${SERVER_PID:-} ]] && kill -0 "$SERVER_PID" 2>/dev/null; then
    kill -TERM "$SERVER_PID" 2>/dev/null || true
    for _ in $(seq 50); do
      kill -0 "$SERVER_PID" 2>/dev/null || break
      sleep 0.1
    done
    kill -KILL "$SERVER_PID" 2>/dev/null || true
    wait "$SERVER_PID" 2>/dev/null || true
  fi
  SERVER_PID=
}

# rss_kb PID: the resident set size of PID, kB (VmRSS of /proc/PID/status).
rss_kb() {
  awk '/^VmRSS:/ {print $2}' "/proc/$1/status"
}
