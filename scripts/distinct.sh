#!/usr/bin/env bash
# Distinct default-sized requests against the release server (wrk -t2 -c16 with
# scripts/distinct.lua: the default rectangle shifted per request, 300 points, four methods, full
# response, so the cache never answers), and where the CPU goes: the server's user and system
# time, wrk's, per request, and the ceiling they give on this machine's cores (requests/s if
# nothing else ran). Loopback only, bounded: DISTINCT_SECONDS (default 20) after a 2 s warm-up.
#
#   bash scripts/distinct.sh                       build, then 20 s
#   LASERKIN_NO_BUILD=1 DISTINCT_SECONDS=10 bash scripts/distinct.sh
#
# Prints the load average before and after: other work on the machine lowers requests/s, not the
# CPU per request much. Exits non-zero if any request failed.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
seconds=${DISTINCT_SECONDS:-20}
command -v wrk >/dev/null || { apt-get update -qq && apt-get install -y -qq wrk >/dev/null; }
trap stop_server EXIT
build_server
start_server
hz=$(getconf CLK_TCK)
cores=$(nproc)
echo "before: $(uptime)"
wrk -t2 -c16 -d2s -s scripts/distinct.lua "${SERVER_URL}/solve" >/dev/null
# utime and stime of a process, clock ticks (fields 14 and 15 of /proc/PID/stat).
cpu() { awk '{print $14, $15}' "/proc/$1/stat"; }
read -r su0 ss0 < <(cpu "$SERVER_PID")
out=$(mktemp "${TMPDIR:-/tmp}/laserkin-distinct.XXXXXX")
wrk -t2 -c16 -d"${seconds}s" --timeout 10s -s scripts/distinct.lua "${SERVER_URL}/solve" >"$out" &
wrk_pid=$!
# wrk's own CPU, read just before it exits (its threads end with the run).
wu=0 ws=0
while kill -0 "$wrk_pid" 2>/dev/null; do
  if read -r a b < <(cpu "$wrk_pid" 2>/dev/null); then wu=$a ws=$b; fi
  sleep 0.2
done
wait "$wrk_pid"
read -r su1 ss1 < <(cpu "$SERVER_PID")
echo "after:  $(uptime)"
line=$(grep '^RESULT' "$out")
rm -f "$out"
get() { sed -E "s/.* $1=([^ ]+).*/\1/" <<<"$line"; }
n=$(get requests)
errors=$(($(get non2xx) + $(get socket_errors)))
printf "distinct requests: %.0f requests/s, p50 %.2f ms, p99 %.2f ms, max %.2f ms, %d errors (%d requests, %s s)\n" \
  "$(get rps)" "$(get p50_ms)" "$(get p99_ms)" "$(get max_ms)" "$errors" "$n" "$seconds"
python3 - "$hz" "$cores" "$n" "$((su1 - su0))" "$((ss1 - ss0))" "$wu" "$ws" <<'EOF'
import sys
hz, cores, n, su, ss, wu, ws = (int(a) for a in sys.argv[1:])
ms = lambda ticks: 1e3 * ticks / hz / max(n, 1)
total = ms(su + ss + wu + ws)
print(f"CPU per request: server {ms(su):.3f} ms user + {ms(ss):.3f} ms system, "
      f"wrk {ms(wu):.3f} ms user + {ms(ws):.3f} ms system: {total:.3f} ms, "
      f"so at most {cores * 1e3 / total:.0f} requests/s on {cores} otherwise idle cores")
EOF
stop_server
((errors == 0)) || { echo "distinct: FAILED (some requests failed)"; exit 1; }
