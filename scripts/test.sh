#!/usr/bin/env bash
# Installs missing packages, builds (warnings as errors) and runs the whole GoogleTest suite with ctest.
# Exits non-zero on any failure. Shared real data: $LOCUS_DATA_DIR (default ../shared/data).
#   scripts/test.sh              Release build in build/
#   scripts/test.sh --sanitize   ASan+UBSan (+ LeakSanitizer) build in build-asan/, the whole suite
#                                (measured here: 85 min build + run at load 4-6, tests 16 min of it)
#   scripts/test.sh --sanitize-ci  the CI step: the same build dir and options, but only the unit
#                                test programs (and the apps they run):
#                                  test_common test_io test_eval test_preprocess test_registration
#                                  test_maps test_odometry test_reliability test_simulation
#                                minus the long real-data and synthetic-run integration tests
#                                (ctest -E "$ASAN_CI_EXCLUDE"): RealSequence.* (real sequences
#                                through the odometry), RealPairs.*, IoRealData.* (every scan folder
#                                of ../shared/data), Simulator.* and LocusSimulate.* (whole
#                                simulated runs). Not built, so also left out (and excluded by
#                                name): test_bag (Bag*: ROS bag conversion), test_viz + test_viewer
#                                (Viz*: rendering, Xvfb) and PackageConfig (install + external
#                                consumer build). CI time: see .ci/run.
#   scripts/test.sh --tsan       ThreadSanitizer build in build-tsan/ of the map, thread-pool,
#                                registration and determinism tests (ctest -R 'Map|Thread|Registration|Determin')
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
ASAN_CI_TESTS=(test_common test_io test_eval test_preprocess test_registration test_maps test_odometry
  test_reliability test_simulation test_interop)
ASAN_CI_EXCLUDE='^RealSequence\.|^RealPairs\.|^IoRealData\.|^Simulator\.|^LocusSimulate\.'
# (a simulated run through the apps: 110 s under ASan, 17 s plain)
ASAN_CI_EXCLUDE+='|^RotatingScanFromVelodyne\.OdometryOn'
ASAN_CI_EXCLUDE+='|^Bag|^Viz|^PackageConfig\.|_NOT_BUILT$'
if [ "${1:-}" = "--sanitize" ] || [ "${1:-}" = "--sanitize-ci" ]; then
  export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
  export LSAN_OPTIONS=suppressions=$PWD/tests/reliability/lsan.supp:print_suppressions=0  # third-party leaks only
  if [ "$1" = "--sanitize" ]; then
    BUILD_DIR=build-asan BUILD_TYPE=RelWithDebInfo scripts/build.sh -DLOCUS_WERROR=ON -DLOCUS_SANITIZE=ON
    ctest --test-dir build-asan --output-on-failure -j2
  else
    export PATH=/usr/bin:$PATH  # as scripts/build.sh: Debian python3 for the ROS packages at configure
    cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCUS_WERROR=ON \
      -DLOCUS_SANITIZE=ON >/dev/null
    cmake --build build-asan --target "${ASAN_CI_TESTS[@]}" -j"$(nproc)"
    ctest --test-dir build-asan -E "$ASAN_CI_EXCLUDE" --output-on-failure -j2
  fi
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
