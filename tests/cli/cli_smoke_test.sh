#!/bin/sh
# One tool's command line, as the shared CLI layer (tools/cli) promises it:
# - --help exits 0 and lists every option named here (the names scripts, tests and docs use);
# - an unknown option is refused (exit 2) with its name;
# - a value that is not of its option's type, and one out of its range, are refused (exit 2)
#   with the option named, and nothing runs.
# usage: cli_smoke_test.sh "TOOL [SUBCOMMAND] [REQUIRED OPTIONS]" NUMERIC_OPTION OUT_OF_RANGE_VALUE
#          OPTION...
set -u
TOOL=$1
NUM=$2
OUT_OF_RANGE=$3
shift 3
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL ($TOOL): $*"; exit 1; }

# shellcheck disable=SC2086  # TOOL is "program [subcommand] [options]"
$TOOL --help > "$T/help" 2>&1 || fail "--help exits $?: $(cat "$T/help")"
for o in "$@"; do
  grep -qE -- "(^|[ ,])$o( |,|$)" "$T/help" || fail "--help does not list $o"
done

# refused OUTPUT_FILE ARGS...: the tool exits 2 on ARGS.
refused() {
  out=$1
  shift
  # shellcheck disable=SC2086
  $TOOL "$@" > "$out" 2>&1
  rc=$?
  [ "$rc" -eq 2 ] || fail "$* exited $rc, not 2: $(cat "$out")"
}
refused "$T/unknown" --no-such-option 1
grep -q -- "--no-such-option" "$T/unknown" || fail "the refusal does not name --no-such-option"
refused "$T/type" "$NUM" not-a-number
grep -q -- "$NUM" "$T/type" || fail "the refusal of '$NUM not-a-number' does not name $NUM"
grep -q "not-a-number" "$T/type" || fail "the refusal does not quote the value"
refused "$T/range" "$NUM" "$OUT_OF_RANGE"
grep -q -- "$NUM.*out of range" "$T/range" || fail "$NUM $OUT_OF_RANGE: $(cat "$T/range")"
echo "cli smoke ($TOOL): ok, $# options listed"
