#!/usr/bin/env bash
# check_layout.sh must fail on every form of a layer violation, including those a grep of
# #include lines misses. Builds tests/host/layout_fixture (a miniature of the layering) in
# WORKDIR, checks that the clean fixture passes, then injects one violation at a time —
# into a source file at its "// inject here" line, or into its CMakeLists.txt — rebuilds,
# and expects the check to fail with the named problem.
#
#   check_layout_test.sh WORKDIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
work=${1:?usage: check_layout_test.sh WORKDIR}
rm -rf "$work"
mkdir -p "$work"
src=$work/src
build=$work/build
cp -r "$here/layout_fixture" "$src"
cmake -S "$src" -B "$build" -G Ninja > "$work/configure.log" 2>&1 \
  || { cat "$work/configure.log"; exit 1; }

failures=0
# check EXPECT NAME: build the fixture and run the check; EXPECT "ok" or a problem's words.
check() {
  local expect=$1 name=$2 out rc=0
  ninja -C "$build" > "$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
  out=$("$here/check_layout.sh" "$src" "$build" "$src/layers.txt" 2>&1) || rc=$?
  if [ "$expect" = ok ]; then
    if [ "$rc" -eq 0 ]; then echo "ok    $name"; return; fi
  elif [ "$rc" -ne 0 ] && grep -qF -- "$expect" <<< "$out"; then
    echo "ok    $name: fails with \"$expect\""
    return
  fi
  echo "FAIL  $name (exit $rc, expected: $expect):"
  echo "$out" | sed 's/^/      /'
  failures=$((failures + 1))
}

# inject FILE TEXT EXPECT NAME: TEXT (printf escapes: \t, \n) at FILE's marker, check, undo.
inject() {
  local file=$src/$1 text=$2 expect=$3 name=$4 saved
  saved=$(cat "$file")
  python3 - "$file" "$(printf '%b' "$text")" <<'EOF'
import sys
path, text = sys.argv[1], sys.argv[2]
body = open(path, encoding="utf-8").read()
marker = "// inject here" if "// inject here" in body else "# inject links here"
assert marker in body, path
open(path, "w", encoding="utf-8").write(body.replace(marker, text, 1))
EOF
  check "$expect" "$name"
  printf '%s\n' "$saved" > "$file"
}

check ok "the clean fixture passes"
inject firmware/low/low.cpp '#include "firmware/high/high.hpp"' \
  "firmware/low (layer core) -> firmware/high (layer upper) is an upward dependency" \
  "upward include"
inject firmware/low/low.cpp '#include "../../sim_hal/sim.hpp"' \
  "firmware/low (layer core) -> sim_hal (host-only) uses host-only code" \
  "relative include of sim_hal/"
inject firmware/low/low.cpp '# include "sim_hal/sim.hpp"' "-> sim_hal (host-only)" \
  "'# include' with a space"
inject firmware/low/low.cpp '#\tinclude\t"tools/tool.hpp"' "-> tools (host-only)" \
  "#include written with tabs"
inject firmware/low/low.cpp '#define FX_HEADER "sim_hal/sim.hpp"\n#include FX_HEADER' \
  "-> sim_hal (host-only)" "macro include"
inject firmware/low/used_by_high.hpp '#include "firmware/high/high.hpp"' \
  "firmware/low/used_by_high.hpp:4 includes firmware/high/high.hpp" \
  "upward include in a header only higher layers compile"
inject firmware/low/used_by_tool.hpp '#include "sim_hal/sim.hpp"' \
  "firmware/low/used_by_tool.hpp:4 includes sim_hal/sim.hpp" \
  "host-only include in a header only tools/ compiles"
inject firmware/high/high.cpp '#include "hal/linux/backend.hpp"' "includes a HAL backend" \
  "firmware includes a HAL backend"
inject hal/hal.hpp '#include "hal/linux/backend.hpp"' "includes a HAL backend" \
  "a HAL interface includes a backend"
inject firmware/peer/peer.cpp '#include "firmware/high/high.hpp"' \
  "cycle between firmware/high, firmware/peer" "cyclic include within a layer"
inject CMakeLists.txt 'target_link_libraries(fx_high PRIVATE fx_sim)' \
  "target fx_high links fx_sim" "a firmware target links a sim_hal library"
inject CMakeLists.txt 'target_link_libraries(fx_low PRIVATE fx_tool)' \
  "target fx_low links fx_tool" "a firmware target links a tools library"
inject CMakeLists.txt 'target_link_libraries(fx_high PRIVATE fx_hal_linux)' \
  "links a HAL backend (only firmware/main may)" "a firmware library links a HAL backend"
inject CMakeLists.txt 'target_link_libraries(fx_low PRIVATE fx_high)' \
  "target fx_low links fx_high" "upward target link"
mkdir -p "$src/firmware/extra"
echo '#pragma once' > "$src/firmware/extra/extra.hpp"
inject firmware/high/high.cpp '#include "firmware/extra/extra.hpp"' \
  "firmware/extra/extra.hpp: in no unit of layers.txt" "a folder missing from layers.txt"
check ok "the fixture passes again once every injection is undone"

[ "$failures" -eq 0 ] || { echo "$failures cases failed"; exit 1; }
echo "check_layout.sh caught every injected violation"
