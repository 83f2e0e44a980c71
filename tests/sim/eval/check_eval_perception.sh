#!/usr/bin/env bash
# Smoke test of parallax-eval-perception: 20 frames, then the report's keys and ranges.
set -euo pipefail
exe="$1"
dir="$2"
mkdir -p "$dir"
"$exe" --seed 3 --count 20 --report "$dir/perception.json"
json="$dir/perception.json"
fail() { echo "FAIL: $*"; exit 1; }
num() {  # value of a numeric key (fails if missing or null)
  local v
  v=$(grep -E "\"$1\": " "$json" | head -1 | sed -E 's/.*: ([^,]*),?$/\1/') || true
  [ -n "$v" ] || fail "key $1 missing"
  [ "$v" != "null" ] || fail "key $1 is null"
  echo "$v"
}
in_range() {  # key lo hi
  local v
  v=$(num "$1")
  awk -v v="$v" -v lo="$2" -v hi="$3" 'BEGIN { exit !(v >= lo && v <= hi) }' ||
    fail "$1 = $v not in [$2, $3]"
  echo "ok $1 = $v"
}
in_range map50_int8 0.3 1
in_range latency_ms_int8 0.01 1000
in_range latency_ms_int8_reference 0.01 10000
in_range depth_rel_err_median 0 0.1
in_range depth_rel_err_p95 0 2
in_range depth_rel_err_median_gt_boxes 0 0.1
in_range depth_rel_err_p95_gt_boxes 0 2
for k in map50_fp32 latency_ms_torch_fp32 notes cones_bad2 cones_density cones_ms \
  cones_bad2_sgbm cones_density_sgbm cones_ms_sgbm cones_bad2_bm cones_density_bm cones_ms_bm; do
  grep -q "\"$k\": " "$json" || fail "key $k missing"
done
# The shipped fp32 checkpoint is the default --run: measured when libtorch is built in.
if ! grep -q '"map50_fp32": null' "$json"; then
  in_range map50_fp32 0.3 1
  in_range latency_ms_torch_fp32 0.01 10000
fi
if ! grep -q '"cones_bad2": null' "$json"; then
  in_range cones_bad2 0 0.5
  in_range cones_density 0.3 1
  in_range cones_bad2_sgbm 0 0.5
  in_range cones_bad2_bm 0 0.5
fi
[ -s "$dir/perception.png" ] || fail "no picture"
# --run none: no libtorch, map50_fp32 null.
"$exe" --seed 3 --count 4 --run none --report "$dir/perception_none.json" > /dev/null
grep -q '"map50_fp32": null' "$dir/perception_none.json" || fail "map50_fp32 should be null with --run none"
echo "PASS"
