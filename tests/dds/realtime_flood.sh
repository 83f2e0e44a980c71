#!/bin/sh
# The control loop's timing in real time, with DDS absent, present, present beside a CPU
# burner (burn: the flooder's CPU load without its DDS traffic), and flooded: paper6x6
# missions under parallax-hil --clock realtime, ROUNDS times each, interleaved so that a
# change in the machine's load hits all modes alike. flood against burn is DDS's own effect:
# a busy second core by itself changes wake-up latencies on a VM (idle-state exits). Prints, per run, the control task's
# response time (release -> job done, the loop's latency) p50/p99/max and its execution time
# p99 (both on the real clock), deadline misses and the outcome; then the median of the
# p99s per mode. Not a ctest: its numbers say as much about the machine's load as about DDS.
#
# Also per run: the end-to-end latency frame -> wheel command (p50/p99/max), and per mode the
# median of its p99s.
#
#   tests/dds/realtime_flood.sh BUILD_DIR [ROUNDS] [OUT_DIR]
#   FW_EXTRA="--feedback-timeout-ms 200" ...   extra parallax-fw options for every run (a
#   loaded machine's simulator misses the 20 ms feedback deadline and the robot safe-stops)
#   MODES="dds flood" ...   only these modes (default: none dds burn flood)
set -eu
build=${1:?usage: realtime_flood.sh BUILD_DIR [ROUNDS] [OUT_DIR]}
rounds=${2:-3}
out=${3:-$build/tests/dds/out/realtime_flood}
src=$(cd "$(dirname "$0")/../.." && pwd)
xml=$src/firmware/telemetry/dds/config/cyclonedds-loopback.xml
domain=$((10 + $$ % 200))
mkdir -p "$out"
results=$out/results.txt
: > "$results"
r=1
while [ "$r" -le "$rounds" ]; do
  for mode in ${MODES:-none dds burn flood}; do
    dir=$out/$mode-$r
    set -- "$build/tools/hil/parallax-hil" --quiet --sim "$build/sim_hal/parallax-sim" \
      --firmware "$build/firmware/main/parallax-fw" --models "$src/models" --out "$dir" \
      --clock realtime --world paper6x6 --timeout-s 35 --save-every 0 --channel "rt$$$mode$r"
    for a in ${FW_EXTRA:-}; do set -- "$@" --fw-arg "$a"; done
    if [ "$mode" != none ]; then
      set -- "$@" --fw-arg --dds --fw-arg --dds-config --fw-arg "$xml" --fw-arg --dds-domain --fw-arg "$domain"
    fi
    flood_pid=
    if [ "$mode" = flood ]; then
      "$build/tests/dds/parallax_dds_flood" "$domain" "$xml" 60 > "$dir.flood.txt" &
      flood_pid=$!
    elif [ "$mode" = burn ]; then
      timeout 60 sh -c 'while :; do :; done' &
      flood_pid=$!
    fi
    "$@" > "$dir.txt" 2>&1 || true
    if [ -n "$flood_pid" ]; then kill "$flood_pid" 2>/dev/null || true; wait "$flood_pid" 2>/dev/null || true; fi
    python3 - "$dir/firmware.json" "$mode" "$r" >> "$results" <<'PY'
import json, sys
path, mode, r = sys.argv[1:4]
try:
    f = json.load(open(path))
except Exception as e:
    print(f"{mode} {r} no-report"); sys.exit(0)
c = f["control"]; t = c["task"]; resp = t["response_firmware_clock"]
dds = f.get("dds", {})
e2e = f.get("end_to_end_latency", {})
print(f"{mode} {r} response_p50_us={resp['p50_us']} response_p99_us={resp['p99_us']} "
      f"response_max_us={resp['max_us']} exec_p99_us={c['exec_real']['p99_us']} "
      f"e2e_p50_us={e2e.get('p50_us', '-')} e2e_p99_us={e2e.get('p99_us', '-')} "
      f"e2e_max_us={e2e.get('max_us', '-')} "
      f"deadline_misses={t['deadline_misses']} outcome={f['outcome']} "
      f"dds_rejected={dds.get('rejected_total', '-')}")
PY
    tail -n 1 "$results"
  done
  r=$((r + 1))
done
python3 - "$results" <<'PY'
import re, statistics, sys
rows = [l.split() for l in open(sys.argv[1]) if "response_p99_us" in l]
for key, what in (("response_p99_us", "control response"), ("e2e_p99_us", "end-to-end")):
    for mode in ("none", "dds", "burn", "flood"):
        p = [float(m.group(1)) for x in rows if x[0] == mode
             for m in [re.search(key + r"=([\d.e+-]+)", " ".join(x))] if m]
        if p:
            print(f"median {what} p99 {mode}: {statistics.median(p):.1f} us over {len(p)} runs")
PY
