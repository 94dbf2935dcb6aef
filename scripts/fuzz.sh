#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) into build-fuzz/ and runs each one for a
# bounded time on its committed seed corpus (tests/fuzz/corpus/<name>/, read only) plus a work
# corpus in build-fuzz/fuzz-corpus/<name>/. Exits non-zero when a target crashes; the crashing
# input is kept in build-fuzz/fuzz-artifacts/ (turn it into a test in tests/reliability).
#   scripts/fuzz.sh [fuzz_target ...]      default: all five
#   FUZZ_SECONDS=60 (per target), FUZZ_CXX=clang++-16
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh  # clang-16 + libclang-rt-16-dev (libFuzzer)
# clang 16: clang 14 rejects lambdas capturing structured bindings (C++20, accepted by GCC).
CC=${FUZZ_CC:-clang-16}
CXX=${FUZZ_CXX:-clang++-16}
BUILD_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
SECONDS_EACH=${FUZZ_SECONDS:-60}
TARGETS=(fuzz_kitti_bin fuzz_pcd fuzz_ply fuzz_rawlog fuzz_params)
[ $# -gt 0 ] && TARGETS=("$@")
FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -Wno-unknown-warning-option"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER="$CC" -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_CXX_FLAGS="$FLAGS" \
  -DLOCUS_FUZZ=ON -DLOCUS_TEST_DIRS=fuzz >/dev/null
cmake --build "$BUILD_DIR" --target "${TARGETS[@]}" -j"$(nproc)" >/dev/null

export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
export LSAN_OPTIONS=suppressions=$PWD/tests/reliability/lsan.supp:print_suppressions=0
[ -x /usr/bin/llvm-symbolizer ] && export ASAN_SYMBOLIZER_PATH=/usr/bin/llvm-symbolizer
failed=()
for t in "${TARGETS[@]}"; do
  name=${t#fuzz_}
  seeds=tests/fuzz/corpus/$name
  work=$BUILD_DIR/fuzz-corpus/$name
  arts=$BUILD_DIR/fuzz-artifacts
  log=$BUILD_DIR/fuzz-logs/$t.log
  mkdir -p "$work" "$arts" "$(dirname "$log")"
  start=$(date +%s)
  extra=()
  # MRPT's CArchive allocates whatever length a corrupted rawlog claims (strings up to 4 GB,
  # vectors more) before the read fails: out-of-memory there is a known MRPT limitation
  # (tests/reliability/fuzz_regressions/rawlog/), so the rawlog target runs in fork mode and
  # only counts such inputs (and slow ones); crashes and sanitizer reports still fail.
  [ "$t" = fuzz_rawlog ] && extra=(-fork=1 -ignore_ooms=1 -ignore_timeouts=1 -ignore_crashes=0)
  # The same limitation with an absurd length (a CImage of 0xabe3bf54bf8e07cc bytes through
  # cv::Mat::create): above ASan's 1 TB maximum it aborts as allocation-size-too-big before
  # libFuzzer's malloc limit can count it as out-of-memory. Without ASan, malloc returns null for
  # such a size and OpenCV throws, which the reader reports as a bad file; allocator_may_return_null
  # gives the fuzzer that behaviour (every other sanitizer report still fails).
  asan=$ASAN_OPTIONS
  [ "$t" = fuzz_rawlog ] && asan="$ASAN_OPTIONS:allocator_may_return_null=1"
  # A hard wall-clock bound (the time budget plus 2 min for the last inputs and the final
  # merge): a target stuck where libFuzzer's own limits cannot end it must not hold CI up. Fork
  # mode does not always obey -max_total_time (google/sanitizers#1127, open); a CI run timed out
  # at 5400 s inside fuzz_rawlog. `timeout` signals the whole process group, the fork
  # mode's child jobs included. Exit 124/137: the bound was hit, reported as such below.
  rc=0
  ASAN_OPTIONS=$asan timeout --kill-after=15 $((SECONDS_EACH + 120)) \
    "$BUILD_DIR/bin/$t" -max_total_time="$SECONDS_EACH" -timeout=30 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$arts/$t-" "${extra[@]}" \
    "$work" "$seeds" >"$log" 2>&1 || rc=$?
  status=ok
  [ "$rc" -ne 0 ] && status=FAILED
  if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
    echo "[fuzz] $t: still running $((SECONDS_EACH + 120)) s after it started (its budget: $SECONDS_EACH s): stopped"
    tail -5 "$log" | sed 's/^/[fuzz]   /'
  fi
  if [ "$t" = fuzz_rawlog ]; then
    # Fork mode: judged by its last "oom/timeout/crash: O/T/C" line (the exit code also reflects
    # the job stopped at the time limit).
    otc=$(grep -o 'oom/timeout/crash: [0-9]*/[0-9]*/[0-9]*' "$log" | tail -1 | grep -o '[0-9]*/[0-9]*/[0-9]*' || echo "?/1/1")
    [ "${otc##*/}" = "0" ] && status=ok || status=FAILED
    # The parent may stop on a child's crash before printing its counters again: a crash input
    # written during this run fails the target whatever the last counter line said.
    grep -q "Test unit written to .*crash-" "$log" && status=FAILED
    [ "${otc%%/*}" != "0" ] && echo "[fuzz] $t: ${otc%%/*} out-of-memory, $(echo "$otc" | cut -d/ -f2) slow inputs inside MRPT deserialization (known limitation, not failing)"
  fi
  [ "$status" = FAILED ] && failed+=("$t")
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo "?")
  echo "[fuzz] $t: $status, $runs runs in $(($(date +%s) - start)) s, coverage $cov, corpus $(ls "$work" | wc -l) + $(ls "$seeds" | wc -l) seeds"
  if [ "$status" = FAILED ]; then
    grep -E "ERROR|SUMMARY|Test unit written|#[0-9]+ 0x" "$log" | head -25 | sed 's/^/[fuzz]   /'
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "[fuzz] crashes in: ${failed[*]} (inputs in $BUILD_DIR/fuzz-artifacts/, logs in $BUILD_DIR/fuzz-logs/)"
  echo "fuzz: $((${#TARGETS[@]} - ${#failed[@]})) passed, ${#failed[@]} failed"
  exit 1
fi
echo "fuzz: ${#TARGETS[@]} passed, 0 failed"
