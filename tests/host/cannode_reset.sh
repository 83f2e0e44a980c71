#!/usr/bin/env bash
# The operator node (parallax-cannode reset) on a private user-space bus: two invocations
# send two OP_RESETs that both authenticate (the freshness file carries the counter from the
# first run to the second), and one sent after the file was lost is a replay. The frames
# are checked the way the firmware checks them, by parallax-candecode's OP_RESET receiver
# (its own freshness stream), on the log of a third node that heard them.
set -euo pipefail
node=$1
decode=$2
out=$3
rm -rf "$out"
mkdir -p "$out"
bus="udp:reset-$$"
export PARALLAX_CAN_KEY="$out/can.key"
(umask 077 && head -c 16 /dev/urandom > "$PARALLAX_CAN_KEY")
"$node" wheels --can "$bus" --duration-s 2 --log "$out/heard.log" --quiet > "$out/wheels.txt" &
wheels=$!
sleep 0.3
"$node" reset --can "$bus" --freshness-file "$out/op.fv"
"$node" reset --can "$bus" --freshness-file "$out/op.fv"
[ "$(cat "$out/op.fv")" = 2 ] || { echo "freshness file holds '$(cat "$out/op.fv")', not 2"; exit 1; }
[ "$(stat -c %a "$out/op.fv")" = 600 ] || { echo "freshness file mode $(stat -c %a "$out/op.fv")"; exit 1; }
rm "$out/op.fv"  # the counter lost: the next reset starts at 1 again
"$node" reset --can "$bus" --freshness-file "$out/op.fv"
wait "$wheels"
"$decode" "$out/heard.log" --can-key "$PARALLAX_CAN_KEY" --every 1 | tee "$out/decoded.txt"
grep -q "OP_RESET 3 (1 rejected)" "$out/decoded.txt" || { echo "expected 3 OP_RESET heard, 1 refused"; exit 1; }
grep -c "OP_RESET.*\[secoc ok\]" "$out/decoded.txt" | grep -qx 2 || { echo "expected 2 authentic OP_RESET"; exit 1; }
grep -q "OP_RESET.*\[secoc replayed\]" "$out/decoded.txt" || { echo "the third OP_RESET was not a replay"; exit 1; }
echo "operator node: 2 resets authentic across two runs, the one without its counter refused as a replay"
