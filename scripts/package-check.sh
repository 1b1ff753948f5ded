#!/usr/bin/env bash
# Slow package checks (make package-check; not part of make test):
#  1. lintian on the built package (errors fail the check);
#  2. a fresh Debian 12 chroot from debootstrap, `apt install ./rasor_*.deb` inside it, then the
#     installed rasor-cli segments the bundled default scene. Prints how long each step took.
# Needs root (debootstrap, chroot); installs lintian and debootstrap when missing.
set -euo pipefail
build=${1:-build}
deb=$(ls "$build"/rasor_*.deb | head -n 1)
[ -f "$deb" ] || { echo "package-check: no rasor_*.deb in $build (run make package)" >&2; exit 1; }
for p in lintian debootstrap; do
  command -v "$p" >/dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$p" >/dev/null
done

t0=$(date +%s)
echo "== lintian $deb"
lintian --no-tag-display-limit "$deb" | tee "$build/lintian.txt" || true
if grep -q '^E:' "$build/lintian.txt"; then
  echo "package-check: lintian reports errors" >&2
  exit 1
fi
echo "lintian: no errors ($(grep -c '^W:' "$build/lintian.txt" || true) warnings), $(( $(date +%s) - t0 )) s"

root=${CHROOT_DIR:-/var/tmp/rasor-chroot}
mirror=$(awk '/^deb / && /debian/ {print $2; exit}' /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null || true)
[ -n "$mirror" ] || mirror=$(sed -n 's/^URIs: //p' /etc/apt/sources.list.d/*.sources 2>/dev/null | head -n 1)
t1=$(date +%s)
if [ ! -x "$root/usr/bin/apt-get" ]; then
  echo "== debootstrap bookworm into $root from $mirror"
  rm -rf "$root"
  debootstrap --variant=minbase bookworm "$root" "$mirror" >/dev/null
fi
t2=$(date +%s)
echo "debootstrap: $(( t2 - t1 )) s"
cp "$deb" "$root/tmp/"
mount --bind /proc "$root/proc"
trap 'umount "$root/proc" 2>/dev/null || true' EXIT
chroot "$root" /bin/bash -c "export DEBIAN_FRONTEND=noninteractive; apt-get update -qq && apt-get install -y -qq /tmp/$(basename "$deb") >/dev/null"
t3=$(date +%s)
echo "apt install ./$(basename "$deb") in the chroot: $(( t3 - t2 )) s"
chroot "$root" /bin/bash -ec "cd /tmp; rasor-cli --version; rasor-cli info /usr/share/rasor/scenes/tabletop/default.json >/dev/null
  rasor-cli segment -a cbs -i /usr/share/rasor/scenes/tabletop/default.json -o /tmp/seg.pcd; test -s /tmp/seg.pcd
  rasor-cli segment -a lccp -i /usr/share/rasor/scenes/tabletop/default.json -o /tmp/lccp.pcd; test -s /tmp/lccp.pcd
  rasor-cli segment -a lccp -s supervoxels=pcl -i /usr/share/rasor/scenes/tabletop/default.json -o /tmp/lccp-pcl.pcd; test -s /tmp/lccp-pcl.pcd
  rasor --version; test -f /usr/share/man/man1/rasor-cli.1.gz; test -f /usr/share/man/man1/rasor.1.gz"
echo "package-check: the package installs and segments in a fresh Debian 12 chroot ($(( $(date +%s) - t0 )) s in all)"
