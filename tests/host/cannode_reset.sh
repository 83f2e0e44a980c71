#!/usr/bin/env bash
# The operator node (parallax-cannode reset) on a private user-space bus, with a
# `controller` node standing in for the firmware (WHEEL_CMD in trip 1, a SECOC_SYNC every
# 128 values): each reset learns the trip from a sync, two invocations send two OP_RESETs
# that both authenticate (the freshness file carries the counter from the first run to the
# second), and one sent after the file was lost is a replay. The frames are checked the way
# the firmware checks them, by parallax-candecode's OP_RESET receiver (bound to the trip of
# the syncs it decoded), on the log of a node that heard them. A reset with no firmware on
# the bus (no sync) is not sent.
set -euo pipefail
node=$1
decode=$2
out=$3
rm -rf "$out"
mkdir -p "$out"
bus="udp:reset-$$"
export PARALLAX_CAN_KEY="$out/can.key"
(umask 077 && head -c 16 /dev/urandom > "$PARALLAX_CAN_KEY")
if "$node" reset --can "$bus" --freshness-file "$out/op.fv" --sync-timeout-s 0.5; then
  echo "a reset was sent with no firmware's sync on the bus"; exit 1
fi
[ ! -e "$out/op.fv" ] || { echo "the counter was advanced for a reset not sent"; exit 1; }
"$node" wheels --can "$bus" --duration-s 7 --log "$out/heard.log" --quiet > "$out/wheels.txt" &
wheels=$!
"$node" controller --can "$bus" --duration-s 6.5 --quiet > "$out/controller.txt" &
controller=$!
sleep 0.3
"$node" reset --can "$bus" --freshness-file "$out/op.fv"
"$node" reset --can "$bus" --freshness-file "$out/op.fv"
# Trip 1's second value: 1 << 30 | 2.
[ "$(cat "$out/op.fv")" = 1073741826 ] || { echo "freshness file holds '$(cat "$out/op.fv")', not trip 1's 2nd value"; exit 1; }
[ "$(stat -c %a "$out/op.fv")" = 600 ] || { echo "freshness file mode $(stat -c %a "$out/op.fv")"; exit 1; }
rm "$out/op.fv"  # the counter lost: the next reset starts at the trip's first again
"$node" reset --can "$bus" --freshness-file "$out/op.fv"
wait "$controller" || { echo "the controller node failed"; exit 1; }
wait "$wheels"
"$decode" "$out/heard.log" --can-key "$PARALLAX_CAN_KEY" --every 1 | tee "$out/decoded.txt"
grep -q "OP_RESET 3 (1 rejected)" "$out/decoded.txt" || { echo "expected 3 OP_RESET heard, 1 refused"; exit 1; }
grep -c "OP_RESET.*\[secoc ok\]" "$out/decoded.txt" | grep -qx 2 || { echo "expected 2 authentic OP_RESET"; exit 1; }
grep -q "OP_RESET.*\[secoc replayed\]" "$out/decoded.txt" || { echo "the third OP_RESET was not a replay"; exit 1; }
echo "operator node: 2 resets authentic across two runs, the one without its counter refused as a replay"
