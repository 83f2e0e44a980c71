#!/usr/bin/env bash
# docs/results.md is generated: `tools/parallax results --check` must reproduce the committed
# page from docs/reports/ exactly, and a changed page or a changed report must make the check
# fail. docs/reports/ holds only the reports the manifest cites, within its size budget.
#   tests/host/results_test.sh REPO_ROOT
set -euo pipefail
root=${1:?usage: results_test.sh REPO_ROOT}
reports=$root/docs/reports
budget_bytes=2000000  # 2 MB for every report the page cites

fail() { echo "FAIL: $*" >&2; exit 1; }

"$root/tools/parallax" results --check || fail "docs/results.md is not what the reports give"

bytes=$(find "$reports" -type f -printf '%s\n' | awk '{ s += $1 } END { print s + 0 }')
echo "docs/reports: $bytes bytes (budget $budget_bytes)"
[ "$bytes" -le "$budget_bytes" ] || fail "docs/reports holds $bytes bytes, over $budget_bytes"

# Every file in docs/reports is the manifest itself or a report it cites (a file or a glob).
uncited=$(python3 - "$reports" <<'PY'
import fnmatch, json, os, sys
d = sys.argv[1]
m = json.load(open(os.path.join(d, "manifest.json")))
pats = [e.get("file") or e["files"] for e in m["reports"]]
for dirpath, _, names in os.walk(d):
    for n in names:
        rel = os.path.relpath(os.path.join(dirpath, n), d)
        if rel != "manifest.json" and not any(fnmatch.fnmatchcase(rel, p) for p in pats):
            print(rel)
PY
)
[ -z "$uncited" ] || fail "docs/reports holds files no table cites: $uncited"

# The check can fail: on a copy, an edited page and an edited report are both refused.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/docs" "$tmp/tools" "$tmp/tests/faults"
cp -r "$reports" "$tmp/docs/reports"
cp "$root/docs/results.md" "$tmp/docs/results.md"
cp -r "$root/tools/results" "$tmp/tools/results"
cp "$root/tests/faults/fault_matrix.json" "$tmp/tests/faults/"
gen=(python3 "$tmp/tools/results/make_results.py" --root "$tmp")
"${gen[@]}" --check > /dev/null || fail "the copy does not reproduce the page"
sed -i 's/| path ratio | 1\.[0-9]* |/| path ratio | 9.999 |/' "$tmp/docs/results.md"
if "${gen[@]}" --check > /dev/null 2>&1; then fail "an edited page passed the check"; fi
cp "$root/docs/results.md" "$tmp/docs/results.md"
python3 - "$tmp/docs/reports/demo/report.json" <<'PY'
import json, sys
p = sys.argv[1]
d = json.load(open(p))
d["time_s"] += 1.0
json.dump(d, open(p, "w"))
PY
if "${gen[@]}" --check > /dev/null 2>&1; then fail "a changed report passed the check"; fi

# --take copies a fresh report in, records the commit it was measured at and rewrites the page.
cp -r "$reports/." "$tmp/docs/reports/"
cp "$root/docs/results.md" "$tmp/docs/results.md"
cp "$root/.gitignore" "$tmp/"
git -C "$tmp" init -q
git -C "$tmp" add -A
git -C "$tmp" -c user.name=t -c user.email=t@t commit -q -m fixture
mkdir -p "$tmp/out/demo"
python3 - "$reports/demo/report.json" "$tmp/out/demo/report.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["time_s"] = 12.345
json.dump(d, open(sys.argv[2], "w"))
PY
"${gen[@]}" --take demo > /dev/null || fail "--take demo failed"
head=$(git -C "$tmp" rev-parse --short=7 HEAD)
grep -q "| time to goal (simulated) | 12.35 s | D1 | $head |" "$tmp/docs/results.md" \
  || fail "--take demo did not put the fresh figure and commit $head on the page"
"${gen[@]}" --check > /dev/null || fail "the page --take wrote does not pass --check"
if "${gen[@]}" --take hil > /dev/null 2>&1; then fail "--take hil (three reports, one output) passed"; fi
echo "PASS: docs/results.md is generated from docs/reports ($bytes bytes)"
