#!/usr/bin/env bash
# Soak run outside ctest (tests/reliability/soak.cpp, app locus-soak): a long run through
# locus::LidarOdometry, sampling the RSS every N scans into a CSV, then reporting the RSS growth
# after the map window has filled (MB per 1000 scans) and whether every scan was processed (exit 2
# if not). Two sources:
#   scripts/soak.sh --synthetic [--sim-seconds S] [--world W] [--robot R] [--sample-every N]
#                   [--params P.yaml] [--lsan | --asan]
#     The simulation library in process: default a Husky (3 VLP-16 + IMU + wheel odometry) in
#     the tunnel world for 3600 s of sensor time = 36 000 lidar cycles at 10 Hz (a 3.6 km
#     tunnel), every observation fed straight into the odometry (params/vlp16_husky.yaml, or
#     vlp16_spot.yaml for --robot spot). ~16 min on one free core (~37 scans/s).
#   scripts/soak.sh [--minutes N] [--sample-every N] [--params P.yaml] [--scans DIR] [--lsan | --asan]
#     Replays the 80 real balm_os0_indoor scans forwards and backwards (strictly increasing
#     timestamps, every step a real motion) for N minutes of wall time (default 60).
#   --lsan: build in build-lsan with LeakSanitizer alone (-fsanitize=leak, LOCUS_LSAN: almost no
#           slowdown), so the same run gives the RSS curve and the leak check at exit
#           (suppressions: tests/reliability/lsan.supp, third-party only, listed in the log).
#           LeakSanitizer keeps every distinct allocation call stack for ever, and its fast
#           frame-pointer unwinder returns junk frames past the first library built without frame
#           pointers (MRPT, Ceres, libstdc++), so with deep stacks almost every stack is new: RSS
#           +6.0 MB per 1000 scans with the default 30 frames, +4.5 with 6, -0.005 with 2, while the
#           live heap stays flat (measured, 3000-6000 scans). The soak records 2 frames
#           (SOAK_LSAN_STACK=2: the allocation site and its caller; the suppressions still match);
#           re-run with SOAK_LSAN_STACK=30 to see the full origin of a reported leak.
#   --asan: build in build-asan (ASan + UBSan + LeakSanitizer; ~5x slower, RSS not meaningful).
# The CSV has the RSS and the live heap (bytes the program holds, from the allocator) per sample.
# Output in out/soak/: soak_<date>.csv (samples) and soak_<date>.log (report + leak report).
# The exit code is locus-soak's: 0 ok, 2 a scan not processed, 23 LeakSanitizer found a leak.
# Data for the replay: $LOCUS_DATA_DIR (../shared/data).
set -euo pipefail
cd "$(dirname "$0")/.."
MINUTES=60
EVERY=50
PARAMS=
DATA=${LOCUS_DATA_DIR:-../shared/data}
SCANS=$DATA/balm_os0_indoor/scans
BUILD_DIR=${BUILD_DIR:-build}
CMAKE_ARGS=(-DCMAKE_BUILD_TYPE=Release)
SYNTHETIC=0
SIM_ARGS=()
ROBOT=husky
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) MINUTES=$2; shift 2 ;;
    --sample-every) EVERY=$2; shift 2 ;;
    --params) PARAMS=$2; shift 2 ;;
    --scans) SCANS=$2; shift 2 ;;
    --synthetic) SYNTHETIC=1; shift ;;
    --sim-seconds | --world | --seed | --speed | --max-scans) SIM_ARGS+=("$1" "$2"); shift 2 ;;
    --robot) ROBOT=$2; shift 2 ;;
    --asan) BUILD_DIR=build-asan; CMAKE_ARGS=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCUS_SANITIZE=ON); shift ;;
    --lsan) BUILD_DIR=build-lsan; CMAKE_ARGS=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCUS_LSAN=ON); shift ;;
    *) echo "error: command line: unknown argument '$1' (see the header of $0)" >&2; exit 1 ;;
  esac
done
if [ -z "$PARAMS" ]; then
  if [ $SYNTHETIC = 1 ]; then PARAMS=params/vlp16_$ROBOT.yaml; else PARAMS=params/default.yaml; fi
fi
if [ $SYNTHETIC = 0 ]; then
  [ -d "$SCANS" ] || { echo "error: $SCANS: scan folder not found (set LOCUS_DATA_DIR)" >&2; exit 1; }
fi
cmake -S . -B "$BUILD_DIR" "${CMAKE_ARGS[@]}" >/dev/null
cmake --build "$BUILD_DIR" --target locus-soak -j"$(nproc)" >/dev/null
mkdir -p out/soak
STEM=out/soak/soak_$(date +%Y%m%d_%H%M%S)
CSV=$STEM.csv
LOG=$STEM.log
export ASAN_OPTIONS=detect_leaks=1
# Suppressed (third-party) leaks are listed in the log so that the report shows what was ignored.
export LSAN_OPTIONS=suppressions=$PWD/tests/reliability/lsan.supp:print_suppressions=1
if [ "$BUILD_DIR" = build-lsan ]; then
  LSAN_OPTIONS+=:malloc_context_size=${SOAK_LSAN_STACK:-2}
fi
if [ $SYNTHETIC = 1 ]; then
  echo "[soak] synthetic $ROBOT run ${SIM_ARGS[*]} with $PARAMS, RSS every $EVERY scans -> $CSV, $LOG"
  cmdline=("$BUILD_DIR/bin/locus-soak" --synthetic --robot "$ROBOT" "${SIM_ARGS[@]}")
else
  echo "[soak] $MINUTES min of $SCANS with $PARAMS, RSS every $EVERY scans -> $CSV, $LOG"
  cmdline=("$BUILD_DIR/bin/locus-soak" --scans "$SCANS" --minutes "$MINUTES")
fi
rc=0
"${cmdline[@]}" --params "$PARAMS" --sample-every "$EVERY" --csv "$CSV" >"$LOG" 2>&1 || rc=$?
cat "$LOG"
case $rc in
  0) echo "[soak] passed" ;;
  2) echo "[soak] FAILED: not every scan was processed" ;;
  23) echo "[soak] FAILED: LeakSanitizer reported leaks (see $LOG)" ;;
  *) echo "[soak] FAILED: exit code $rc" ;;
esac
exit $rc
