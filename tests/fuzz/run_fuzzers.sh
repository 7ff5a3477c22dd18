#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the libFuzzer harnesses (preset fuzz) and runs each for a while.
#
#   tests/fuzz/run_fuzzers.sh BUILD_DIR SECONDS [TARGET...]
#
# Configures preset fuzz into BUILD_DIR (clang, ASan + UBSan), builds the
# harnesses, then runs each fuzzer for SECONDS on a copy of its seed corpus
# (tests/fuzz/corpus/<target>/ is never written), ACCELCAL_FUZZ_PARALLEL at
# a time (default 2, one per core). Everything a run leaves is under
# BUILD_DIR/fuzz-run/<target>/: log, corpus (seeds plus what it found) and
# artifacts (crash-*, timeout-*, leak-*, oom-*). Prints each target's runs,
# exec/s and coverage; exits non-zero if any fuzzer found a crash, a hang,
# a leak or ran out of memory. A finding is a new seed: minimise it
# (fuzz_<target> -minimize_crash=1 -runs=10000 FILE), copy it into
# tests/fuzz/corpus/<target>/ and fix the code; fuzz_replay.* then keeps it.
#
# Environment: ACCELCAL_FUZZ_PARALLEL (fuzzers at once), ACCELCAL_FUZZ_JOBS
# (build jobs, default 2), ACCELCAL_FUZZ_ARGS (more libFuzzer flags, after the
# defaults -max_len=8192 -timeout=10 -rss_limit_mb=2048, so they win).
set -euo pipefail

if [[ $# -lt 2 ]]; then
  echo "usage: $0 BUILD_DIR SECONDS [TARGET...]" >&2
  exit 2
fi
build=$1
seconds=$2
shift 2
if ! [[ $seconds =~ ^[0-9]+$ ]] || [[ $seconds -lt 1 ]]; then
  echo "$0: SECONDS must be a positive integer, not '$seconds'" >&2
  exit 2
fi
source_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
all_targets=(fuzz_csv_reader fuzz_calibration_json fuzz_blob fuzz_device_spec fuzz_segmentation)
if [[ $# -gt 0 ]]; then
  targets=("$@")
else
  targets=("${all_targets[@]}")
fi
parallel=${ACCELCAL_FUZZ_PARALLEL:-2}
jobs=${ACCELCAL_FUZZ_JOBS:-2}
read -r -a extra_args <<<"${ACCELCAL_FUZZ_ARGS:-}"

cd "$source_dir"
cmake --preset fuzz -B "$build" >/dev/null
cmake --build "$build" -j "$jobs" --target "${targets[@]}"
build=$(cd "$build" && pwd)
run_root=$build/fuzz-run

run_one() {
  local target=$1 dir=$run_root/$1
  rm -rf "$dir"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  cp -R "$source_dir/tests/fuzz/corpus/$target/." "$dir/corpus/"
  local rc=0
  "$build/tests/fuzz/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=8192 -print_final_stats=1 -artifact_prefix="$dir/artifacts/" "${extra_args[@]}" \
    "$dir/corpus" >"$dir/log" 2>&1 || rc=$?
  echo "$rc" >"$dir/rc"
}

echo "fuzzing ${targets[*]} for ${seconds} s each, ${parallel} at a time (logs: $run_root)"
running=0
for target in "${targets[@]}"; do
  if [[ $running -ge $parallel ]]; then
    wait -n || true
    running=$((running - 1))
  fi
  run_one "$target" &
  running=$((running + 1))
done
wait || true

failed=0
printf '\n%-24s %12s %10s %8s %8s %8s  %s\n' target runs exec/s cov ft corpus result
for target in "${targets[@]}"; do
  dir=$run_root/$target
  log=$dir/log
  rc=$(cat "$dir/rc" 2>/dev/null || echo missing)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  # The last status line ("#N DONE cov: C ft: F corp: K/..." or a pulse).
  status=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$status")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$status")
  corp=$(sed -n 's/.* corp: \([0-9]*\).*/\1/p' <<<"$status")
  findings=$(find "$dir/artifacts" -type f | wc -l)
  result=ok
  if [[ $rc != 0 || $findings -gt 0 ]]; then
    result="FAILED (exit $rc; $(find "$dir/artifacts" -type f -printf '%f ' | head -c 300))"
    failed=1
  fi
  printf '%-24s %12s %10s %8s %8s %8s  %s\n' "$target" "${runs:--}" "${speed:--}" "${cov:--}" \
    "${ft:--}" "${corp:--}" "$result"
done
if [[ $failed -ne 0 ]]; then
  echo "fuzzing found problems: see the logs and artifacts under $run_root" >&2
  exit 1
fi
