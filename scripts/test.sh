#!/usr/bin/env bash
# Installs missing packages, builds (warnings as errors) and runs the whole GoogleTest suite with ctest.
# Exits non-zero on any failure. Shared real data: $LOCUS_DATA_DIR (default ../shared/data).
#   scripts/test.sh              Release build in build/
#   scripts/test.sh --sanitize   ASan+UBSan build in build-asan/
#   scripts/test.sh --tsan       ThreadSanitizer build in build-tsan/ of the map, thread-pool,
#                                registration and determinism tests (ctest -R 'Map|Thread|Registration|Determin')
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
if [ "${1:-}" = "--sanitize" ]; then
  BUILD_DIR=build-asan BUILD_TYPE=RelWithDebInfo scripts/build.sh -DLOCUS_WERROR=ON -DLOCUS_SANITIZE=ON
  export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
  export LSAN_OPTIONS=suppressions=$PWD/tests/reliability/lsan.supp:print_suppressions=0  # third-party leaks only
  ctest --test-dir build-asan --output-on-failure -j2
elif [ "${1:-}" = "--tsan" ]; then
  cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCUS_WERROR=ON \
    -DLOCUS_TSAN=ON >/dev/null
  # Only the test programs that hold such tests (and what they need), not the whole tree.
  available=$(cmake --build build-tsan --target help | sed -n 's/^\.\.\. //p')
  targets=()
  for t in test_common test_maps test_registration test_preprocess test_odometry; do
    grep -qx "$t" <<<"$available" && targets+=("$t")
  done
  cmake --build build-tsan --target "${targets[@]}" -j"$(nproc)"
  export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1"
  ctest --test-dir build-tsan -R 'Map|Thread|Registration|Determin' --output-on-failure -j2
else
  scripts/build.sh -DLOCUS_WERROR=ON
  ctest --test-dir build --output-on-failure -j2
fi
