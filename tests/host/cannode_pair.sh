#!/usr/bin/env bash
# Two parallax-cannode processes on a private user-space bus: the controller must get
# E2E-valid feedback from both wheels, see them turn, and leave a candump log that
# can-utils' log2asc converts.
set -euo pipefail
node=$1
out=$2
mkdir -p "$out"
bus="udp:pair-$$"
"$node" wheels --can "$bus" --duration-s 3 --quiet > "$out/wheels.txt" &
wheels=$!
sleep 0.2
"$node" controller --can "$bus" --duration-s 2 --log "$out/pair.log" --quiet | tee "$out/controller.txt"
wait "$wheels"
cat "$out/wheels.txt"
lines=$(wc -l < "$out/pair.log")
[ "$lines" -gt 300 ] || { echo "log too short: $lines lines"; exit 1; }
if command -v log2asc > /dev/null; then
  log2asc -I "$out/pair.log" -O "$out/pair.asc" "pair-$$"
  grep -q " 100 " "$out/pair.asc" || grep -qi "100 *Rx\|100 *Tx\|  100" "$out/pair.asc" || {
    echo "log2asc output has no WHEEL_CMD"; head "$out/pair.asc"; exit 1; }
  echo "log2asc read $(grep -c 'd 8' "$out/pair.asc") frames"
fi
