#!/usr/bin/env bash
# A bounded run of a cargo-fuzz target: fuzz/fuzz_targets/solve_request.rs (arbitrary bytes
# through parse_json → to_spec → solve_to_json and the /fk, /ik functions) or
# fuzz/fuzz_targets/drawing.rs (DXF/SVG import → job → path) (docs/reliability.md).
#
#   bash scripts/fuzz.sh                 60 s (FUZZ_SECONDS) of solve_request, seeds from fuzz/seeds/
#   FUZZ_TARGET=drawing bash scripts/fuzz.sh
#   FUZZ_SECONDS=600 bash scripts/fuzz.sh
#   FUZZ_TARGET_DIR=/var/tmp/x bash scripts/fuzz.sh   keep the instrumented build between runs
#
# Stable Rust: cargo-fuzz needs nightly only for its sanitizers (-Zsanitizer); with
# `--sanitizer none` the libFuzzer coverage instrumentation uses stable -C flags only. The
# service's one `unsafe` call (RawValue::from_string_unchecked on serde_json's own output,
# docs/reliability.md) is checked again in debug builds, so AddressSanitizer would add little. Exits non-zero on a
# crash, leaving the input in fuzz/artifacts/<target>/ (reproduce with
# `cd fuzz && cargo fuzz run -s none <target> <file>`).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-60}
target=${FUZZ_TARGET:-solve_request}
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
target_args=()
[[ -n ${FUZZ_TARGET_DIR:-} ]] && target_args=(--target-dir "$FUZZ_TARGET_DIR")
corpus=$(mktemp -d "${TMPDIR:-/tmp}/laserkin-fuzz.XXXXXX")
trap 'rm -rf "$corpus"' EXIT
cd fuzz
# The drawing target builds without debug assertions (-O): cavalier_contours 0.9 has a debug
# assertion that fires on valid input (see Cargo.toml); cargo-fuzz turns them on for every crate.
build_args=()
[[ $target == drawing ]] && build_args=(-O)
echo "== cargo fuzz build (sanitizer none, release)"
cargo fuzz build -s none "${build_args[@]}" "${target_args[@]}" "$target"
echo "== cargo fuzz run $target for ${seconds} s"
log="$corpus/fuzz.log"
set +e
# -timeout: one input taking 5 s is a hang (the solve budget inside is 50 ms).
# -rss_limit_mb: a leak or an unbounded allocation fails the run.
cargo fuzz run -s none "${build_args[@]}" "${target_args[@]}" "$target" "$corpus" "seeds/$target" -- \
  -dict="$target.dict" -max_total_time="$seconds" -timeout=5 -max_len=4096 -rss_limit_mb=2048 \
  -print_final_stats=1 >"$log" 2>&1
rc=$?
set -e
grep -E '^#[0-9]+.*(DONE|pulse)' "$log" | tail -2 || true
runs=$(grep -oE '^Done [0-9]+ runs' "$log" | grep -oE '[0-9]+' || echo 0)
cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | grep -oE '[0-9]+' || echo 0)
if ((rc != 0)); then
  grep -E "panicked|ERROR|SUMMARY" -A4 "$log" | head -40
  echo "fuzz: FAILED (exit $rc) after ${runs} runs; inputs in fuzz/artifacts/$target/"
  exit 1
fi
echo "fuzz: ${runs} runs in ${seconds} s, coverage ${cov} edges, no crash ($target)"
