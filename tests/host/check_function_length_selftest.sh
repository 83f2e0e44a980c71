#!/usr/bin/env bash
# The function-length check can fail: a synthetic tree with an over-long function makes it
# exit non-zero and name the function; listing it as an exception makes it pass; an exception
# for a function that is short (or gone) is reported as stale. Also checks a template whose
# return type is a template parameter, which ctags does not tag, is still measured.
set -euo pipefail
check=$(dirname "$0")/check_function_length.py
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/firmware/app" "$tmp/tools/x" "$tmp/sim_hal"

body() {  # body N: N statement lines
  for ((i = 0; i < $1; i++)); do echo "  x += $i;"; done
}
{
  echo "namespace parallax::app {"
  echo "int too_long(int x) {"; body 79; echo "  return x;"; echo "}"     # 82 lines
  echo "int at_limit(int x) {"; body 77; echo "  return x;"; echo "}"     # 80 lines
  echo "}  // namespace parallax::app"
} > "$tmp/firmware/app/long.cpp"
{
  echo "int tool_fn(int x) {"; body 100; echo "  return x;"; echo "}"     # 103 lines: under 120
} > "$tmp/tools/x/tool.cpp"
{
  echo "template <class V, class D>"
  echo "V untagged(const V& x, const D& d) {"; body 130; echo "  return x;"; echo "}"
} > "$tmp/sim_hal/t.hpp"

expect() {  # expect RC PATTERN ARGS...: the check exits RC and prints PATTERN
  local want=$1 pattern=$2; shift 2
  local rc=0
  python3 "$check" "$tmp" "$@" > "$tmp/out" 2>&1 || rc=$?
  if [ "$rc" -ne "$want" ] || ! grep -q -- "$pattern" "$tmp/out"; then
    echo "FAIL: expected exit $want and '$pattern' from: check $*  (got exit $rc)"
    cat "$tmp/out"
    exit 1
  fi
}

expect 1 "firmware/app/long.cpp:2: parallax::app::too_long is 82 lines (limit 80)"
expect 1 "sim_hal/t.hpp:2: untagged is 133 lines (limit 120)"
if grep -q "at_limit\|tool_fn" "$tmp/out"; then
  echo "FAIL: a function within its limit was reported"; cat "$tmp/out"; exit 1
fi

printf '%s\n' "# synthetic" \
  "firmware/app/long.cpp  too_long  a reason" \
  "sim_hal/t.hpp  untagged  another reason" > "$tmp/exceptions.txt"
expect 0 "2 over the limit (2 listed as exceptions, 0 not); 0 stale" --exceptions "$tmp/exceptions.txt"

echo "tools/x/tool.cpp  tool_fn  within its limit, so stale" >> "$tmp/exceptions.txt"
expect 1 "stale exception tools/x/tool.cpp tool_fn" --exceptions "$tmp/exceptions.txt"

expect 1 "tools/x/tool.cpp:1: tool_fn is 103 lines (limit 50)" --limit-all 50
echo "function length self-test ok: over-long functions fail, listed ones pass, stale ones fail"
