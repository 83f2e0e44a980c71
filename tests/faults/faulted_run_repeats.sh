#!/usr/bin/env bash
# A faulted lockstep mission repeats exactly: the same world, seed and scenario (five
# faults at once: CAN loss, corruption, delay, camera noise, clock jitter) run twice give
# byte-identical candump logs, the same image hash and the same fault counts.
# usage: faulted_run_repeats.sh HIL SIM FW MODELS SCENARIO OUTDIR
set -euo pipefail
hil=$1 sim=$2 fw=$3 models=$4 scenario=$5 out=$6
rm -rf "$out"
mkdir -p "$out"
# With authenticated wheel commands (firmware/can/SECOC.md) the key must be the same for
# both runs, or the MACs differ; parallax-hil otherwise makes a fresh one per run.
key=()
help=$("$hil" --help 2>&1 || true)  # usage exits 2
if [[ $help == *--can-key* ]]; then
  printf 'parallax-rep-key' > "$out/rep.key"  # 16 bytes, for tests only
  chmod 600 "$out/rep.key"
  key=(--can-key "$out/rep.key")
fi
for k in a b; do
  rc=0
  # The same channel name for both runs (one after the other), so that even the candump
  # interface column is the same.
  "$hil" --quiet --world random:505 --timeout-s 25 --save-every 0 --channel "rep$$" \
    --out "$out/$k" --faults "$scenario" --sim "$sim" --firmware "$fw" --models "$models" \
    --fw-arg --clock-timeout-ms --fw-arg 2000 "${key[@]}" > "$out/$k.txt" 2>&1 || rc=$?
  # parallax-hil exits 0 at the goal and 3 when the mission ended without it
  # (tools/hil/mission.cpp); 1 (it could not run the mission), a crash or a signal fails.
  [ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || { echo "run $k: parallax-hil exited $rc:"; cat "$out/$k.txt"; exit 1; }
  echo "$rc" > "$out/$k.rc"
  [ -s "$out/$k/report.json" ] || { echo "no report for run $k (see $out/$k.txt)"; exit 1; }
done
cmp "$out/a/can.log" "$out/b/can.log" || { echo "the candump logs differ"; exit 1; }
cmp "$out/a.rc" "$out/b.rc" || { echo "the runs' exit codes differ"; exit 1; }
summary() {
  python3 -c 'import json,sys; r=json.load(open(sys.argv[1]));
print(r["outcome"], r["sim_report"]["image_hash"], [a["count"] for a in r["faults"]["applied"]])' "$1"
}
a=$(summary "$out/a/report.json")
b=$(summary "$out/b/report.json")
echo "run a: $a"
echo "run b: $b"
[ "$a" = "$b" ] || { echo "the runs differ"; exit 1; }
[ "$(wc -l < "$out/a/can.log")" -gt 1000 ] || { echo "too few frames"; exit 1; }
echo "identical: $(wc -l < "$out/a/can.log") CAN frames"
