#!/usr/bin/env bash
# Load test on loopback with wrk: POST /solve {} (with and without the response cache), /fk and
# /ik at several concurrency levels against the release server, reporting requests/s, p50,
# p90, p99 and errors as a Markdown table (docs/reliability.md). Bounded: every run lasts
# LOAD_SECONDS (default 5) and targets 127.0.0.1 only.
#
#   bash scripts/load.sh                          1, 4, 16, 64 connections, 5 s each
#   LOAD_SECONDS=1 LOAD_CONCURRENCY="1 16" bash scripts/load.sh     a short run (CI)
#
# wrk (Debian's package) and the server share this machine's cores, so the figures are what
# one machine does serving and loading itself. Exits non-zero if any request failed.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
seconds=${LOAD_SECONDS:-5}
levels=${LOAD_CONCURRENCY:-1 4 16 64}
command -v wrk >/dev/null || { apt-get update -qq && apt-get install -y -qq wrk >/dev/null; }
trap stop_server EXIT
build_server

fk='{"q": [0.1, 0.5, 1.2, 0, -0.7, 0.3]}'
ik='{"pose": [[1,0,0,100],[0,-1,0,50],[0,0,-1,-50],[0,0,0,1]]}'
# name|server options|path|body
runs=(
  "/solve {} (cache hit)||/solve|{}"
  "/solve {} (no cache)|--cache-entries 0|/solve|{}"
  "/fk||/fk|$fk"
  "/ik||/ik|$ik"
)
failed=0
echo "| endpoint | connections | requests/s | p50 ms | p90 ms | p99 ms | max ms | errors |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|"
current_opts=unset
for run in "${runs[@]}"; do
  IFS='|' read -r name opts path body <<<"$run"
  if [[ $opts != "$current_opts" ]]; then
    stop_server
    # shellcheck disable=SC2086
    start_server $opts
    current_opts=$opts
  fi
  for c in $levels; do
    threads=$((c < 2 ? c : 2))
    # A warm-up second, unmeasured (connections, the cache, the allocator).
    BODY=$body wrk -t"$threads" -c"$c" -d1s -s scripts/post.lua "${SERVER_URL}${path}" >/dev/null
    out=$(BODY=$body wrk -t"$threads" -c"$c" -d"${seconds}s" --timeout 10s -s scripts/post.lua "${SERVER_URL}${path}")
    line=$(grep '^RESULT' <<<"$out")
    get() { sed -E "s/.* $1=([^ ]+).*/\1/" <<<"$line"; }
    errors=$(($(get non2xx) + $(get socket_errors)))
    ((errors == 0)) || failed=1
    printf "| %s | %d | %.0f | %.2f | %.2f | %.2f | %.2f | %d |\n" "$name" "$c" "$(get rps)" "$(get p50_ms)" \
      "$(get p90_ms)" "$(get p99_ms)" "$(get max_ms)" "$errors"
  done
done
stop_server
if ((failed)); then
  echo "load: FAILED (some requests failed)"
  exit 1
fi
echo "load: passed (${seconds} s per run, concurrency ${levels// /, }, no errors)"
