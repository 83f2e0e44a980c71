#!/bin/bash
# The robot's Debian package, built and inspected: cpack from the cross build, then the
# control fields, the contents, the conffiles and the unit, lintian (where installed: no
# error or warning), and the packaged program's --version and --self-test (with the
# packaged configuration and models) run under qemu-aarch64 from the extracted package;
# the packaged parallax-monitor shows what the cross build's parallax-dds-demo (a stand-in
# robot) publishes, both under qemu over the packaged loopback DDS configuration.
#   check_package.sh CPACK_CONFIG VERSION_FILE WORK_DIR SELF_TEST_SH RUNNER DDS_DEMO
set -uo pipefail
config=$1 version_file=$2 work=$3 self_test=$4 runner=$5 dds_demo=$6
t0=$SECONDS
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work" || exit 1

cpack --config "$config" -B "$work" > "$work/cpack.log" 2>&1 || { cat "$work/cpack.log"; fail "cpack"; }
version=$(head -n1 "$version_file")
deb=$work/parallax_${version}_arm64.deb
[ -f "$deb" ] || { ls "$work"; fail "cpack did not write parallax_${version}_arm64.deb"; }
echo "package: ${deb##*/}, $(stat -c %s "$deb") bytes, made in $((SECONDS - t0)) s"

field() { dpkg-deb -f "$deb" "$1"; }
[ "$(field Package)" = parallax ] || fail "Package is '$(field Package)'"
[ "$(field Version)" = "$version" ] || fail "Version is '$(field Version)', not $version"
[ "$(field Architecture)" = arm64 ] || fail "Architecture is '$(field Architecture)'"
depends=$(field Depends)
echo "Depends: $depends"
for lib in libc6 libstdc++6 libmbedcrypto7 libopencv-core libopencv-imgproc libddsc0debian; do
  [[ "$depends" == *"$lib"* ]] || fail "Depends lacks $lib"
done
for f in Maintainer Section Priority Description; do
  [ -n "$(field $f)" ] || fail "no $f field"
done

dpkg-deb -c "$deb" | awk '{ print $6 }' > "$work/contents.txt"
for path in ./usr/bin/parallax-fw ./usr/bin/parallax-monitor \
    ./usr/share/parallax/cyclonedds-loopback.xml ./usr/share/parallax/models/detector_int8.pxq8 \
    ./usr/share/parallax/models/policy_dqn.pxpl ./usr/share/parallax/models/policy_dqn_grid.pxpl \
    ./usr/share/parallax/models/policy_dqn_motion.pxpl \
    ./usr/share/parallax/models/camera_sim.yaml ./etc/parallax/parallax.json \
    ./etc/parallax/parallax.env ./lib/systemd/system/parallax.service \
    ./usr/share/doc/parallax/copyright ./usr/share/doc/parallax/changelog.gz \
    ./usr/share/doc/parallax/deployment.md ./usr/share/man/man1/parallax-fw.1.gz \
    ./usr/share/man/man1/parallax-monitor.1.gz; do
  grep -qx "$path" "$work/contents.txt" || fail "$path is not in the package"
done
dpkg-deb -e "$deb" "$work/control"
for c in /etc/parallax/parallax.json /etc/parallax/parallax.env; do
  grep -qx "$c" "$work/control/conffiles" || fail "$c is not a conffile"
done

dpkg-deb -x "$deb" "$work/root"
unit=$work/root/lib/systemd/system/parallax.service
for line in 'CPUSchedulingPolicy=fifo' 'CPUSchedulingPriority=[0-9]+' 'LimitMEMLOCK=infinity' \
    'Restart=on-failure' 'RestartSec=[0-9]+s?' 'EnvironmentFile=-/etc/parallax/parallax.env' \
    'ExecStart=/usr/bin/parallax-fw --config /etc/parallax/parallax.json .*'; do
  grep -Eqx "$line" "$unit" || fail "the unit has no line '$line'"
done
grep -Eq '"hold-until-reset": *true' "$work/root/etc/parallax/parallax.json" \
  || fail "the packaged configuration does not hold the start until a reset"
if command -v systemd-analyze > /dev/null; then
  # Only the unit's own syntax: the program is an aarch64 binary at another root, the
  # man page is not installed here.
  systemd-analyze verify "$unit" 2>&1 | grep -v -e 'is not executable' -e 'No such file' \
    -e 'Command .* is not' -e "Command 'man " > "$work/unit-verify.txt" || true
  [ ! -s "$work/unit-verify.txt" ] || { cat "$work/unit-verify.txt"; fail "systemd-analyze verify"; }
fi

if command -v lintian > /dev/null; then
  t1=$SECONDS
  lintian --fail-on error,warning --display-info "$deb" > "$work/lintian.txt" 2>&1
  rc=$?
  grep -v '^running with root privileges' "$work/lintian.txt"
  [ $rc -eq 0 ] || fail "lintian: errors or warnings"
  echo "lintian: no error or warning ($((SECONDS - t1)) s)"
else
  echo "lintian is not installed: not run (tools/parallax package installs it)"
fi

fw=$work/root/usr/bin/parallax-fw
[ "$(od -An -j18 -N2 -tu2 "$fw" | tr -d ' ')" = 183 ] || fail "the packaged parallax-fw is not aarch64"
out=$("$runner" "$fw" --version) || fail "--version under $runner"
echo "$out"
[ "$(echo "$out" | head -n1)" = "parallax-fw $version" ] || fail "--version does not say $version"
# The packaged configuration as the unit passes it, the packaged models for its paths.
models=$work/root/usr/share/parallax/models
out=$("$runner" "$fw" --config "$work/root/etc/parallax/parallax.json" --models "$models" \
  --self-test 2>&1) || { echo "$out"; fail "--self-test with the packaged configuration"; }
echo "$out" | grep -q '^self-test: passed$' || fail "no 'passed' line"
"$self_test" "$fw" "$models" "$work/self-test" "$runner" || fail "self-test checks under $runner"

# DDS under qemu: a domain of its own, so that other DDS tests on this machine do not mix in.
monitor=$work/root/usr/bin/parallax-monitor xml=$work/root/usr/share/parallax/cyclonedds-loopback.xml
domain=$((200 + $$ % 30))
"$runner" "$dds_demo" --config "$xml" --domain "$domain" --seconds 15 > "$work/dds-demo.log" 2>&1 &
demo=$!
sleep 1
out=$("$runner" "$monitor" --config "$xml" --domain "$domain" --once 4 --no-colour 2>&1); rc=$?
kill "$demo" 2>/dev/null; wait "$demo" 2>/dev/null
echo "$out" | head -n 4
[ $rc -eq 0 ] || fail "parallax-monitor exited $rc"
echo "$out" | grep -Eq '^ROBOT +supervisor RUN' || fail "parallax-monitor saw no robot on DDS"
echo "package checks passed in $((SECONDS - t0)) s"
