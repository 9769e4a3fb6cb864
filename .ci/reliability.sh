#!/usr/bin/env bash
# CI: reliability under bad input, load and faults (docs/reliability.md). On a fresh machine,
# as root, without questions; installs what it needs and skips what is already there:
#   wrk, jq, python3-venv (Debian), schemathesis (PyPI, pinned, in a venv), cargo-deny and
#   cargo-fuzz (crates.io, --locked).
# Then, each step run even if an earlier one failed:
#   1. cargo deny check licenses bans sources; cargo deny check advisories for the main and the
#      fuzz crate against the offline RustSec snapshot beside the checkout
#      (../shared/rustsec, its date printed), and a probe crate with a known-vulnerable
#      dependency that the check must catch
#   2. the cargo-fuzz target, bounded (FUZZ_SECONDS, default 60)
#   3. schemathesis against the live server (30 examples per operation, fixed seed)
#   4. a short wrk load run (1 s per level, 1 and 16 connections)
#   5. a short WebSocket soak (1 wave of 60 streams), the overload and the time-budget runs
#   6. the README's examples against the live server (scripts/readme.py: every answer 2xx,
#      every output the README shows printed)
# and prints one summary line. The servers listen on free ports of 127.0.0.1 only.
#
# Builds and tools are kept in LASERKIN_CI_CACHE (default /var/tmp/laserkin-ci): the
# instrumented fuzz build and the schemathesis venv, so a second run on the same machine
# skips them. The HTTP runs use the debug binary `cargo test` has just built (this is a smoke
# run; the figures in docs/reliability.md come from the release build, `bash scripts/load.sh`
# and `bash scripts/soak.sh`); RELIABILITY_RELEASE=1 builds and uses the release binary.
set -uo pipefail
cd "$(dirname "$0")/.."
export DEBIAN_FRONTEND=noninteractive PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_INPUT=1 CARGO_TERM_COLOR=never
cache=${LASERKIN_CI_CACHE:-/var/tmp/laserkin-ci}
mkdir -p "$cache"
started=$(date +%s)
step() { echo "== $* ($(date -u +%H:%M:%S), +$(($(date +%s) - started)) s)"; }

# --- tools --------------------------------------------------------------------------------
step "tools"
need=()
command -v wrk >/dev/null || need+=(wrk)
command -v curl >/dev/null || need+=(curl)
command -v jq >/dev/null || need+=(jq)
python3 -c 'import ensurepip, venv' 2>/dev/null || need+=(python3-venv)
if ((${#need[@]})); then
  echo "apt-get install ${need[*]}"
  apt-get update -qq && apt-get install -y -qq "${need[@]}" >/dev/null || { echo "apt-get failed"; exit 1; }
fi
for tool in cargo-deny cargo-fuzz; do
  if ! command -v "$tool" >/dev/null; then
    echo "cargo install $tool --locked"
    cargo install "$tool" --locked --quiet || { echo "cargo install $tool failed"; exit 1; }
  fi
done

passed=()
failed=()
run() {
  local name=$1
  shift
  step "$name"
  if "$@"; then passed+=("$name"); else failed+=("$name"); fi
}

# --- 1. dependencies ----------------------------------------------------------------------
run "cargo-deny" cargo deny --all-features check licenses bans sources

# The RustSec database, offline: the snapshot materialised where deny.toml's db-path points.
advisories() {
  local snapshot=../shared/rustsec db=/var/tmp/laserkin-ci/advisory-db
  if [[ ! -x $snapshot/make-db ]]; then
    echo "no RustSec snapshot at $snapshot: cannot check advisories offline"
    return 1
  fi
  "$snapshot/make-db" "$db" >/dev/null || return 1
  echo "RustSec advisory database: snapshot $(cat "$snapshot/advisory-db/SNAPSHOT")"
  cargo fetch --locked --quiet --manifest-path fuzz/Cargo.toml || return 1
  cargo deny --offline check advisories || return 1
  cargo deny --offline --manifest-path fuzz/Cargo.toml check advisories || return 1
  # The check must see a known vulnerability: time 0.1.45 has RUSTSEC-2020-0071.
  local probe="$cache/advisory-probe"
  mkdir -p "$probe/src"
  printf '[package]\nname = "advisory-probe"\nversion = "0.0.0"\nedition = "2021"\npublish = false\n[dependencies]\ntime = "=0.1.45"\n[workspace]\n' >"$probe/Cargo.toml"
  : >"$probe/src/lib.rs"
  cargo fetch --quiet --manifest-path "$probe/Cargo.toml" || return 1
  # The output is kept whole before it is searched: `cargo deny … | grep -q` under pipefail
  # fails when grep stops reading early (cargo deny then dies writing to the closed pipe).
  local report
  report=$(cargo deny --offline --config deny.toml --manifest-path "$probe/Cargo.toml" check advisories 2>&1)
  if grep -q RUSTSEC-2020-0071 <<<"$report"; then
    echo "the probe crate's RUSTSEC-2020-0071 (time 0.1.45) is caught"
  else
    echo "the advisories check did not catch RUSTSEC-2020-0071 in the probe crate:"
    tail -n 20 <<<"$report"
    return 1
  fi
}
run "cargo-deny advisories" advisories

# --- 2. fuzzing ---------------------------------------------------------------------------
run "fuzz" env FUZZ_SECONDS="${FUZZ_SECONDS:-60}" FUZZ_TARGET_DIR="$cache/fuzz-target" bash scripts/fuzz.sh

# --- the server binary for 3-6 ------------------------------------------------------------
if [[ -n ${RELIABILITY_RELEASE:-} ]]; then
  step "cargo build --release --bin laserkin"
  cargo build --release --quiet --bin laserkin
  export LASERKIN_BIN=target/release/laserkin
else
  # The binary `cargo test` builds for its integration tests: `cargo build --bin laserkin` would
  # build it again with other features of the shared dependencies (no dev-dependencies), a
  # minute of CI; after `cargo test` this finds everything fresh.
  step "cargo test --no-run (the debug binary of the test build)"
  cargo test --no-run --quiet
  export LASERKIN_BIN=target/debug/laserkin
fi
export LASERKIN_NO_BUILD=1

# --- 3-6. against the live server ---------------------------------------------------------
run "schemathesis" env ST_VENV="$cache/schemathesis-venv" bash scripts/schemathesis.sh
run "load" env LOAD_SECONDS=1 LOAD_CONCURRENCY="1 16" bash scripts/load.sh
run "soak" env SOAK_WAVES=1 SOAK_CLIENTS=60 bash scripts/soak.sh
readme() (
  source scripts/lib.sh
  trap stop_server EXIT
  start_server --solve-timeout-ms 60000 && python3 scripts/readme.py --url "$SERVER_URL"
)
run "readme" readme

step "done"
echo "reliability steps passed: ${passed[*]:-none}; failed: ${failed[*]:-none} ($(($(date +%s) - started)) s)"
echo "reliability: ${#passed[@]} passed, ${#failed[@]} failed"
((${#failed[@]} == 0))
