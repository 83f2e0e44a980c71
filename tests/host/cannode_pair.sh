#!/usr/bin/env bash
# Two parallax-cannode processes on a private user-space bus: the controller must get
# E2E-valid feedback from both wheels, see them turn, and leave a candump log that
# can-utils' log2asc converts.
set -euo pipefail
node=$1
out=$2
mkdir -p "$out"
bus="udp:pair-$$"
# A per-run WHEEL_CMD key (firmware/can/SECOC.md), owner-only as the nodes demand.
export PARALLAX_CAN_KEY="$out/can.key"
rm -f "$PARALLAX_CAN_KEY"
(umask 077 && head -c 16 /dev/urandom > "$PARALLAX_CAN_KEY")
"$node" wheels --can "$bus" --duration-s 3 --quiet > "$out/wheels.txt" &
wheels=$!
sleep 0.2
"$node" controller --can "$bus" --duration-s 2 --log "$out/pair.log" --quiet | tee "$out/controller.txt"
wait "$wheels"
cat "$out/wheels.txt"
accepted=$(sed -n 's/.*accepted \([0-9]*\) commands.*/\1/p' "$out/wheels.txt")
[ "${accepted:-0}" -gt 100 ] || { echo "the wheels accepted ${accepted:-no} authenticated commands"; exit 1; }
grep -q "forged 0, replayed 0" "$out/wheels.txt" || { echo "commands were refused"; exit 1; }
lines=$(wc -l < "$out/pair.log")
[ "$lines" -gt 300 ] || { echo "log too short: $lines lines"; exit 1; }
if command -v log2asc > /dev/null; then
  log2asc -I "$out/pair.log" -O "$out/pair.asc" "pair-$$"
  grep -q " 100 " "$out/pair.asc" || grep -qi "100 *Rx\|100 *Tx\|  100" "$out/pair.asc" || {
    echo "log2asc output has no WHEEL_CMD"; head "$out/pair.asc"; exit 1; }
  echo "log2asc read $(grep -c 'd 8' "$out/pair.asc") frames"
fi
