#!/usr/bin/env bash
# Regenerates the embedded sample (sample/balm_os0_indoor_30.rawlog + _gt.tum) from the shared data:
# the first 30 scans of balm_os0_indoor, every 4th point kept (intensity kept), real timestamps
# and the reference trajectory as TUM with the same timestamps.
#   LOCUS_DATA_DIR       data folder (default: ../shared/data next to the repository)
#   POINTCLOUDS2RAWLOG   the converter (default: the first build*/bin/pointclouds2rawlog found)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(dirname "$here")"
data="${LOCUS_DATA_DIR:-$repo/../shared/data}"
src="$data/balm_os0_indoor"
tool="${POINTCLOUDS2RAWLOG:-}"
if [ -z "$tool" ]; then
  for b in "$repo"/build*/bin/pointclouds2rawlog; do
    if [ -x "$b" ]; then tool="$b"; break; fi
  done
fi
if [ -z "$tool" ] || [ ! -x "$tool" ]; then
  echo "error: pointclouds2rawlog not found (build it, or set POINTCLOUDS2RAWLOG)" >&2
  exit 1
fi
if [ ! -d "$src/scans" ]; then
  echo "error: $src/scans: not found (set LOCUS_DATA_DIR)" >&2
  exit 1
fi
"$tool" --input "$src/scans" --format bin --times "$src/times.txt" \
  --poses-kitti "$src/poses_kitti.txt" --max-scans 30 --decimate 4 --label lidar \
  --out "$here/balm_os0_indoor_30.rawlog" --out-gt "$here/balm_os0_indoor_30_gt.tum"
