#!/usr/bin/env bash
# Soak run outside ctest: replays the 80 real balm_os0_indoor scans forwards and backwards (strictly
# increasing timestamps, every step a real motion) through locus::LidarOdometry for a given time,
# sampling the RSS every N scans into a CSV, then reports the RSS growth after the map window has
# filled and whether every scan was processed (exit 2 if not).
#   scripts/soak.sh [--minutes N] [--sample-every N] [--params P.yaml] [--scans DIR] [--asan]
#   --asan: build in build-asan (ASan + UBSan) and run with LeakSanitizer (slower: ~5x).
# Default 60 minutes. Samples: out/soak/soak_<date>.csv. Data: $LOCUS_DATA_DIR (../shared/data).
set -euo pipefail
cd "$(dirname "$0")/.."
MINUTES=60
EVERY=50
PARAMS=params/default.yaml
DATA=${LOCUS_DATA_DIR:-../shared/data}
SCANS=$DATA/balm_os0_indoor/scans
BUILD_DIR=${BUILD_DIR:-build}
CMAKE_ARGS=(-DCMAKE_BUILD_TYPE=Release)
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) MINUTES=$2; shift 2 ;;
    --sample-every) EVERY=$2; shift 2 ;;
    --params) PARAMS=$2; shift 2 ;;
    --scans) SCANS=$2; shift 2 ;;
    --asan) BUILD_DIR=build-asan; CMAKE_ARGS=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOCUS_SANITIZE=ON); shift ;;
    *) echo "error: command line: unknown argument '$1' (see the header of $0)" >&2; exit 1 ;;
  esac
done
[ -d "$SCANS" ] || { echo "error: $SCANS: scan folder not found (set LOCUS_DATA_DIR)" >&2; exit 1; }
cmake -S . -B "$BUILD_DIR" "${CMAKE_ARGS[@]}" >/dev/null
cmake --build "$BUILD_DIR" --target locus-soak -j"$(nproc)" >/dev/null
mkdir -p out/soak
CSV=out/soak/soak_$(date +%Y%m%d_%H%M%S).csv
export ASAN_OPTIONS=detect_leaks=1
echo "[soak] $MINUTES min of $SCANS with $PARAMS, RSS every $EVERY scans -> $CSV"
"$BUILD_DIR/bin/locus-soak" --scans "$SCANS" --params "$PARAMS" --minutes "$MINUTES" \
  --sample-every "$EVERY" --csv "$CSV"
