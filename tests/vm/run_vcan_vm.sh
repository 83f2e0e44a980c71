#!/usr/bin/env bash
# Boots Debian's stock kernel under qemu-system-x86_64 (TCG) with a generated initramfs,
# creates vcan0 inside, runs the SocketCAN suite there and exits with the guest's result.
#
#   tests/vm/run_vcan_vm.sh BUILD_DIR WORK_DIR
#
# The kernel is Debian's linux-image-<ver>-amd64 (the version linux-image-amd64 depends
# on), fetched with `apt-get download` and unpacked with dpkg -x — never installed. The
# initramfs holds busybox-static, the can, can-raw, can-dev and vcan modules, can-utils
# (with the libraries ldd names) and our static test binaries.
set -euo pipefail

build=$1
work=$2
mkdir -p "$work"
work=$(cd "$work" && pwd)

log() { printf '\033[1m[vcan-vm]\033[0m %s\n' "$*"; }
die() { printf '\033[1;31m[vcan-vm] error:\033[0m %s\n' "$*" >&2; exit 1; }

# --- kernel -------------------------------------------------------------------------
pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/ {print $2; exit}')
[ -n "$pkg" ] || { apt-get update -qq; pkg=$(apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-[0-9]/ {print $2; exit}'); }
[ -n "$pkg" ] || die "cannot find the kernel package linux-image-amd64 depends on"
kver=${pkg#linux-image-}
kdir=$work/kernel-$kver
if [ ! -f "$kdir/boot/vmlinuz-$kver" ]; then
  log "fetching $pkg (unpacked with dpkg -x, not installed)"
  (cd "$work" && rm -f "$pkg"_*.deb && apt-get download -q "$pkg" > /dev/null 2>&1) \
    || die "apt-get download $pkg failed"
  rm -rf "$kdir"
  dpkg -x "$work/$pkg"_*.deb "$kdir"
  rm -f "$work/$pkg"_*.deb
fi
mods=$kdir/lib/modules/$kver/kernel

# --- initramfs ----------------------------------------------------------------------
root=$work/initramfs
rm -rf "$root"
mkdir -p "$root"/{bin,lib/modules,proc,sys,dev,tmp,lib64,lib/x86_64-linux-gnu}
cp /bin/busybox "$root/bin/busybox"
for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
  cp "$mods/$m" "$root/lib/modules/"
done
copy_with_libs() {
  local exe=$1
  cp "$exe" "$root/bin/"
  ldd "$exe" 2>/dev/null | awk '/=>/ {print $3} /^[ \t]*\// {print $1}' | while read -r lib; do
    [ -f "$lib" ] || continue
    mkdir -p "$root$(dirname "$lib")"
    cp -L "$lib" "$root$lib"
  done
}
for tool in candump canplayer cansend; do
  copy_with_libs "$(command -v "$tool")"
done
cp "$build/tests/vm/parallax_vcan_tests" "$root/bin/"
cp "$build/tests/vm/parallax-cannode-static" "$root/bin/parallax-cannode"

cat > "$root/init" <<'EOF'
#!/bin/busybox sh
/bin/busybox --install -s /bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
mount -t tmpfs tmp /tmp
for m in can can-raw can-dev vcan; do
  insmod /lib/modules/$m.ko || echo "PARALLAX-VM: insmod $m failed"
done
ip link add dev vcan0 type vcan && ip link set up vcan0
echo "PARALLAX-VM: kernel $(uname -r), $(ip -o link show vcan0 | cut -d' ' -f2-3)"
cd /tmp
PARALLAX_VM_BIN=/bin /bin/parallax_vcan_tests --gtest_color=no
echo "PARALLAX-VM-RESULT rc=$?"
poweroff -f
EOF
chmod +x "$root/init"
(cd "$root" && find . | cpio -o -H newc --quiet | gzip -1) > "$work/initrd.gz"

# --- boot ---------------------------------------------------------------------------
log "booting $kver under qemu-system-x86_64 (TCG) — guest output follows"
start=$(date +%s.%N)
timeout 600 qemu-system-x86_64 -accel tcg -m 512 -smp 1 -nographic -no-reboot -net none \
  -kernel "$kdir/boot/vmlinuz-$kver" -initrd "$work/initrd.gz" \
  -append "console=ttyS0 quiet panic=-1" < /dev/null 2>&1 | tr -d '\r' | tee "$work/console.log" \
  | sed 's/^/  guest| /'
end=$(date +%s.%N)
result=$(grep -o 'PARALLAX-VM-RESULT rc=[0-9]*' "$work/console.log" | tail -n1 | cut -d= -f2)
[ -n "$result" ] || die "the guest did not report a result (see $work/console.log)"
log "guest finished in $(awk "BEGIN{printf \"%.1f\", $end - $start}") s with rc=$result"
[ "$result" -eq 0 ] || die "SocketCAN suite failed inside the VM"
grep -q '\[  PASSED  \]' "$work/console.log" || die "no passing tests reported by the guest"
