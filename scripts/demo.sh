#!/usr/bin/env bash
# Demo: installs missing packages, builds ONLY the three programs it runs (Release; the test suite
# is scripts/test.sh), runs the batch odometry on the embedded real sample (30 indoor 128-beam
# scans, sample/README.md), prints its accuracy against the sample's reference and renders the
# whole run's map with both trajectories. With the shared data present (LOCUS_DATA_DIR, default
# ../shared/data) it also maps a whole building from a real 2D-laser log (ACES, Radish) without
# its wheel odometry.
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$SECONDS
scripts/install_deps.sh --demo
export PATH=/usr/bin:$PATH  # Debian python3 for the optional ROS packages at configure time
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLOCUS_BUILD_TESTS=OFF >/dev/null
cmake --build build -j"$(nproc)" --target locus-odometry locus-eval locus-snapshot
echo "== built in $((SECONDS - t0)) s"
OUT=${OUT:-out/demo}
mkdir -p "$OUT"
BIN=build/bin
echo "== locus-odometry on sample/balm_os0_indoor_30.rawlog"
"$BIN/locus-odometry" --rawlog sample/balm_os0_indoor_30.rawlog --params params/default.yaml \
  --out-tum "$OUT/trajectory.tum" --out-stats "$OUT/stats.csv" --out-map "$OUT/map.ply" \
  --out-global-map "$OUT/global_map.ply" --out-simplemap "$OUT/keyframes.simplemap" \
  --out-rawlog "$OUT/with_poses.rawlog" --quiet \
  --report "$OUT/report" --gt sample/balm_os0_indoor_30_gt.tum
echo
echo "== accuracy against the reference trajectory (locus-eval, --align origin)"
"$BIN/locus-eval" --gt sample/balm_os0_indoor_30_gt.tum --est "$OUT/trajectory.tum" --align origin \
  --json "$OUT/eval.json" --plot "$OUT/plots"
echo
echo "== off-screen snapshot of the whole run's map (locus-snapshot, perspective view)"
"$BIN/locus-snapshot" --map "$OUT/global_map.ply" --traj "$OUT/trajectory.tum:estimate" \
  --traj sample/balm_os0_indoor_30_gt.tum:reference --view perspective --size 1280x960 \
  --out "$OUT/snapshot.png"
DATA=${LOCUS_DATA_DIR:-../shared/data}
if [ -f "$DATA/mrpt_radish_2d/aces.rawlog" ]; then
  echo
  echo "== a whole building from a 2D laser: ACES (Radish), its wheel odometry removed"
  rawlog-edit --remove-label ODOMETRY -i "$DATA/mrpt_radish_2d/aces.rawlog" \
    -o "$OUT/aces_no_odometry.rawlog" >/dev/null 2>&1
  "$BIN/locus-odometry" --rawlog "$OUT/aces_no_odometry.rawlog" --params params/radish_2d.yaml \
    --out-tum "$OUT/aces.tum" --out-global-map "$OUT/aces_map.ply" --global-map-resolution 0.1 \
    --quiet
  "$BIN/locus-snapshot" --map "$OUT/aces_map.ply" --traj "$OUT/aces.tum:locus" --view top \
    --size 1280x960 --out "$OUT/aces.png"
fi
echo
echo "outputs in $OUT/: trajectory.tum (TUM), stats.csv (per-scan timings), map.ply (last local map),"
echo "  global_map.ply (the whole run), keyframes.simplemap (MRPT: observations2map reads it),"
echo "  with_poses.rawlog (input + CObservationRobotPose), eval.json, plots/, snapshot.png,"
echo "  report/report.html (self-contained run report)$( [ -f "$OUT/aces.png" ] && echo ", aces.png")"
echo "== demo done in $((SECONDS - t0)) s"
