#!/usr/bin/env bash
# Installs the Debian 12 packages RASOR needs; quiet and fast when everything is present.
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build ccache lld pkg-config
  libpcl-dev libvtk9-dev libeigen3-dev libopenni2-dev
  qt6-base-dev qt6-base-dev-tools libqt6opengl6-dev qt6-charts-dev qt6-svg-dev
  nlohmann-json3-dev libcli11-dev libspectra-dev libsqlite3-dev libtbb-dev libpng-dev liblzf-dev
  libopencv-ml-dev libxgboost-dev
  xvfb xauth libgl1-mesa-dri libglx-mesa0 fonts-dejavu-core
  help2man dpkg-dev file libopenmpi-dev openmpi-bin
)
# `install-deps.sh fuzz` (make fuzz) adds clang with libFuzzer and clang's OpenMP runtime.
if [ "${1:-}" = "fuzz" ]; then
  PKGS+=(clang libfuzzer-14-dev libomp-14-dev)
fi
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
