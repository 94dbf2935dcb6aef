#!/usr/bin/env bash
# Demo: installs missing packages, builds (Release), runs the batch odometry on the embedded real sample
# (30 indoor 64-beam scans, sample/README.md) and prints its accuracy against the sample's reference.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
OUT=${OUT:-out/demo}
mkdir -p "$OUT"
BIN=build/bin
echo "== locus-odometry on sample/balm_os0_indoor_30.rawlog"
"$BIN/locus-odometry" --rawlog sample/balm_os0_indoor_30.rawlog --params params/default.yaml \
  --out-tum "$OUT/trajectory.tum" --out-stats "$OUT/stats.csv" --out-map "$OUT/map.ply" --quiet \
  --report "$OUT/report" --gt sample/balm_os0_indoor_30_gt.tum
echo
echo "== accuracy against the reference trajectory (locus-eval, --align origin)"
"$BIN/locus-eval" --gt sample/balm_os0_indoor_30_gt.tum --est "$OUT/trajectory.tum" --align origin \
  --json "$OUT/eval.json" --plot "$OUT/plots"
echo
echo "== off-screen snapshot of the map (locus-snapshot, perspective view)"
"$BIN/locus-snapshot" --map "$OUT/map.ply" --traj "$OUT/trajectory.tum:estimate" \
  --traj sample/balm_os0_indoor_30_gt.tum:reference --view perspective --size 1280x960 \
  --out "$OUT/snapshot.png"
echo
echo "outputs in $OUT/: trajectory.tum (TUM), stats.csv (per-scan timings), map.ply (local map), eval.json,"
echo "  plots/ (trajectory, APE over time), snapshot.png, report/report.html (self-contained run report)"
