#!/bin/sh
# SPDX-License-Identifier: MIT
# The firmware examples' checks, run by CTest in the cortex-m4 build:
#
#   run_checks.sh symbols|sizes|inclinometer|timing|bad_blob|calibration <build dir> <data dir>
#
#   symbols       no image references the heap (malloc, free, _sbrk, ...) or
#                 the exception machinery (__cxa_throw, unwinder, terminate)
#   sizes         prints flash (text + data) and RAM (data + bss) of every
#                 image (arm-none-eabi-size) and fails above the budgets below
#   inclinometer  runs fw_inclinometer under qemu-system-arm -M mps2-an386 with
#                 semihosting; its angles must match the host's (data/
#                 inclinometer.expected, "cal" lines) within ANGLE_TOL degrees
#   timing        fw_inclinometer_timing prints the instructions per sample of
#                 the correction and of the angles (and the same angles)
#   bad_blob      fw_inclinometer_bad_blob must say the blob is invalid and
#                 print the raw angles ("raw" lines)
#   calibration   fw_calibration's gravity-norm and six-position parameters
#                 must match the host's (data/calibration.expected: Ceres and
#                 the closed form in double) within PARAM_TOL
set -eu

# --- Budgets (bytes). "Beyond the board" = the image minus the baseline image
# built from the same board code (startup, semihosting console, replay bus and
# its sample table).
INCL_FLASH_BUDGET=8192   # inclinometer beyond the board: flash
INCL_RAM_BUDGET=1024     # inclinometer beyond the board: static RAM
CAL_FLASH_BUDGET=24576   # calibration beyond the board: flash
CAL_RAM_BUDGET=2048      # calibration beyond the board: static RAM
ANGLE_TOL=0.002          # degrees
PARAM_TOL=0.0001         # g units (C dimensionless, b in g)

mode=$1
bin=$2
data=$3
NM=${NM:-arm-none-eabi-nm}
SIZE=${SIZE:-arm-none-eabi-size}
QEMU=${QEMU:-qemu-system-arm}
IMAGES="fw_inclinometer fw_inclinometer_timing fw_inclinometer_bad_blob fw_calibration fw_least_squares fw_baseline_inclinometer fw_baseline_calibration"

run_qemu() {
  # -icount shift=0: virtual time advances 1 ns per instruction, so the
  # timer the examples read counts instructions (see docs/firmware.md).
  # Semihosting output comes out on QEMU's stderr.
  timeout 300 "$QEMU" -M mps2-an386 -cpu cortex-m4 -display none -monitor none -serial none \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$bin/$1.elf" 2>&1
}

# compare <output> <expected> <keys regex> <tolerance>: every expected line
# whose first field matches must appear in the output with the same first
# fields (key, and the index for angle lines) and numbers within tolerance.
compare() {
  awk -v keys="$3" -v tol="$4" '
    function abs(x) { return x < 0 ? -x : x }
    function id(   k) { k = $1; if ($1 == "cal" || $1 == "raw") k = k " " $2; return k }
    FNR == NR { if ($1 ~ "^(" keys ")$") { want[id()] = $0; order[++n] = id() } next }
    { if ($1 ~ "^(" keys ")$") got[id()] = $0 }
    END {
      bad = 0; worst = 0
      for (i = 1; i <= n; ++i) {
        k = order[i]
        if (!(k in got)) { print "missing: " want[k]; bad++; continue }
        nw = split(want[k], w, " "); ng = split(got[k], g, " ")
        if (nw != ng) { print "fields differ: " got[k] " vs " want[k]; bad++; continue }
        for (j = 2; j <= nw; ++j) {
          d = abs(g[j] - w[j]); if (d > worst) worst = d
          if (d > tol) { print "differs: " got[k] "  host: " want[k]; bad++; break }
        }
      }
      printf "compared %d lines (%s), largest difference %.3g (tolerance %s)\n", n, keys, worst, tol
      exit bad > 0 ? 1 : 0
    }' "$2" "$1"
}

case $mode in
symbols)
  status=0
  for img in $IMAGES; do
    if [ ! -f "$bin/$img.elf" ]; then
      echo "$img: no image (the build failed?)"
      status=1
      continue
    fi
    found=$("$NM" "$bin/$img.elf" | awk '{ print $NF }' | grep -E -x \
      'malloc|free|calloc|realloc|_malloc_r|_free_r|_calloc_r|_realloc_r|_sbrk|_sbrk_r|__cxa_throw|__cxa_rethrow|__cxa_allocate_exception|__cxa_free_exception|__cxa_begin_catch|__cxa_end_catch|__gxx_personality_v0|_Unwind_Resume|_Unwind_RaiseException|__cxa_call_unexpected|_ZSt9terminatev|_Znwj|_Znaj|_ZdlPv|_ZdaPv|_ZdlPvj' || true)
    if [ -n "$found" ]; then
      echo "$img references forbidden symbols:" $found
      status=1
    else
      echo "$img: no heap, no exception machinery"
    fi
  done
  exit $status
  ;;
sizes)
  "$SIZE" -B $(for i in $IMAGES; do echo "$bin/$i.elf"; done)
  flash() { "$SIZE" -B "$bin/$1.elf" | awk 'NR == 2 { print $1 + $2 }'; }
  ram() { "$SIZE" -B "$bin/$1.elf" | awk 'NR == 2 { print $2 + $3 }'; }
  status=0
  check() { # name value budget
    if [ "$2" -gt "$3" ]; then echo "OVER BUDGET: $1 = $2 > $3"; status=1; else echo "$1 = $2 (budget $3)"; fi
  }
  check "inclinometer flash beyond the board" $(($(flash fw_inclinometer) - $(flash fw_baseline_inclinometer))) $INCL_FLASH_BUDGET
  check "inclinometer RAM beyond the board" $(($(ram fw_inclinometer) - $(ram fw_baseline_inclinometer))) $INCL_RAM_BUDGET
  check "calibration flash beyond the board" $(($(flash fw_calibration) - $(flash fw_baseline_calibration))) $CAL_FLASH_BUDGET
  check "calibration RAM beyond the board" $(($(ram fw_calibration) - $(ram fw_baseline_calibration))) $CAL_RAM_BUDGET
  exit $status
  ;;
inclinometer | bad_blob)
  img=fw_inclinometer
  key=cal
  banner="calibration: blob ok"
  if [ "$mode" = bad_blob ]; then
    img=fw_inclinometer_bad_blob
    key=raw
    banner="calibration: blob invalid (data loss"
  fi
  out=$(mktemp)
  trap 'rm -f "$out"' EXIT
  run_qemu $img >"$out" || { cat "$out"; echo "$img exited with an error"; exit 1; }
  grep -v -E '^(cal|raw) ' "$out"
  grep -q -F "$banner" "$out" || { echo "missing: $banner"; exit 1; }
  compare "$out" "$data/inclinometer.expected" $key $ANGLE_TOL
  ;;
timing)
  out=$(mktemp)
  trap 'rm -f "$out"' EXIT
  run_qemu fw_inclinometer_timing >"$out" || { cat "$out"; echo "timing image failed"; exit 1; }
  grep -v -E '^(cal|raw) ' "$out"
  grep -q '^instructions per sample: correction [1-9]' "$out" || { echo "no instruction counts"; exit 1; }
  compare "$out" "$data/inclinometer.expected" cal $ANGLE_TOL
  ;;
calibration)
  out=$(mktemp)
  trap 'rm -f "$out"' EXIT
  run_qemu fw_calibration >"$out" || { cat "$out"; echo "fw_calibration exited with an error"; exit 1; }
  cat "$out"
  compare "$out" "$data/calibration.expected" poses 0
  compare "$out" "$data/calibration.expected" 'gn_C|gn_b|six_C|six_b' $PARAM_TOL
  ;;
*)
  echo "usage: $0 symbols|sizes|inclinometer|timing|bad_blob|calibration <build dir> <data dir>" >&2
  exit 2
  ;;
esac
