#!/usr/bin/env bash
# The layer order (tests/host/layers.txt, docs/layers.md) held against a build's real
# dependency graph: ninja's dependency log, the preprocessor's include tree and CMake's target
# links (check_layout.py says how). Needs a built tree: run it after the build.
#
#   check_layout.sh SOURCE_DIR BUILD_DIR [LAYERS_FILE]
#
# Without LAYERS_FILE it checks the repository (tests/host/layers.txt) and its top-level
# entries; tests/host/check_layout_test.sh runs it on a fixture with injected violations.
set -euo pipefail
src=$(cd "$1" && pwd)
build=$(cd "$2" && pwd)
layers=${3:-$src/tests/host/layers.txt}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# CMake's link graph of the configured tree (re-runs its configure step on the same cache;
# the generated files are rewritten only where they differ, so nothing is rebuilt).
cmake -S "$src" -B "$build" --graphviz="$tmp/targets.dot" > "$tmp/cmake.log" 2>&1 \
  || { cat "$tmp/cmake.log"; echo "cmake --graphviz failed"; exit 1; }
python3 "$here/check_layout.py" "$src" "$build" "$layers" "$tmp/targets.dot"
if [ $# -lt 3 ]; then
  cd "$src"
  for d in CMakeLists.txt firmware hal sim_hal models tools tests toolchain README.md .ci/run \
           .clang-format .clang-tidy; do
    [ -e "$d" ] || { echo "missing top-level entry: $d"; exit 1; }
  done
fi
