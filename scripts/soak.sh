#!/usr/bin/env bash
# WebSocket soak, overload and time-budget runs against release servers on loopback
# (examples/soak.rs does the talking; docs/reliability.md has the figures).
#
#   bash scripts/soak.sh                       4 waves x 100 streams, then overload and budget
#   SOAK_WAVES=1 SOAK_CLIENTS=60 bash scripts/soak.sh        the short run (CI)
#
# Three servers, one after the other, each on a free port of 127.0.0.1 and stopped after its
# run: the defaults (64 solve slots) for the soak; --max-concurrent-solves 4 --cache-entries 0
# for the overload (the cache would answer a repeated request without a slot); and
# --solve-timeout-ms 20 --cache-entries 0 for the time budget (the slow request takes
# about 200 ms in a release build). Exits non-zero if any run fails.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
waves=${SOAK_WAVES:-4}
clients=${SOAK_CLIENTS:-100}
trap stop_server EXIT
build_server
cargo build --quiet --example soak
soak=target/debug/examples/soak
status=0

echo "== soak: $waves waves x $clients WebSocket streams"
start_server
"$soak" soak --addr "127.0.0.1:$SERVER_PORT" --pid "$SERVER_PID" --waves "$waves" --clients "$clients" || status=1
stop_server

echo "== overload: 4 solve slots"
start_server --max-concurrent-solves 4 --cache-entries 0
"$soak" overload --addr "127.0.0.1:$SERVER_PORT" --pid "$SERVER_PID" --limit 4 || status=1
stop_server

echo "== time budget: 20 ms"
start_server --solve-timeout-ms 20 --cache-entries 0
"$soak" budget --addr "127.0.0.1:$SERVER_PORT" --pid "$SERVER_PID" --budget-ms 20 || status=1
stop_server

if ((status)); then
  echo "soak: FAILED"
  exit 1
fi
echo "soak: passed (soak ${waves}x${clients}, overload, time budget)"
