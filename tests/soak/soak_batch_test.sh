#!/usr/bin/env bash
# parallax-soak as the per-scenario HIL evaluator:
#   1. --worlds clutter --missions 2 with a 3 s limit: exactly two missions on clutter:7001
#      and clutter:7002 (the seed after the kind), exit 0, a progress line with the rate and
#      an ETA per mission;
#   2. --worlds 'random:{seed}' --missions 2 (the placeholder form), 30 s limit;
#   in both the summary's success / collision / timeout / other rates sum to 1 and equal the
#   per-mission outcomes' shares, the at-fault split adds up, and the medians and mean of
#   time to goal and the median path ratio are those of the successful missions' records
#   (null when none); --sim-hours is not in play (missions_requested, complete);
#   3. refused with exit 2 before any mission: a spec with its own seed, an unknown world
#      kind, --missions with --sim-hours.
# Whether the shipped policy reaches a goal is not checked here, only that the summary says
# what its missions did.
#   soak_batch_test.sh PARALLAX-SOAK PARALLAX-HIL PARALLAX-SIM PARALLAX-FW MODELS-DIR OUTDIR
set -euo pipefail
soak=$1 hil=$2 sim=$3 fw=$4 models=$5 out=$6
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
[ -f "$models/policy_dqn.pxpl" ] || fail "no policy in $models"
tools=(--hil "$hil" --sim "$sim" --firmware "$fw" --models "$models")

"$soak" --out "$out/clutter" --worlds clutter --first-seed 7001 --missions 2 --timeout-s 3 \
  "${tools[@]}" > "$out/clutter.txt" 2>&1 || fail "clutter batch exited $?: $(cat "$out/clutter.txt")"
"$soak" --out "$out/random" --worlds 'random:{seed}' --first-seed 5001 --missions 2 \
  --timeout-s 30 "${tools[@]}" > "$out/random.txt" 2>&1 \
  || fail "random batch exited $?: $(cat "$out/random.txt")"
[ "$(grep -c 'missions/min  ETA ' "$out/clutter.txt")" -eq 2 ] \
  || fail "not one progress line with rate and ETA per mission: $(cat "$out/clutter.txt")"
tail -n 1 "$out/clutter.txt" | grep -q "2 missions on clutter, .*success 0.0%.*timeout 100.0%" \
  || fail "last line: $(tail -n 1 "$out/clutter.txt")"

python3 - "$out/clutter/summary.json" clutter:7001,clutter:7002 \
  "$out/random/summary.json" random:5001,random:5002 <<'PY'
import json, math, statistics, sys

def check(path, worlds):
    s = json.load(open(path))
    m = s["per_mission"]
    def fail(msg):
        sys.exit(f"FAIL {path}: {msg}")
    if [x["world"] for x in m] != worlds:
        fail(f"worlds {[x['world'] for x in m]}, expected {worlds}")
    if s["missions"] != 2 or s["missions_requested"] != 2 or not s["complete"]:
        fail("not a complete run of the 2 requested missions")
    if s["sim_hours_requested"] is not None:
        fail("sim_hours_requested set with --missions")
    n = len(m)
    share = lambda pred: sum(1 for x in m if pred(x)) / n
    known = ("goal", "collision", "timeout")
    want = {
        "success_rate": share(lambda x: x["outcome"] == "goal"),
        "collision_rate": share(lambda x: x["outcome"] == "collision"),
        "timeout_rate": share(lambda x: x["outcome"] == "timeout"),
        "other_rate": share(lambda x: x["outcome"] not in known),
        "at_fault_collision_rate":
            share(lambda x: x["outcome"] == "collision" and x["collision_at_fault"] is True),
        "not_at_fault_collision_rate":
            share(lambda x: x["outcome"] == "collision" and x["collision_at_fault"] is False),
    }
    for k, v in want.items():
        if not isinstance(s[k], (int, float)) or abs(s[k] - v) > 1e-12:
            fail(f"{k} = {s[k]}, the missions say {v}")
    total = sum(s[k] for k in ("success_rate", "collision_rate", "timeout_rate", "other_rate"))
    if abs(total - 1.0) > 1e-12:
        fail(f"the rates sum to {total}")
    if s["at_fault_collision_rate"] + s["not_at_fault_collision_rate"] > s["collision_rate"] + 1e-12:
        fail("more collisions split by fault than collisions")
    goals = [x for x in m if x["outcome"] == "goal"]
    times = [x["time_s"] for x in goals]
    ratios = [x["path_ratio"] for x in goals if x["path_ratio"] and x["path_ratio"] > 0]
    def same(k, v):
        if v is None:
            if s[k] is not None:
                fail(f"{k} = {s[k]} without a successful mission")
        elif s[k] is None or abs(s[k] - v) > 1e-9:
            fail(f"{k} = {s[k]}, the missions say {v}")
    same("time_to_goal_s_median", statistics.median(times) if times else None)
    same("time_to_goal_s_mean", statistics.mean(times) if times else None)
    same("path_ratio_median", statistics.median(ratios) if ratios else None)
    for k in ("deadline_misses_total", "heap_allocs_after_init_total"):
        if not isinstance(s[k], (int, float)):
            fail(f"no {k}")
    return s

c = check(sys.argv[1], sys.argv[2].split(","))
if c["timeout_rate"] != 1.0:
    sys.exit(f"FAIL: 3 s clutter missions did not all time out: {c['outcomes']}")
r = check(sys.argv[3], sys.argv[4].split(","))
print(f"clutter {c['outcomes']}, random {r['outcomes']}: rates and medians agree")
PY

refused() {  # refused WHAT ARGS...: parallax-soak exits 2 and runs no mission
  local what=$1
  shift
  local rc=0
  "$soak" --out "$out/refused" "$@" "${tools[@]}" > "$out/refused.txt" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || fail "$what: exit $rc, not 2: $(cat "$out/refused.txt")"
  [ ! -e "$out/refused/0" ] || fail "$what: a mission ran"
}
refused "a spec with its own seed" --worlds random:5 --missions 1
grep -q "{seed}" "$out/refused.txt" || fail "the refusal does not name {seed}"
refused "an unknown kind" --worlds nosuch --missions 1
refused "--missions with --sim-hours" --missions 1 --sim-hours 1
echo "soak batch: ok"
