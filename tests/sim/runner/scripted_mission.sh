#!/usr/bin/env bash
# parallax-sim and the scripted driver as two processes joined by the user-space CAN bus,
# the camera channel and the lockstep clock:
#   1. paper6x6 is driven to the goal;
#   2. the same world twice gives identical bytes of CAN log and images (image hash);
#   3. another random world gives a different log.
set -euo pipefail
sim=$1
drive=$2
out=$3
mkdir -p "$out"
# A per-run WHEEL_CMD key (firmware/can/SECOC.md) for both processes, owner-only.
export PARALLAX_CAN_KEY="$out/can.key"
rm -f "$PARALLAX_CAN_KEY"
(umask 077 && head -c 16 /dev/urandom > "$PARALLAX_CAN_KEY")

mission() {  # world tag duration bus  (runs are sequential: a and b share one bus name so
             # that the interface column of their logs is the same too)
  local world=$1 tag=$2 dur=$3 name=${4:-t$$-$2}
  "$sim" --world "$world" --clock lockstep --channel "$name" --can "udp:$name" --quiet \
    --log "$out/$tag.log" --report "$out/$tag.json" --duration-s "$dur" &
  local pid=$!
  "$drive" --world "$world" --can "udp:$name" --clock "lockstep:$name" --quiet > "$out/$tag.drive.txt"
  local rc=0
  wait "$pid" || rc=$?
  echo "$tag: $(grep -o '"outcome": "[a-z_]*"' "$out/$tag.json"), sim exit $rc, $(wc -l < "$out/$tag.log") frames"
  # parallax-sim exits 0 at the goal and 3 when the run ended without it (sim_main.cpp);
  # anything else (a crash, a signal, a refused option) fails, and the goal run must be 0.
  [ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || { echo "FAIL: $tag: parallax-sim exited $rc"; exit 1; }
  [ "$tag" != goal ] || [ "$rc" -eq 0 ] || { echo "FAIL: goal run: parallax-sim exited $rc"; exit 1; }
}

hash_of() { grep -o '"image_hash": "[0-9a-f]*"' "$1"; }

mission paper6x6 goal 60
grep -q '"outcome": "goal"' "$out/goal.json" || { echo "FAIL: paper6x6 not reached"; cat "$out/goal.json"; exit 1; }

mission random:7 a 8 "t$$-det"
mission random:7 b 8 "t$$-det"
cmp "$out/a.log" "$out/b.log" || { echo "FAIL: same world, different CAN logs"; exit 1; }
[ "$(hash_of "$out/a.json")" = "$(hash_of "$out/b.json")" ] || { echo "FAIL: same world, different images"; exit 1; }
mission random:8 c 8 "t$$-det"
if cmp -s "$out/a.log" "$out/c.log"; then echo "FAIL: different worlds gave the same log"; exit 1; fi
[ "$(hash_of "$out/a.json")" != "$(hash_of "$out/c.json")" ] || { echo "FAIL: different worlds, same images"; exit 1; }
echo "identical CAN log ($(wc -l < "$out/a.log") frames) and $(hash_of "$out/a.json") across two runs of random:7"
