#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The guide in a real terminal (tmux), read back as a person sees it: the
# live reading ("now x ... g, N deg off") is erased before every message, so
# no line of the screen keeps the tail of another.
#   guide_in_a_terminal.sh TOOL_COMMAND WORK_DIR
set -euo pipefail
tool=$1
work=$2
if ! command -v tmux >/dev/null; then
  [[ "${CI:-}" == true ]] && { echo "tmux is missing (tools/install-deps.sh --dev)" >&2; exit 1; }
  echo "tmux is missing: skipped"
  exit 77
fi
rm -rf "$work"
mkdir -p "$work"
sock="$work/tmux.sock"
trap 'tmux -S "$sock" kill-server 2>/dev/null || true' EXIT
tmux -S "$sock" new-session -d -x 120 -y 40 \
  "cd '$work' && $tool guide --device sim --seed 3 --out cal.json --yes; echo \$? > exit_code; sleep 600"
for _ in $(seq 600); do
  [[ -f "$work/exit_code" ]] && break
  sleep 0.2
done
tmux -S "$sock" capture-pane -p -J -S - > "$work/screen.txt"
fail() { echo "$*" >&2; cat "$work/screen.txt" >&2; exit 1; }
[[ "$(cat "$work/exit_code" 2>/dev/null)" == 0 ]] || fail "guide did not finish with exit 0"
poses=$(grep -c '^  measured (pose [0-9]*, ' "$work/screen.txt" || true)
((poses >= 12)) || fail "expected at least 12 'measured' lines on the screen, saw $poses"
grep -q 'deg off' "$work/screen.txt" && fail "a live reading was left on the screen"
grep -q '^accelcal guide: target reached' "$work/screen.txt" || fail "no final summary"
echo "guide in tmux: $poses poses measured, no live reading left on the screen"
