#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The tool's end-to-end speed and memory on a one-hour, 1 kHz, 3-axis recording
# (issue 6): calibrate under 5 s with at most ~100 bytes per sample, apply
# streaming at 2 million rows per second or more in constant memory; and on
# 40 poses in 52 000 rows at 100 Hz with no swing to fit (issue 19): calibrate
# in at most 0.35 s of CPU (imu_tk's time on a recording of that size, -O2).
#
#   tools/bench/cli_speed.sh [BUILD_DIR]     (default build/release)
#
# Prints the figures and one PASS/FAIL line per target; exits 1 on a FAIL.
# Needs /usr/bin/time (Debian package "time") for the peak memory.
set -euo pipefail

build=${1:-build/release}
tool="$build/bin/accelcal"
[ -x "$tool" ] || { echo "no $tool: build first (cmake --workflow --preset release)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "/usr/bin/time missing: apt-get install time" >&2; exit 2; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0

# measure NAME CMD...: wall seconds, CPU seconds (user + system) and peak
# resident KB into $secs / $cpu / $kb. On a busy machine trust the CPU time.
measure() {
  local name=$1
  shift
  /usr/bin/time -f "%e %U %S %M" -o "$work/$name.time" "$@"
  local user sys
  read -r secs user sys kb <"$work/$name.time"
  cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
}
verdict() {  # verdict OK? TEXT
  if [ "$1" = 1 ]; then echo "PASS  $2"; else echo "FAIL  $2"; fail=1; fi
}

# 40 hand-held poses of 11.5 s, no settling swing: nothing to fit, only to find.
"$tool" simulate --preset mems-3axis --poses 40 --hold 11.5 --swing 0 --no-pose-column --seed 5 \
  --out "$work/still.csv" 2>"$work/sim.log"
rows=$(grep -vc '^#' "$work/still.csv")
rows=$((rows - 1))
measure still "$tool" calibrate --input "$work/still.csv" --out "$work/still.json" \
  >"$work/still.txt" 2>"$work/still.err"
poses=$(sed -n 's/.*gravity-norm, \([0-9]*\) poses.*/\1/p' "$work/still.txt")
echo "calibrate, $rows rows, $poses poses, no swing: $secs s wall, $cpu s CPU =" \
  "$(awk -v c="$cpu" -v n="$rows" 'BEGIN { printf "%.0f", n / c }') rows/s," \
  "$(awk -v c="$cpu" -v n="$poses" 'BEGIN { printf "%.0f", n / c }') poses/s"
verdict "$(awk -v c="$cpu" 'BEGIN { print (c <= 0.35) ? 1 : 0 }')" \
  "calibrate 52 000 rows, 40 poses without a swing in <= 0.35 s CPU ($cpu s)"

# 267 hand-held poses of 12 s plus ~1.5 s carrying each: one hour (3.6 M rows) at 1 kHz.
echo "simulating one hour at 1 kHz ..."
"$tool" simulate --preset mems-3axis --rate 1000 --poses 267 --hold 12 --seed 1 \
  --out "$work/hour.csv" 2>"$work/sim.log"
rows=$(grep -vc '^#' "$work/hour.csv")
rows=$((rows - 1))
bytes=$(stat -c %s "$work/hour.csv")
echo "recording: $rows rows, $((bytes / 1000000)) MB"

measure calibrate "$tool" calibrate --input "$work/hour.csv" --out "$work/cal.json" \
  >"$work/cal.txt" 2>"$work/cal.err"
per_sample=$(awk -v kb="$kb" -v n="$rows" 'BEGIN { printf "%.1f", kb * 1024 / n }')
echo "calibrate: $secs s wall, $cpu s CPU, peak $((kb / 1024)) MB = $per_sample bytes per sample" \
  "($(sed -n 1p "$work/cal.txt"))"
verdict "$(awk -v s="$secs" 'BEGIN { print (s < 5.0) ? 1 : 0 }')" "calibrate 1 h at 1 kHz < 5 s ($secs s)"
verdict "$(awk -v b="$per_sample" 'BEGIN { print (b <= 100) ? 1 : 0 }')" \
  "calibrate memory <= 100 bytes/sample ($per_sample)"

measure apply "$tool" apply --cal "$work/cal.json" --input "$work/hour.csv" --out - >/dev/null
rate=$(awk -v s="$secs" -v n="$rows" 'BEGIN { printf "%.2f", n / s / 1e6 }')
apply_kb=$kb
echo "apply: $secs s wall, $cpu s CPU = $rate M rows/s, peak $((kb / 1024)) MB"
verdict "$(awk -v r="$rate" 'BEGIN { print (r >= 2.0) ? 1 : 0 }')" "apply >= 2 M rows/s ($rate)"

# Constant memory: a tenth of the recording peaks at about the same RSS.
head -n $((rows / 10)) "$work/hour.csv" >"$work/tenth.csv"
measure apply_tenth "$tool" apply --cal "$work/cal.json" --input "$work/tenth.csv" --out - >/dev/null
echo "apply on a tenth of it: peak $((kb / 1024)) MB"
verdict "$(awk -v a="$apply_kb" -v b="$kb" 'BEGIN { print (a < 1.5 * b + 4096) ? 1 : 0 }')" \
  "apply memory does not grow with the recording ($((apply_kb / 1024)) MB vs $((kb / 1024)) MB)"
exit $fail
