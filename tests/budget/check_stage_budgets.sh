#!/usr/bin/env bash
# Runs parallax_stage_probe under callgrind and compares each stage's instruction count
# (Ir, from the per-stage dumps the probe triggers) with its budget, which the probe prints
# from firmware/exec/timing_budget.hpp. Fails when a stage is over budget or missing.
#
#   check_stage_budgets.sh PROBE OUT_DIR [BUDGET_SCALE_PERCENT]
# BUDGET_SCALE_PERCENT (default 100) scales every budget, e.g. 50 to prove the check fails.
set -euo pipefail
probe=$1
out=$2
scale=${3:-100}
command -v valgrind > /dev/null || { echo "valgrind not installed"; exit 1; }
rm -rf "$out"
mkdir -p "$out"

"$probe" --print-budgets > "$out/budgets.txt"
valgrind --tool=callgrind --collect-atstart=no --dump-line=no \
  --callgrind-out-file="$out/cg.out" "$probe" > "$out/probe.log" 2> "$out/valgrind.log" \
  || { cat "$out/probe.log" "$out/valgrind.log"; echo "the probe failed under callgrind"; exit 1; }
cat "$out/probe.log"

# One dump per stage: "desc: Trigger: Client Request: stage:NAME" ... "totals: IR".
for f in "$out"/cg.out.*; do
  awk '/^desc: Trigger: Client Request: stage:/ { sub(/.*stage:/, ""); name = $0 }
       /^totals:/ { total = $2 }
       END { if (name != "") print name, total }' "$f"
done > "$out/measured.txt"

awk -v scale="$scale" '
  NR == FNR { measured[$1] = $2; next }
  $1 == "budget" {
    name = $2; budget = int($3 * scale / 100); n++
    if (!(name in measured)) { printf "%-14s  no measurement\n", name; bad++; next }
    m = measured[name]; pct = 100.0 * m / budget
    verdict = (m <= budget) ? "ok" : "OVER BUDGET"
    if (m > budget) bad++
    printf "%-14s %14d Ir  budget %14d  %6.1f %%  %s\n", name, m, budget, pct, verdict
  }
  END {
    if (n == 0) { print "no budgets printed by the probe"; exit 1 }
    if (bad > 0) { printf "%d stage(s) over budget or missing\n", bad; exit 1 }
    print "all stages within their instruction budgets"
  }' "$out/measured.txt" "$out/budgets.txt"
