#!/usr/bin/env bash
# The HAL boundary: firmware/ includes hal/ interfaces and its own headers only — never
# sim_hal/, tools/, tests/ or a HAL backend (hal/linux/, hal/sim_link/, hal/board_*.cpp). The
# backends reach parallax-fw only through hal/board.hpp's open_board(), linked in.
set -euo pipefail
cd "$1"
bad=$(grep -rnE '#include *[<"](sim_hal|tools|tests|hal/linux|hal/sim_link)/' firmware || true)
if [ -n "$bad" ]; then
  echo "firmware/ crosses the HAL boundary:"
  echo "$bad"
  exit 1
fi
for d in CMakeLists.txt firmware hal sim_hal models tools tests toolchain README.md .ci/run \
         .clang-format .clang-tidy; do
  [ -e "$d" ] || { echo "missing top-level entry: $d"; exit 1; }
done
echo "layout ok: firmware/ depends on hal/ interfaces only"
