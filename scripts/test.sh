#!/usr/bin/env bash
# Installs missing packages, builds (warnings as errors) and runs the whole GoogleTest suite with ctest.
# Exits non-zero on any failure. Shared real data: $LOCUS_DATA_DIR (default ../shared/data).
#   scripts/test.sh              Release build in build/
#   scripts/test.sh --sanitize   ASan+UBSan build in build-asan/
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
if [ "${1:-}" = "--sanitize" ]; then
  BUILD_DIR=build-asan BUILD_TYPE=RelWithDebInfo scripts/build.sh -DLOCUS_WERROR=ON -DLOCUS_SANITIZE=ON
  export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
  ctest --test-dir build-asan --output-on-failure -j2
else
  scripts/build.sh -DLOCUS_WERROR=ON
  ctest --test-dir build --output-on-failure -j2
fi
