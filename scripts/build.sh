#!/usr/bin/env bash
# Configures and builds (Release) into build/, binaries in build/bin/. Extra args go to cmake configure.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
# Debian ROS packages (bag2rawlog) run Debian python3 at configure time: /usr/bin first.
export PATH=/usr/bin:$PATH
# Tests ON explicitly: scripts/demo.sh configures build/ without them, and CMake would keep that.
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} -DLOCUS_BUILD_TESTS=ON "$@" >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
