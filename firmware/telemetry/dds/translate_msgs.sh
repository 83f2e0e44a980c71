#!/usr/bin/env bash
# Regenerates ros_idl/ from ros_msg/ with ROS 2's own translator, `rosidl translate --to idl`
# (Debian: rosidl-tools python3-rosidl, which also need python3-empy and python3-catkin-pkg).
# ros_idl/ is checked in so a build needs only idlc; `--check` (a ctest when rosidl is
# installed) fails if the checked-in files differ from what rosidl produces now.
#   usage: translate_msgs.sh [--check]      exit 0 ok, 1 differs, 77 rosidl unusable (skip)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
check=0
[ "${1:-}" = "--check" ] && check=1
command -v rosidl >/dev/null || { echo "rosidl not installed"; exit 77; }
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cd "$here/ros_msg"
for pkg in */; do
  pkg="${pkg%/}"
  files=()
  for f in "$pkg"/msg/*.msg; do files+=("$here/ros_msg/$pkg:msg/$(basename "$f")"); done
  # One package at a time, as colcon does; translating .msg needs no dependency files.
  if ! rosidl translate --to idl -o "$out/$pkg" "$pkg" "${files[@]}" >/dev/null 2>"$out/err.txt" \
     || grep -q "No translate extensions found" "$out/err.txt"; then
    cat "$out/err.txt"
    echo "rosidl translate is not usable here"
    exit 77
  fi
  rm -f "$out/err.txt"
done
if [ "$check" = 1 ]; then
  diff -ru "$here/ros_idl" "$out" && echo "ros_idl/ matches rosidl translate"
else
  rm -rf "$here/ros_idl" && cp -r "$out" "$here/ros_idl" && echo "ros_idl/ regenerated"
fi
