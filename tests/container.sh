#!/usr/bin/env bash
# The container test: builds the image from the repository's Dockerfile with podman, runs it the
# way Kubernetes will (non-root, read-only root filesystem, no capabilities, no new privileges),
# and checks it from the outside: health check, /healthz, POST /solve {} and its numbers, the
# viewer, Swagger UI, the OpenAPI document, the WebSocket stream, a bounded load with the
# container's peak memory, and a graceful, quick `podman stop`.
#
#   bash tests/container.sh                 build + test (as root; the first run builds the base images)
#   SKIP_BUILD=1 bash tests/container.sh    test an image already built as $IMAGE
#
# Environment: IMAGE (default localhost/laserkin:test), SHARED_CONTAINER (default
# <repo>/../shared/container, where make-base-images and the podman wrapper live),
# LOAD_REQUESTS (default 400). The image is kept afterwards (its layers are the next build's cache).
# Ends with `container: N passed, N failed, N skipped`; exits non-zero on any failure.
set -euo pipefail

root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel 2>/dev/null || (cd "$(dirname "$0")/.." && pwd))
shared=${SHARED_CONTAINER:-$root/../shared/container}
shared=$(cd "$shared" && pwd)
pm="$shared/podman"
image=${IMAGE:-localhost/laserkin:test}
load_requests=${LOAD_REQUESTS:-400}
name="laserkin-test-$$"
work=$(mktemp -d "${TMPDIR:-/tmp}/laserkin-container.XXXXXX")

passed=0 failed=0 skipped=0
ok() { passed=$((passed + 1)); echo "ok    $*"; }
bad() { failed=$((failed + 1)); echo "FAIL  $*"; }
skip() { skipped=$((skipped + 1)); echo "skip  $*"; }
# check DESCRIPTION COMMAND...: one pass or one failure, never an exit.
check() {
  local what=$1
  shift
  if "$@" >"$work/check.out" 2>&1; then ok "$what"; else bad "$what"; sed 's/^/      /' "$work/check.out" | tail -20; fi
}
summary() { echo "container: $passed passed, $failed failed, $skipped skipped"; }
die() { bad "$*"; logs; summary; exit 1; }
logs() { "$pm" logs "$name" 2>/dev/null | tail -30 | sed 's/^/      log: /' || true; }
# podman here has no systemd to schedule health checks and says so on stderr; keep that out.
quiet() { "$@" 2> >(grep -v 'systemd' >&2); }

cleanup() {
  local rc=$?
  [[ -n "${ws_pid:-}" ]] && kill "$ws_pid" 2>/dev/null || true
  "$pm" rm -f -t 0 "$name" >/dev/null 2>&1 || true
  rm -rf "$work"
  exit "$rc"
}
trap cleanup EXIT

ms() { date +%s%3N; }

# --- helpers in Python (standard library only) -----------------------------------------------

cat >"$work/check_solve.py" <<'EOF'
"""POST /solve {}: the default task's 300 points and the accuracy the design promises."""
import json, math, sys
d = json.load(open(sys.argv[1]))
def finite(x):
    if isinstance(x, float): assert math.isfinite(x), "non-finite number"
    elif isinstance(x, dict): [finite(v) for v in x.values()]
    elif isinstance(x, list): [finite(v) for v in x]
finite(d)
r = d["results"]
assert d["points"] == 300, f"points = {d['points']}"
assert len(d["trajectory"]["positions"]) == 300, "trajectory length"
assert set(r) == {"analytic", "open_loop", "closed_loop", "nullspace"}, f"methods {sorted(r)}"
for m in ("analytic", "closed_loop"):
    pe = r[m]["metrics"]["position_error"]["max"]; oe = r[m]["metrics"]["orientation_error"]["max"]
    assert pe <= 1e-9, f"{m} position_error.max = {pe}"
    assert oe <= 1e-9, f"{m} orientation_error.max = {oe}"
    assert len(r[m]["joints"]) == 300 and len(r[m]["joints"][0]) == 6, f"{m} joints shape"
ns = r["nullspace"]["nullspace"]
assert ns["active"] is False, f"nullspace active = {ns['active']}"
print("points 300; max position error analytic %.1e, closed_loop %.1e mm; nullspace inactive (projected gradient %.1e)"
      % (r["analytic"]["metrics"]["position_error"]["max"], r["closed_loop"]["metrics"]["position_error"]["max"],
         ns["projected_gradient_norm"]["max"]))
EOF

cat >"$work/ws.py" <<'EOF'
"""A minimal RFC 6455 client. ws.py PORT full: one {} request, expect started, 300 steps, result,
done and close 1000. ws.py PORT hold: a paced request; print `ready` after `started`, then wait
for the server's close and print its code. Exit 0 ok, 1 failure, 3 no WebSocket endpoint (404)."""
import base64, hashlib, json, os, socket, struct, sys, time

port, mode = int(sys.argv[1]), sys.argv[2]
for attempt in range(30):
    try:
        s = socket.create_connection(("127.0.0.1", port), timeout=20)
        break
    except ConnectionRefusedError:
        if attempt == 29: raise
        time.sleep(0.1)
key = base64.b64encode(os.urandom(16)).decode()
s.sendall((f"GET /ws/solve HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
           f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
buf = b""
while b"\r\n\r\n" not in buf:
    chunk = s.recv(4096)
    if not chunk: sys.exit("connection closed during the handshake")
    buf += chunk
head, buf = buf.split(b"\r\n\r\n", 1)
lines = head.decode("latin-1").split("\r\n")
status = int(lines[0].split()[1])
if status == 404: sys.exit(3)
if status != 101: sys.exit(f"handshake answered {lines[0]}")
headers = {k.strip().lower(): v.strip() for k, v in (l.split(":", 1) for l in lines[1:] if ":" in l)}
want = base64.b64encode(hashlib.sha1((key + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11").encode()).digest()).decode()
if headers.get("sec-websocket-accept") != want: sys.exit("bad Sec-WebSocket-Accept")

def read(n):
    global buf
    while len(buf) < n:
        chunk = s.recv(65536)
        if not chunk: sys.exit("the connection closed without a close frame")
        buf += chunk
    out, buf = buf[:n], buf[n:]
    return out

def send(opcode, payload):
    mask = os.urandom(4)
    n = len(payload)
    hdr = bytes([0x80 | opcode]) + (bytes([0x80 | n]) if n < 126 else
          bytes([0x80 | 126]) + struct.pack("!H", n) if n < 65536 else bytes([0x80 | 127]) + struct.pack("!Q", n))
    s.sendall(hdr + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))

def message():
    """The next text message, or ('close', code)."""
    parts = []
    while True:
        b0, b1 = read(2)
        op, n = b0 & 0x0F, b1 & 0x7F
        if n == 126: n = struct.unpack("!H", read(2))[0]
        elif n == 127: n = struct.unpack("!Q", read(8))[0]
        mask = read(4) if b1 & 0x80 else None
        data = read(n)
        if mask: data = bytes(b ^ mask[i % 4] for i, b in enumerate(data))
        if op == 0x9: send(0xA, data); continue
        if op == 0xA: continue
        if op == 0x8:
            code = struct.unpack("!H", data[:2])[0] if len(data) >= 2 else 1005
            try: send(0x8, data[:2])
            except OSError: pass
            return ("close", code)
        parts.append(data)
        if b0 & 0x80: return ("text", json.loads(b"".join(parts)))

request = {} if mode == "full" else {"pace_ms": 200}
send(0x1, json.dumps(request).encode())
kind, first = message()
if kind != "text" or first.get("type") != "started": sys.exit(f"first message {first!r}, not started")
if mode == "hold":
    print("ready", flush=True)
    s.settimeout(30)
    while True:
        kind, m = message()
        if kind == "close":
            print(f"close {m}", flush=True); sys.exit(0)
steps, types = 0, []
while True:
    kind, m = message()
    if kind == "close": code = m; break
    types.append(m.get("type"))
    if m.get("type") == "step": steps += 1
    if m.get("type") == "error": sys.exit(f"error message {m}")
assert steps == 300, f"{steps} step messages"
assert "result" in types and types[-1] == "done", f"message types end with {types[-3:]}"
assert code == 1000, f"close code {code}"
print(f"started, {steps} steps, result, done, close 1000")
EOF

cat >"$work/load.py" <<'EOF'
"""Bounded load: load.py PORT CONNECTIONS REQUESTS, POST /solve on keep-alive connections. Every
request is the default task with its own closed-loop gain, so each is a real solve (no cache hit)."""
import http.client, json, sys, threading, time
port, conns, total = map(int, sys.argv[1:4])
lock, left, status, lat = threading.Lock(), [total], {}, []
def worker():
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    while True:
        with lock:
            if left[0] == 0: return
            left[0] -= 1
            body = b'{"closed_loop":{"gain":%.6f}}' % (50 + left[0] * 1e-6)
        t = time.perf_counter()
        try:
            c.request("POST", "/solve", body=body, headers={"content-type": "application/json"})
            r = c.getresponse(); r.read(); code = r.status
        except Exception:
            code = 0; c.close(); c = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
        with lock:
            status[code] = status.get(code, 0) + 1; lat.append(time.perf_counter() - t)
t0 = time.perf_counter()
ts = [threading.Thread(target=worker) for _ in range(conns)]
[t.start() for t in ts]; [t.join() for t in ts]
wall = time.perf_counter() - t0; lat.sort()
print(json.dumps({"requests": len(lat), "connections": conns, "rps": round(len(lat) / wall),
                  "p50_ms": round(lat[len(lat) // 2] * 1e3, 1), "status": status}))
sys.exit(0 if status.get(200, 0) == total else 1)
EOF

# --- build ------------------------------------------------------------------------------------

if [[ "${SKIP_BUILD:-0}" != 1 ]]; then
  echo "== base images (${shared}/make-base-images)"
  "$shared/make-base-images"
  echo "== podman build -t $image $root"
  t0=$(ms)
  if ! "$pm" build --format docker --network host -t "$image" "$root" >"$work/build.log" 2>&1; then
    tail -40 "$work/build.log"
    die "image build"
  fi
  ok "image build ($(( ($(ms) - t0) / 1000 )) s)"
fi
"$pm" image exists "$image" || die "no image $image"

size=$("$pm" image inspect --format '{{.Size}}' "$image")
base=$("$pm" image inspect --format '{{.Size}}' docker.io/library/debian:bookworm-slim 2>/dev/null || echo 0)
echo "      image $image: $((size / 1000000)) MB ($(( (size - base) / 1000000 )) MB above debian:bookworm-slim)"

conf=$("$pm" image inspect --format '{{.Config.User}}|{{json .Config.Entrypoint}}|{{json .Config.Cmd}}|{{.Config.StopSignal}}|{{json .Config.ExposedPorts}}|{{json .Config.Healthcheck.Test}}' "$image")
echo "      config: $conf"
check "image config: user 10001, exec-form entrypoint, SIGTERM, port 8080, HEALTHCHECK by the binary" \
  python3 - "$conf" <<'EOF'
import json, sys
user, ep, cmd, sig, ports, hc = sys.argv[1].split("|")
assert user.split(":")[0] == "10001", f"user {user}"
assert json.loads(ep) == ["/usr/local/bin/laserkin"], f"entrypoint {ep}"
assert sig in ("SIGTERM", "15"), f"stop signal {sig}"
assert "8080/tcp" in json.loads(ports), f"ports {ports}"
hc = json.loads(hc)
assert hc and hc[0] == "CMD" and hc[1:3] == ["/usr/local/bin/laserkin", "healthcheck"], f"healthcheck {hc} (built without --format docker?)"
EOF

# --- run --------------------------------------------------------------------------------------

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
url="http://127.0.0.1:$port"
# As deploy/deployment.yaml runs it: read-only root, no capabilities, no new privileges, its
# memory limit, JSON logs, two solve threads, 16 cache entries.
echo "== podman run $image on 127.0.0.1:$port (read-only root, all capabilities dropped, no new privileges, 1 GiB)"
quiet "$pm" run -d --name "$name" -p "127.0.0.1:$port:8080" \
  --read-only --cap-drop ALL --security-opt no-new-privileges --memory 1g \
  -e LASERKIN_LOG_FORMAT=json -e LASERKIN_SOLVE_THREADS=2 -e LASERKIN_CACHE_ENTRIES=16 "$image" >/dev/null \
  || die "podman run"

# Healthy: /healthz answers, then the image's own HEALTHCHECK passes. podman schedules its
# periodic checks with systemd timers, which this machine lacks, so run the check explicitly.
t0=$(ms)
until curl -fsS -m 2 -o /dev/null "$url/healthz" 2>/dev/null; do
  if (( $(ms) - t0 > 30000 )); then die "no answer on /healthz within 30 s"; fi
  if [[ "$("$pm" inspect --format '{{.State.Running}}' "$name")" != true ]]; then die "the container exited"; fi
  sleep 0.1
done
ok "serving after $(( $(ms) - t0 )) ms"
check "HEALTHCHECK (laserkin healthcheck inside the container) passes" quiet "$pm" healthcheck run "$name"
health=$("$pm" inspect --format '{{.State.Health.Status}}' "$name" 2>/dev/null || "$pm" inspect --format '{{.State.Healthcheck.Status}}' "$name")
check "health status is healthy (got: $health)" test "$health" = healthy
pid=$("$pm" inspect --format '{{.State.Pid}}' "$name")
check "PID 1 is the binary, running as uid 10001" bash -c \
  "[[ \$(awk '/^Uid/{print \$2}' /proc/$pid/status) == 10001 && \$(tr '\\0' ' ' </proc/$pid/cmdline) == '/usr/local/bin/laserkin serve ' ]]"

check "/bin/sleep exists for the Deployment's preStop hook" quiet "$pm" exec "$name" /bin/sleep 0

check "GET /healthz: 200, status ok, version" bash -c \
  "curl -fsS -m 5 '$url/healthz' | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d[\"status\"]==\"ok\" and d[\"version\"], d; print(d)'"

solve_check() {
  curl -fsS -m 30 -H 'content-type: application/json' -d '{}' "$url/solve" -o "$work/solve.json"
  python3 "$work/check_solve.py" "$work/solve.json"
}
check "POST /solve {}: 300 points, analytic and closed_loop errors <= 1e-9, nullspace inactive" solve_check
sed 's/^/      /' "$work/check.out"

check "GET /: the web viewer (HTML)" bash -c \
  "curl -fsS -m 5 -D '$work/h' '$url/' -o '$work/index.html' && grep -qi '^content-type: text/html' '$work/h' && grep -q 'joint motion viewer' '$work/index.html'"
check "GET /docs: Swagger UI served from the binary (page and bundle)" bash -c \
  "curl -fsSL -m 5 '$url/docs' | grep -q 'swagger-ui' && curl -fsS -m 5 -o /dev/null '$url/docs/swagger-ui-bundle.js'"
check "GET /openapi.json equals the committed openapi/openapi.json" bash -c \
  "curl -fsS -m 5 '$url/openapi.json' | python3 -c 'import json,sys; assert json.load(sys.stdin)==json.load(open(\"$root/openapi/openapi.json\")), \"differs\"'"

# --- WebSocket --------------------------------------------------------------------------------

ws_rc=0
python3 "$work/ws.py" "$port" full >"$work/ws.out" 2>&1 || ws_rc=$?
if [[ $ws_rc == 3 ]]; then
  skip "WebSocket /ws/solve: the server answers 404 (endpoint not built into this binary yet)"
  have_ws=0
elif [[ $ws_rc == 0 ]]; then
  ok "WebSocket /ws/solve: $(cat "$work/ws.out")"
  have_ws=1
else
  bad "WebSocket /ws/solve"; sed 's/^/      /' "$work/ws.out"
  have_ws=0
fi

# --- load and memory --------------------------------------------------------------------------

check "load: $load_requests distinct default-task POST /solve on 16 connections, all 200" python3 "$work/load.py" "$port" 16 "$load_requests"
sed 's/^/      /' "$work/check.out"
hwm=$(awk '/VmHWM/{print $2}' "/proc/$pid/status" 2>/dev/null || echo 0)
rss=$(awk '/VmRSS/{print $2}' "/proc/$pid/status" 2>/dev/null || echo 0)
echo "      memory: peak RSS $((hwm / 1024)) MiB, now $((rss / 1024)) MiB; $(quiet "$pm" stats --no-stream --format 'cgroup {{.MemUsage}}' "$name" 2>/dev/null || true)"
check "peak RSS under load below 128 MiB (the Deployment's memory request)" test "$hwm" -lt $((128 * 1024))

# --- graceful stop ----------------------------------------------------------------------------

if [[ $have_ws == 1 ]]; then
  python3 "$work/ws.py" "$port" hold >"$work/hold.out" 2>&1 &
  ws_pid=$!
  for _ in $(seq 100); do grep -q ready "$work/hold.out" && break; sleep 0.05; done
fi
t0=$(ms)
quiet "$pm" stop -t 10 "$name" >/dev/null
stop_ms=$(( $(ms) - t0 ))
code=$("$pm" inspect --format '{{.State.ExitCode}}' "$name")
echo "      podman stop -t 10: ${stop_ms} ms, exit code $code"
check "podman stop: exit code 0" test "$code" = 0
check "podman stop: done in under 2 s (${stop_ms} ms)" test "$stop_ms" -lt 2000
check "podman stop: graceful shutdown in the log" bash -c "'$pm' logs '$name' 2>&1 | grep -qi 'shutdown'"
if [[ $have_ws == 1 ]]; then
  wait "$ws_pid" || true
  ws_pid=
  # The server must send the close frame before it exits: a graceful shutdown that does not
  # wait for its WebSocket tasks races them and the client sees a bare TCP close instead.
  check "podman stop: the open WebSocket is closed with 1001 (client: $(tr '\n' ' ' <"$work/hold.out"))" grep -q 'close 1001' "$work/hold.out"
fi
check "every log line is JSON (LASERKIN_LOG_FORMAT=json)" bash -c \
  "'$pm' logs '$name' 2>&1 | grep -v systemd | python3 -c 'import json,sys; n=sum(1 for l in sys.stdin if l.strip() and json.loads(l)); assert n, \"no log\"; print(n, \"lines\")'"
[[ $failed == 0 ]] || logs

summary
[[ $failed == 0 ]]
