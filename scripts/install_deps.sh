#!/usr/bin/env bash
# Installs the Debian 12 packages this project needs (only the missing ones). Run as root.
# --demo installs only what scripts/demo.sh needs (build, MRPT + rawlog-edit, EGL off-screen rendering;
# no test, sanitizer, X11 or ROS packages).
set -euo pipefail
if [ "${1:-}" = "--demo" ]; then
  PKGS=(build-essential cmake pkg-config libmrpt-dev mrpt-apps libyaml-dev libceres-dev libnanoflann-dev
        libeigen3-dev zlib1g-dev libegl-mesa0 libgl1-mesa-dri libegl-dev libopengl-dev)
else
PKGS=(build-essential cmake git pkg-config libmrpt-dev mrpt-apps libyaml-dev libceres-dev libnanoflann-dev
      libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev zlib1g-dev
      libegl-mesa0 libgl1-mesa-dri xvfb xauth x11-apps libegl-dev libopengl-dev xdotool
      librosbag-storage-dev libroscpp-core-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev
      libtf2-msgs-dev libstd-msgs-dev python3-rosbag python3-sensor-msgs python3-nav-msgs
      python3-geometry-msgs python3-tf2-msgs python3-std-msgs
      clang-16 libclang-rt-16-dev)
fi
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[install_deps] installing: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
