#!/usr/bin/env bash
# Performance benchmarks (issue "Performance"): installs the benchmark-only peers (PCL, Open3D:
# Debian libpcl-dev, libopen3d-dev, when the archive has them), builds the two benchmark programs
# in build-bench/ (Release, -DLOCUS_BENCH_PEERS=ON; the library itself never links the peers) and
# runs them on the shared real data, printing their tables (also saved in $OUT).
#   scripts/bench.sh                 everything: 3-5 min of benchmarks on 2 loaded cores (+ ~7 min
#                                    for the first build of build-bench/)
#   BENCH_REPS=15 BENCH_LOOPS=5 BENCH_THREADS=1,2 scripts/bench.sh   (the defaults; pipeline timings are
#                                    the per-scan minimum over BENCH_LOOPS runs of each sequence)
# Data: $LOCUS_DATA_DIR (default ../shared/data). Timings on a shared machine are noisy: every
# table carries the 1-minute load average, the registration table interleaves the methods, and the
# CPU-time columns are robust to load.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh

# Benchmark-only peers (optional: without them the programs time ours alone).
peers=()
for p in libpcl-dev libopen3d-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" && continue
  peers+=("$p")
done
if [ ${#peers[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  for p in "${peers[@]}"; do
    cand=$(apt-cache policy "$p" 2>/dev/null | sed -n 's/^ *Candidate: *//p')
    if [ -z "$cand" ] || [ "$cand" = "(none)" ]; then
      echo "[bench] $p is not in the package archive: its rows are skipped"
      continue
    fi
    echo "[bench] installing $p $cand"
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "$p" >/dev/null
  done
fi

BUILD_DIR=${BUILD_DIR:-build-bench}
OUT=${OUT:-out/bench}
DATA=${LOCUS_DATA_DIR:-$(cd .. && pwd)/shared/data}
mkdir -p "$OUT"
export PATH=/usr/bin:$PATH  # Debian python for ROS CMake configs (bag2rawlog), as build.sh does
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DLOCUS_BENCH_PEERS=ON -DLOCUS_BUILD_TESTS=OFF \
  >"$OUT/configure.log"
grep "locus-bench" "$OUT/configure.log" || true
cmake --build "$BUILD_DIR" --target locus-bench-registration locus-bench-pipeline -j"$(nproc)" \
  >"$OUT/build.log"
BIN=$BUILD_DIR/bin

# Idle OpenMP workers (Open3D) sleep instead of spinning: spinning workers would steal the CPU of
# whatever runs next on a loaded machine (measured here: our 2-thread runs up to 4x slower right after
# Open3D, and Open3D's own 2-thread runs 2-5x slower). Override with OMP_WAIT_POLICY=ACTIVE.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
echo
echo "== locus-bench-registration   ($(uptime | sed 's/.*load/load/'))"
"$BIN/locus-bench-registration" --data "$DATA" --params params/default.yaml \
  --reps "${BENCH_REPS:-15}" --threads "${BENCH_THREADS:-1,2}" | tee "$OUT/registration.txt"

echo
echo "== locus-bench-pipeline   ($(uptime | sed 's/.*load/load/'))"
"$BIN/locus-bench-pipeline" --data "$DATA" --params params/default.yaml \
  --threads "${BENCH_THREADS:-1,2}" --loops "${BENCH_LOOPS:-5}" \
  --csv "$OUT/pipeline_scans.csv" | tee "$OUT/pipeline.txt"
# Allocator independence (issue 15): the same HDL-64E run under glibc's default allocator and with
# its mmap threshold and trim disabled (what a fair comparison with a peer that frees large blocks
# every scan needs); both figures and the steady-state page faults per scan.
for alloc in default no-trim; do
  echo
  echo "== locus-bench-pipeline, HDL-64E 1 thread N_desired 3000, allocator: $alloc   ($(uptime | sed 's/.*load/load/'))"
  tun=""
  [ "$alloc" = no-trim ] && tun="glibc.malloc.mmap_threshold=2147483647:glibc.malloc.trim_threshold=4294967295"
  GLIBC_TUNABLES=$tun "$BIN/locus-bench-pipeline" --data "$DATA" --params params/default.yaml \
    --threads 1 --n-desired 3000 --datasets udacity --loops "${BENCH_LOOPS:-5}" --no-voxel-check \
    --no-split | sed -n '/== target/,$p' | tee "$OUT/pipeline_alloc_$alloc.txt"
done

echo
echo "tables in $OUT/ (registration.txt, pipeline.txt, pipeline_scans.csv, pipeline_alloc_*.txt); $(uptime | sed 's/.*load/load/')"
