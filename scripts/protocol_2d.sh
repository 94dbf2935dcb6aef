#!/usr/bin/env bash
# The 2D-laser protocol (issue 16, planar mode): the two Radish logs of ../shared/data/mrpt_radish_2d
# (intel, aces; MRPT rawlogs written by carmen2rawlog) with and without their wheel odometry, each
# from several starts, one parameter file; prints one table. There is no ground truth: the wheel
# odometry is the local reference (good over seconds, drifting over minutes), the whole-run map the
# global one.
#
#   scripts/protocol_2d.sh [--bin DIR] [--params FILE] [--out DIR] [--jobs N] [--starts K]
#                          [--only REGEX] [--list]
#
#   --bin DIR      locus-odometry (default build/bin); rawlog-edit (mrpt-apps) from PATH
#   --params FILE  parameters of every run (default params/radish_2d.yaml)
#   --out DIR      outputs (default out/protocol_2d): DIR/<row>/ est.tum, stats.csv, map.ply,
#                  odometry.log, result.tsv; DIR/inputs/ the logs without odometry and the odometry
#                  as TUM (re-used when present); DIR/table.txt the printed table
#   --jobs N       rows in parallel (default 1; results do not depend on it, ms do)
#   --starts K     starts per log and mode: scans 0, N/K, .., (K-1)N/K, each run to the end (default 3)
#   --only REGEX   only the rows whose name matches (grep -E)
#   --list         print the rows and exit
#
# Rows: <log>_<odo|none>_start<k>: `odo` feeds the log's ODOMETRY observations as the motion prior,
# `none` runs on the log after `rawlog-edit --remove-label ODOMETRY` (scan matching alone).
# Columns (est = our trajectory, odo = the log's wheel odometry at the same stamps):
#   under_m / over_m  in windows of 25 scans (5 s on aces' 0.2 s step, ~7.4 s on intel's) where the
#                     odometry moves >= 0.5 m: the translation the estimate lost where it moved
#                     < 0.8x the odometry's distance (sticking in a corridor), and gained where it
#                     moved > 1.2x. The odometry's own jitter against the scans sets the floor:
#                     the `odo` rows' values.
#   slip_%            the share of those windows outside 0.8-1.2x
#   yaw_med           median |yaw change est - odo| over windows of 50 scans, degrees (on intel the
#                     wheel odometry's own yaw drifts ~7 deg per window: meaningful on aces only)
#   path_m, odo_m     path length of the estimate and of the odometry; end_m: |last - first| position
#   cells             points of the whole-run map at 0.1 m (--out-global-map): fewer = sharper for
#                     the same scans, but a map folded onto itself also has few
#   med_ms, max/med   ms_total per scan
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
DATA=${LOCUS_DATA_DIR:-../shared/data}
BIN=build/bin
PARAMS=params/radish_2d.yaml
OUT=out/protocol_2d
JOBS=1
STARTS=3
ONLY=
LIST=0
die() { echo "error: $*" >&2; exit 1; }
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) BIN=${2:?}; shift 2 ;;
    --params) PARAMS=${2:?}; shift 2 ;;
    --out) OUT=${2:?}; shift 2 ;;
    --jobs | -j) JOBS=${2:?}; shift 2 ;;
    --starts) STARTS=${2:?}; shift 2 ;;
    --only) ONLY=${2:?}; shift 2 ;;
    --list) LIST=1; shift ;;
    -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) die "command line: unknown argument '$1' (see the header of $0)" ;;
  esac
done
[[ "$JOBS" =~ ^[1-9][0-9]*$ ]] || die "--jobs: '$JOBS' is not a positive integer"
[[ "$STARTS" =~ ^[1-9][0-9]*$ ]] || die "--starts: '$STARTS' is not a positive integer"
abspath() { case "$1" in /*) echo "$1" ;; *) echo "$ROOT/$1" ;; esac; }
BIN=$(abspath "$BIN"); PARAMS=$(abspath "$PARAMS"); OUT=$(abspath "$OUT"); DATA=$(abspath "$DATA")
SRC=$DATA/mrpt_radish_2d
LOGS=(intel aces)
declare -A SCANS=([intel]=13631 [aces]=7374)  # FLASER observations (SOURCE.md, rawlog-edit --info)

ROWS=()
for log in "${LOGS[@]}"; do
  for mode in odo none; do
    for ((k = 0; k < STARTS; k++)); do ROWS+=("${log}_${mode}_start$((k * SCANS[$log] / STARTS))"); done
  done
done
if [ -n "$ONLY" ]; then
  sel=(); for r in "${ROWS[@]}"; do grep -Eq -- "$ONLY" <<<"$r" && sel+=("$r"); done
  [ ${#sel[@]} -gt 0 ] || die "--only: '$ONLY' matches no row (see --list)"
  ROWS=("${sel[@]}")
fi
if [ $LIST = 1 ]; then printf '%s\n' "${ROWS[@]}"; exit 0; fi
[ -x "$BIN/locus-odometry" ] || die "$BIN/locus-odometry: not found (build it, or --bin DIR)"
command -v rawlog-edit >/dev/null || die "rawlog-edit: not found (apt-get install mrpt-apps)"
[ -f "$PARAMS" ] || die "$PARAMS: parameter file not found"
for log in "${LOGS[@]}"; do [ -f "$SRC/$log.rawlog" ] || die "$SRC/$log.rawlog: not found (set LOCUS_DATA_DIR)"; done

# Inputs: the log without ODOMETRY, and the odometry as TUM (rawlog-edit writes <name>_ODOMETRY.txt
# next to its input: x y phi -> a yaw quaternion).
mkdir -p "$OUT/inputs"
for log in "${LOGS[@]}"; do
  in=$OUT/inputs
  [ -f "$in/${log}_none.rawlog" ] && [ -f "$in/${log}_odo.tum" ] && continue
  tmp=$in/$log.tmp; rm -rf "$tmp"; mkdir -p "$tmp"
  ln -s "$SRC/$log.rawlog" "$tmp/$log.rawlog"
  (cd "$tmp" && rawlog-edit --export-odometry-txt -i "$log.rawlog" >export.log 2>&1) ||
    die "rawlog-edit --export-odometry-txt -i $SRC/$log.rawlog failed (see $tmp/export.log)"
  awk '!/^%/ && NF >= 4 { printf "%s %s %s 0 0 0 %.9f %.9f\n", $1, $2, $3, sin($4 / 2), cos($4 / 2) }' \
    "$tmp/${log}_ODOMETRY.txt" >"$tmp/${log}_odo.tum"
  rawlog-edit --remove-label ODOMETRY -i "$SRC/$log.rawlog" -o "$tmp/${log}_none.rawlog" >"$tmp/remove.log" 2>&1 ||
    die "rawlog-edit --remove-label ODOMETRY -i $SRC/$log.rawlog failed (see $tmp/remove.log)"
  mv "$tmp/${log}_none.rawlog" "$tmp/${log}_odo.tum" "$in/"
  rm -rf "$tmp"
done

# Metrics of one run: est.tum against the odometry TUM (matched by stamp, ms).
metrics() {  # ODO.tum EST.tum -> "under_m over_m slip_% yaw_med path_m odo_m end_m"
  awk 'function wrap(a) { while (a > 3.14159265358979) a -= 6.28318530717959;
                          while (a < -3.14159265358979) a += 6.28318530717959; return a }
       function yaw(qz, qw) { return 2 * atan2(qz, qw) }
       FNR == NR { if (!/^#/ && NF >= 8) { k = sprintf("%.3f", $1); ox[k] = $2; oy[k] = $3; ow[k] = yaw($7, $8) } next }
       !/^#/ && NF >= 8 { k = sprintf("%.3f", $1); if (!(k in ox)) next
         n++; ex[n] = $2; ey[n] = $3; ew[n] = yaw($7, $8); rx[n] = ox[k]; ry[n] = oy[k]; rw[n] = ow[k] }
       END {
         if (n < 2) { print "- - - - - - -"; exit }
         for (i = 2; i <= n; i++) { pe += sqrt((ex[i] - ex[i-1])^2 + (ey[i] - ey[i-1])^2)
                                    po += sqrt((rx[i] - rx[i-1])^2 + (ry[i] - ry[i-1])^2) }
         W = 25
         for (s = 1; s + W <= n; s += W) { e = s + W
           d_o = sqrt((rx[e] - rx[s])^2 + (ry[e] - ry[s])^2); if (d_o < 0.5) continue
           d_e = sqrt((ex[e] - ex[s])^2 + (ey[e] - ey[s])^2); win++
           if (d_e < 0.8 * d_o) { under += d_o - d_e; bad++ } else if (d_e > 1.2 * d_o) { over += d_e - d_o; bad++ } }
         m = 0
         for (s = 1; s + 50 <= n; s += 50) { e = s + 50
           a = wrap((ew[e] - ew[s]) - (rw[e] - rw[s])); y[++m] = (a < 0 ? -a : a) * 57.2957795 }
         for (i = 2; i <= m; i++) { v = y[i]; j = i - 1; while (j >= 1 && y[j] > v) { y[j+1] = y[j]; j-- } y[j+1] = v }
         med = m ? ((m % 2) ? y[(m + 1) / 2] : (y[m / 2] + y[m / 2 + 1]) / 2) : 0
         printf "%.1f %.1f %.1f %.2f %.1f %.1f %.2f\n", under, over, (win ? 100 * bad / win : 0), med, pe, po,
           sqrt((ex[n] - ex[1])^2 + (ey[n] - ey[1])^2) }' "$1" "$2"
}
ms_summary() {  # stats.csv -> "median max/median" of ms_total
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "ms_total") c = i; next } c { print $c }' "$1" | sort -g |
    awk '{ v[++n] = $1 } END { if (!n) { print "- -"; exit }
         med = (n % 2) ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2; printf "%.2f %.2f\n", med, (med > 0 ? v[n] / med : 0) }'
}
run_row() {
  local name=$1 log mode start d rawlog
  IFS=_ read -r log mode start <<<"$name"; start=${start#start}
  d=$OUT/$name; rm -rf "$d"; mkdir -p "$d"
  rawlog=$SRC/$log.rawlog; [ "$mode" = none ] && rawlog=$OUT/inputs/${log}_none.rawlog
  cp "$PARAMS" "$d/params.yaml"
  if ! "$BIN/locus-odometry" --rawlog "$rawlog" --params "$PARAMS" --skip-first-n "$start" \
    --out-tum "$d/est.tum" --out-stats "$d/stats.csv" --out-global-map "$d/map.ply" \
    --global-map-resolution 0.1 --quiet >"$d/odometry.log" 2>&1; then
    printf '%s\tERROR (see %s)\n' "$name" "$d/odometry.log" >"$d/result.tsv"; return 1
  fi
  local posed cells
  posed=$(grep -vc '^#' "$d/est.tum" || true)
  cells=$(grep -a -m1 '^element vertex' "$d/map.ply" | awk '{ print $3 }')
  printf '%s\t%s\t%s\t%s\t%s\n' "$name" "$posed" "$(metrics "$OUT/inputs/${log}_odo.tum" "$d/est.tum")" \
    "$cells" "$(ms_summary "$d/stats.csv")" | tr ' ' '\t' >"$d/result.tsv"
}
run_parallel() {
  local failed=0 running=0 a
  for a in "$@"; do
    (run_row "$a") &
    running=$((running + 1))
    if [ $running -ge "$JOBS" ]; then wait -n || failed=1; running=$((running - 1)); fi
  done
  while [ $running -gt 0 ]; do wait -n || failed=1; running=$((running - 1)); done
  return $failed
}
T0=$(date +%s)
crashed=0
run_parallel "${ROWS[@]}" || crashed=1
{
  echo "2D protocol, $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')$(git diff --quiet 2>/dev/null || echo '+changes'); params $PARAMS; $JOBS job(s)"
  printf '%-20s %6s %8s %7s %6s %7s %7s %7s %6s %7s %7s %7s\n' row posed under_m over_m slip_% yaw_med \
    path_m odo_m end_m cells med_ms max/med
  for r in "${ROWS[@]}"; do
    awk -F'\t' 'NF == 2 { printf "%-20s %s\n", $1, $2; next }
      { printf "%-20s %6s %8s %7s %6s %7s %7s %7s %6s %7s %7s %7s\n", $1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12 }' \
      "$OUT/$r/result.tsv" 2>/dev/null || printf '%-20s no result\n' "$r"
  done
  # Per log and mode: the sums over the starts (the rows share most of their scans: a summary,
  # not independent samples).
  echo
  printf '%-20s %8s %7s %6s %7s %7s\n' "sum over starts" under_m over_m slip_% yaw_med cells
  for log in "${LOGS[@]}"; do for mode in odo none; do
    cat "$OUT/${log}_${mode}"_start*/result.tsv 2>/dev/null | awk -F'\t' -v n="${log}_$mode" 'NF > 2 {
      u += $3; o += $4; s += $5; y += $6; c += $10; k++ }
      END { if (k) printf "%-20s %8.1f %7.1f %6.1f %7.2f %7d\n", n, u, o, s / k, y / k, c }' || true
  done; done
  echo "$(($(date +%s) - T0)) s"
} | tee "$OUT/table.txt"
exit $crashed
