#!/usr/bin/env bash
# Generalization protocol: every shared sequence in several forms and synthetic SubT runs that
# vary world, seed, speed and featureless length, pure lidar and with wheel odometry, all with
# ONE parameter file; prints one table (one row per sequence form x configuration) with the
# issue's targets and PASS/FAIL, then the held-out rows (never to be used for tuning) separately.
#
#   scripts/protocol.sh [--quick] [--sim-length M] [--bin DIR] [--params FILE]
#                       [--odom-params FILE] [--out DIR] [--jobs N] [--only REGEX] [--list]
#                       [--table-only]
#
#   --quick          a small subset for development (< 5 min on a free core; sim length 40 m)
#   --sim-length M   metres driven in every simulator run (default 500, the definition of done)
#   --bin DIR        binaries: locus-odometry, locus-eval, locus-simulate, pointclouds2rawlog
#                    (default build/bin)
#   --params FILE    parameters of every run (default params/default.yaml). Pure-lidar rows use a
#                    copy with priors.use_odometry and priors.use_imu set to false (the file must
#                    contain both keys).
#   --odom-params F  parameters of the "with wheel odometry" simulator rows only (default: the
#                    --params file: one set of defaults for everything). E.g.
#                    params/vlp16_husky.yaml to compare with the tuned Husky file; the table header
#                    says which file each kind of row used.
#   --out DIR        outputs (default out/protocol): DIR/<row>/ holds est.tum, stats.csv,
#                    eval.json (rows with ground truth), odometry.log and result.tsv;
#                    DIR/inputs/ the generated rawlogs and reference trajectories (re-used when
#                    present: delete it after changing pointclouds2rawlog or locus-simulate);
#                    DIR/table.txt the printed table (not rewritten by --table-only).
#   --jobs N         rows run in parallel (default 1). Trajectories and every accuracy number do
#                    not depend on it (each run is deterministic, threads from the params file);
#                    the ms_total latencies are wall-clock and do, so measure latency with -j 1.
#   --only REGEX     only the rows whose name matches (grep -E), e.g. '^balm_' (development)
#   --list           print the rows (name, split, description) and exit
#   --table-only     print the table from the results already in --out (no run; a row without
#                    a result says so), e.g. after an interrupted run
#
# Rows (name: input; alignment / metric; target):
#   balm_start{0,10,30,50}, balm_every2_phase{0,1}, balm_reversed: balm_os0_indoor scans 0-79 from
#     start k / every 2nd scan (both phases) / in reverse order (times and ground truth remapped:
#     t'_i = t_0 + t_79 - t_(79-i)). A folder of symlinks + times file -> pointclouds2rawlog.
#     locus-eval --align origin (the first estimated pose on the reference's pose at that stamp).
#     Target APE RMSE <= 0.05 m (every 2nd scan: <= 0.15 m).
#   balm_every3_phase{0,1,2}, balm_every4_phase{0,1,2,3}, balm_reversed_every3: every 3rd / 4th
#     scan / every 3rd in reverse order, the same way; target the every-2nd one, <= 0.15 m (the
#     issue states none for these rates).
#   udacity_data1_loop, udacity_data2_loop: udacity_kitti_raw_hdl64 data_1 (22 scans) and
#     data_2_first50, forward then backward (0..N-1, N-2..0, 0.1 s apart): the run returns to its
#     start, loop error = |p_end - p_start| / estimated path length. Target <= 0.05 %.
#   static_<sensor>: nebula_static_vlp16_hesai, 5 scans of one static sensor: final pose vs
#     identity (translation). Target <= 5 mm.
#   sim_<world>_s<seed>_v<speed>[_fl<len>]_{lidar,wheel}: locus-simulate --robot husky (3 VLP-16,
#     IMU, wheel odometry) --length M; "lidar": the rawlog's IMU and odometry ignored (pure lidar),
#     "wheel": the odometry and IMU priors as in the params file. sim_spot_*: --robot spot (one
#     VLP-16, kinematic odometry with 2 % slip, no IMU), held-out. _fl<len>: --featureless-length
#     <len> --feature-length 50, tunnel stretches of <len> m without wall boxes from 50 m on,
#     50 m with boxes between them. locus-eval --align origin; APE max as
#     % of the ground-truth distance. Target pure lidar <= 1 %, with wheel odometry <= 0.5 %
#     (the issue states these for tunnels and caves at 500 m; the urban rows use the same).
#   Latency, every row: max ms_total <= 3x that run's median (column max/med; ms_total is wall
#     time, so a loaded machine inflates it: cpu_med / cpu_x, the per-scan CPU time's median and
#     max/median from the stats CSV's cpu_ms, are printed beside it for information).
# Rows marked "held-out" (seeds, speeds and featureless lengths outside the tuning rows) must
# never be used to choose parameters; they are printed again, separately, at the end.
# Exit code: 0 when the table was produced (FAIL rows included), 1 on bad input or a run that
# crashed (its row says ERROR and points to its log).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
DATA=${LOCUS_DATA_DIR:-../shared/data}
BIN=build/bin
PARAMS=params/default.yaml
ODOM_PARAMS=
OUT=out/protocol
JOBS=1
QUICK=0
SIM_LENGTH=
ONLY=
LIST=0
TABLE_ONLY=0
die() { echo "error: $*" >&2; exit 1; }
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) QUICK=1; shift ;;
    --sim-length) SIM_LENGTH=${2:?}; shift 2 ;;
    --bin) BIN=${2:?}; shift 2 ;;
    --params) PARAMS=${2:?}; shift 2 ;;
    --odom-params) ODOM_PARAMS=${2:?}; shift 2 ;;
    --out) OUT=${2:?}; shift 2 ;;
    --jobs | -j) JOBS=${2:?}; shift 2 ;;
    --only) ONLY=${2:?}; shift 2 ;;
    --list) LIST=1; shift ;;
    --table-only) TABLE_ONLY=1; shift ;;
    -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) die "command line: unknown argument '$1' (see the header of $0)" ;;
  esac
done
[ -n "$SIM_LENGTH" ] || { if [ $QUICK = 1 ]; then SIM_LENGTH=40; else SIM_LENGTH=500; fi; }
[[ "$SIM_LENGTH" =~ ^[0-9]+([.][0-9]+)?$ ]] || die "--sim-length: '$SIM_LENGTH' is not a length in metres"
[[ "$JOBS" =~ ^[1-9][0-9]*$ ]] || die "--jobs: '$JOBS' is not a positive integer"
[ -n "$ODOM_PARAMS" ] || ODOM_PARAMS=$PARAMS
abspath() { case "$1" in /*) echo "$1" ;; *) echo "$ROOT/$1" ;; esac; }
BIN=$(abspath "$BIN"); PARAMS=$(abspath "$PARAMS"); ODOM_PARAMS=$(abspath "$ODOM_PARAMS")
OUT=$(abspath "$OUT"); DATA=$(abspath "$DATA")

# ---------------------------------------------------------------------------------------------
# The rows: name | split (tuning|held-out) | kind | input key | description
ROWS=()
row() { ROWS+=("$1|$2|$3|$4|$5"); }
for k in 0 10 30 50; do
  row balm_start$k tuning balm balm_start$k "BALM scans $k-79"
done
row balm_every2_phase0 tuning balm2 balm_every2_phase0 "BALM every 2nd scan, 0,2,..,78"
row balm_every2_phase1 tuning balm2 balm_every2_phase1 "BALM every 2nd scan, 1,3,..,79"
row balm_reversed tuning balm balm_reversed "BALM scans 79..0"
# Added in session 17 (issue-14 note): lower scan rates, the every-2nd target. Every 3rd scan
# (0.67 Hz, turns up to 81 deg) is a tuning form; every 4th (0.5 Hz) and every 3rd reversed were
# run once, to check a recovery change of that session (not kept), and never tuned on.
for k in 0 1 2; do
  row balm_every3_phase$k tuning balm2 balm_every3_phase$k "BALM every 3rd scan from $k"
done
for k in 0 1 2 3; do
  row balm_every4_phase$k held-out balm2 balm_every4_phase$k "BALM every 4th scan from $k"
done
row balm_reversed_every3 held-out balm2 balm_reversed_every3 "BALM scans 79,76,..,1"
row udacity_data1_loop tuning loop udacity_data1_loop "udacity data_1 fwd+bwd (22+21)"
row udacity_data2_loop tuning loop udacity_data2_loop "udacity data_2_first50 fwd+bwd (50+49)"
for s in velodyne_vlp16 hesai_pandar40p hesai_pandarqt64 hesai_pandarxt32m; do
  row static_$s tuning static static_$s "nebula static $s, 5 scans"
done
# Featureless stretches alternate with FEATURE_LENGTH metres with wall boxes (4 per 100 m), the
# first from FEATURE_LENGTH past the start: 50 m puts a stretch in runs as short as 80 m.
FEATURE_LENGTH=50
# Simulator: world seed speed featureless-length split. Tuning: seeds 1-3; held-out: seeds >= 100
# with featureless lengths (45, 60, 40 m) and speeds (1.6, 1 m/s) or combinations not in the
# tuning rows.
SIMS=(
  "tunnel 1 1.25 0 tuning"
  "tunnel 2 0.8 30 tuning"
  "tunnel 3 2 80 tuning"
  "cave 1 1.25 0 tuning"
  "cave 2 2 0 tuning"
  "urban 1 1.25 0 tuning"
  "tunnel 101 1.25 45 held-out"
  "cave 102 0.8 0 held-out"
  "urban 103 2 0 held-out"
  # Added 2026-12-23 (session 10) after the defaults of that day had been chosen, and first run
  # only to report them: untouched by any choice made up to then.
  "tunnel 201 1.6 60 held-out"
  "tunnel 202 1 40 held-out"
  "cave 203 1.6 0 held-out"
  # Added 2026-12-24 (session 19), never used for a choice: the other robot of locus-simulate,
  # Spot (one VLP-16 stamped at its sweep start, kinematic odometry with 2 % slip, no IMU).
  "tunnel 7 1 0 held-out spot"
  "cave 7 1 0 held-out spot"
  "urban 7 1 0 held-out spot"
)
sim_key() {  # world seed speed featureless [robot] -> the input key
  echo "sim_$([ "${5:-husky}" = husky ] || echo "${5}_")${1}_s${2}_v${3}$([ "$4" = 0 ] || echo "_fl$4")"
}
for s in "${SIMS[@]}"; do
  read -r world seed speed fl split robot <<<"$s"
  robot=${robot:-husky}
  key=$(sim_key "$world" "$seed" "$speed" "$fl" "$robot")
  desc="$robot $world seed $seed, $speed m/s$([ "$fl" = 0 ] || echo ", featureless ${fl} m")"
  odo="wheel odometry + IMU"; [ "$robot" = spot ] && odo="kinematic odometry"
  row ${key}_lidar "$split" sim_lidar "$key" "$desc, pure lidar"
  row ${key}_wheel "$split" sim_wheel "$key" "$desc, $odo"
done
if [ $QUICK = 1 ]; then
  QUICK_ROWS='^(balm_start50|balm_every2_phase1|udacity_data1_loop|static_velodyne_vlp16|sim_tunnel_s1_v1.25_(lidar|wheel))$'
  sel=(); for r in "${ROWS[@]}"; do [[ "${r%%|*}" =~ $QUICK_ROWS ]] && sel+=("$r"); done; ROWS=("${sel[@]}")
fi
if [ -n "$ONLY" ]; then
  sel=(); for r in "${ROWS[@]}"; do grep -Eq -- "$ONLY" <<<"${r%%|*}" && sel+=("$r"); done
  [ ${#sel[@]} -gt 0 ] || die "--only: '$ONLY' matches no row (see --list)"
  ROWS=("${sel[@]}")
fi
if [ $LIST = 1 ]; then
  for r in "${ROWS[@]}"; do IFS='|' read -r n sp k key d <<<"$r"; printf '%-32s %-9s %s\n' "$n" "$sp" "$d"; done
  exit 0
fi

for b in locus-odometry locus-eval locus-simulate pointclouds2rawlog; do
  [ -x "$BIN/$b" ] || die "$BIN/$b: not found (build it: cmake --build build --target $b, or --bin DIR)"
done
for p in "$PARAMS" "$ODOM_PARAMS"; do [ -f "$p" ] || die "$p: parameter file not found"; done
for d in balm_os0_indoor/scans udacity_kitti_raw_hdl64/data_1 udacity_kitti_raw_hdl64/data_2_first50 \
  nebula_static_vlp16_hesai; do
  [ -d "$DATA/$d" ] || die "$DATA/$d: not found (set LOCUS_DATA_DIR)"
done
mkdir -p "$OUT/inputs"

# Pure-lidar parameters: the same file with the odometry and IMU priors off.
LIDAR_PARAMS=$OUT/params_pure_lidar.yaml  # not in inputs/: runs may share one inputs folder
for key in use_odometry use_imu; do
  grep -Eq "^[[:space:]]+$key:[[:space:]]*(true|false)" "$PARAMS" ||
    die "$PARAMS: key 'priors.$key' missing: the pure-lidar rows need it to switch the prior off"
done
sed -E 's/^([[:space:]]+)(use_odometry|use_imu):[[:space:]]*(true|false)/\1\2: false/' "$PARAMS" >"$LIDAR_PARAMS"

# ---------------------------------------------------------------------------------------------
# Inputs (phase 1): one rawlog (+ reference) per input key, written to a temporary name and
# renamed when complete, so an interrupted run never leaves a half input that looks finished.
BALM=$DATA/balm_os0_indoor
# make_scan_rawlog KEY FORMAT "IDX..." [SRCDIR]: symlinks in that order + times, then rawlog.
balm_input() {
  local key=$1 dir=$OUT/inputs/$1; shift
  local idx=("$@") tmp=$dir.tmp
  rm -rf "$tmp"; mkdir -p "$tmp/scans"
  mapfile -t times <"$BALM/times.txt"
  local reversed=0; case "$key" in balm_reversed*) reversed=1 ;; esac
  local i=0 n=${#times[@]}
  : >"$tmp/times.txt"; : >"$tmp/gt.tum"
  for j in "${idx[@]}"; do
    ln -s "$BALM/scans/$(printf '%06d' "$j").bin" "$tmp/scans/$(printf '%06d' $i).bin"
    # reversed: t'_i = t_0 + t_(n-1) - t_j (same gaps, increasing); otherwise the real stamp
    awk -v r=$reversed -v t0="${times[0]}" -v tl="${times[n - 1]}" -v tj="${times[j]}" \
      'BEGIN { printf "%.6f\n", r ? t0 + tl - tj : tj }' >>"$tmp/times.txt"
    i=$((i + 1))
  done
  # Reference: the source TUM row of each scan, at the (remapped) stamp of its position.
  for j in "${idx[@]}"; do echo "${times[j]}"; done >"$tmp/source_times.txt"
  awk -v src="$tmp/source_times.txt" -v dst="$tmp/times.txt" '
    !/^#/ && NF >= 8 { pose[sprintf("%.6f", $1)] = $2 " " $3 " " $4 " " $5 " " $6 " " $7 " " $8 }
    END { while ((getline a <src) > 0 && (getline b <dst) > 0) {
            k = sprintf("%.6f", a)
            if (!(k in pose)) { print "no reference pose at " k >"/dev/stderr"; exit 1 }
            print b, pose[k] } }' "$BALM/poses_tum.txt" >"$tmp/gt.tum"
  "$BIN/pointclouds2rawlog" --input "$tmp/scans" --format bin --times "$tmp/times.txt" \
    --label lidar --out "$tmp/in.rawlog" >"$tmp/convert.log" 2>&1 || { cat "$tmp/convert.log" >&2; return 1; }
  rm -rf "$dir"; mv "$tmp" "$dir"
}
loop_input() {
  local key=$1 src=$2 dir=$OUT/inputs/$1 tmp=$OUT/inputs/$1.tmp
  rm -rf "$tmp"; mkdir -p "$tmp/scans"
  mapfile -t files < <(ls "$src" | grep -E '\.pcd$' | sort)
  local n=${#files[@]} i=0 j
  for ((j = 0; j < n; j++)); do ln -s "$src/${files[j]}" "$tmp/scans/$(printf '%06d' $i).pcd"; i=$((i + 1)); done
  for ((j = n - 2; j >= 0; j--)); do ln -s "$src/${files[j]}" "$tmp/scans/$(printf '%06d' $i).pcd"; i=$((i + 1)); done
  "$BIN/pointclouds2rawlog" --input "$tmp/scans" --format pcd --period 0.1 --label lidar \
    --out "$tmp/in.rawlog" >"$tmp/convert.log" 2>&1 || { cat "$tmp/convert.log" >&2; return 1; }
  rm -rf "$dir"; mv "$tmp" "$dir"
}
static_input() {
  local key=$1 src=$2 dir=$OUT/inputs/$1 tmp=$OUT/inputs/$1.tmp
  rm -rf "$tmp"; mkdir -p "$tmp"
  "$BIN/pointclouds2rawlog" --input "$src" --format pcd --label lidar --out "$tmp/in.rawlog" \
    >"$tmp/convert.log" 2>&1 || { cat "$tmp/convert.log" >&2; return 1; }
  rm -rf "$dir"; mv "$tmp" "$dir"
}
sim_input() {  # key world seed speed featureless robot
  local key=$1 dir=$OUT/inputs/$1_L$SIM_LENGTH tmp=$OUT/inputs/$1_L$SIM_LENGTH.tmp
  local fl=()
  [ "$5" = 0 ] || fl=(--featureless-length "$5" --feature-length "$FEATURE_LENGTH")
  rm -rf "$tmp"; mkdir -p "$tmp"
  "$BIN/locus-simulate" --world "$2" --robot "$6" --length "$SIM_LENGTH" --seed "$3" --speed "$4" \
    "${fl[@]}" --quiet --out "$tmp/in.rawlog" --out-gt "$tmp/gt.tum" >"$tmp/simulate.log" 2>&1 ||
    { cat "$tmp/simulate.log" >&2; return 1; }
  rm -rf "$dir"; mv "$tmp" "$dir"
}
input_dir() {  # the folder of an input key
  case "$1" in sim_*) echo "$OUT/inputs/$1_L$SIM_LENGTH" ;; *) echo "$OUT/inputs/$1" ;; esac
}
make_input() {
  local key=$1
  [ -f "$(input_dir "$key")/in.rawlog" ] && return 0
  case "$key" in
    balm_start*) balm_input "$key" $(seq "${key#balm_start}" 79) ;;
    balm_every2_phase0) balm_input "$key" $(seq 0 2 79) ;;
    balm_every2_phase1) balm_input "$key" $(seq 1 2 79) ;;
    balm_every3_phase[0-2]) balm_input "$key" $(seq "${key#balm_every3_phase}" 3 79) ;;
    balm_every4_phase[0-3]) balm_input "$key" $(seq "${key#balm_every4_phase}" 4 79) ;;
    balm_reversed_every3) balm_input "$key" $(seq 79 -3 0) ;;
    balm_reversed) balm_input "$key" $(seq 79 -1 0) ;;
    udacity_data1_loop) loop_input "$key" "$DATA/udacity_kitti_raw_hdl64/data_1" ;;
    udacity_data2_loop) loop_input "$key" "$DATA/udacity_kitti_raw_hdl64/data_2_first50" ;;
    static_*) static_input "$key" "$DATA/nebula_static_vlp16_hesai/${key#static_}" ;;
    sim_*)
      local s w seed sp fl rb
      for s in "${SIMS[@]}"; do
        read -r w seed sp fl _ rb <<<"$s"
        rb=${rb:-husky}
        [ "$key" = "$(sim_key "$w" "$seed" "$sp" "$fl" "$rb")" ] &&
          { sim_input "$key" "$w" "$seed" "$sp" "$fl" "$rb"; return; }
      done
      echo "unknown simulator input $key" >&2; return 1 ;;
    *) echo "unknown input $key" >&2; return 1 ;;
  esac
}

# Runs FN ARG for every ARG with at most $JOBS at a time (forked subshells: they see every
# function and variable); returns 1 if any failed (each writes its own error report).
run_parallel() {
  local fn=$1; shift
  local failed=0 running=0 a
  for a in "$@"; do
    ("$fn" "$a") &
    running=$((running + 1))
    if [ $running -ge "$JOBS" ]; then wait -n || failed=1; running=$((running - 1)); fi
  done
  while [ $running -gt 0 ]; do wait -n || failed=1; running=$((running - 1)); done
  return $failed
}
make_input_task() { make_input "$1" || { echo "error: input $1: generation failed" >&2; return 1; }; }

# ---------------------------------------------------------------------------------------------
# Runs (phase 2): locus-odometry, then the metrics of the row's kind into DIR/<row>/result.tsv:
# scans skipped ape_rmse ape_max ape_pct loop_pct static_mm med p99 max ratio target pass
column_summary() {  # stats.csv COLUMN -> "median p99 max max/median" of that column
  local c
  c=$(head -1 "$1" | awk -F, -v name="$2" '{ for (i = 1; i <= NF; i++) if ($i == name) c = i; print c + 0 }')
  [ "$c" -gt 0 ] || { echo "$1: no $2 column" >&2; return 1; }
  awk -F, -v c="$c" 'NR > 1 { print $c }' "$1" | sort -g | awk '
    { v[++n] = $1 }
    END { if (n == 0) { print "-", "-", "-", "-"; exit }
          med = (n % 2) ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
          p = int(0.99 * n); if (p < 0.99 * n) p++; if (p < 1) p = 1
          printf "%.1f %.1f %.1f %.2f\n", med, v[p], v[n], (med > 0 ? v[n] / med : 0) }'
}
stats_summary() {  # stats.csv -> "scans skipped median p99 max max/median cpu_median cpu_max/median"
  local scans skipped ms cpu
  scans=$(awk 'END { print NR - 1 }' "$1")
  skipped=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "skipped") s = i; next }
                     s && ($s == 1 || $s == "true") { k++ } END { print k + 0 }' "$1")
  ms=$(column_summary "$1" ms_total) || return 1
  cpu=$(column_summary "$1" cpu_ms) || return 1
  read -r cm _ _ cr <<<"$cpu"
  echo "$scans $skipped $ms $cm $cr"
}
json_num() {  # file section key -> the number after "key": inside "section" (first match)
  awk -v sec="\"$2\"" -v key="\"$3\"" '
    index($0, sec) { on = 1 } on && index($0, key) { s = substr($0, index($0, key) + length(key));
      sub(/^[^0-9eE.+-]*/, "", s); match(s, /^[-+0-9.eE]+/); print substr(s, 1, RLENGTH); exit }' "$1"
}
le() {  # VALUE LIMIT -> 1 when VALUE is a number <= LIMIT, else 0
  awk -v v="$1" -v l="$2" 'BEGIN { print ((v ~ /^[-+]?[0-9]+([.][0-9]*)?([eE][-+]?[0-9]+)?$/ && v + 0 <= l + 0) ? 1 : 0) }'
}
run_row() {
  local spec=$1 name split kind key desc
  IFS='|' read -r name split kind key desc <<<"$spec"
  local d=$OUT/$name in
  in=$(input_dir "$key")
  rm -rf "$d"; mkdir -p "$d"
  local params=$PARAMS
  [ "$kind" = sim_lidar ] && params=$LIDAR_PARAMS
  [ "$kind" = sim_wheel ] && params=$ODOM_PARAMS
  cp "$params" "$d/params.yaml"
  if ! "$BIN/locus-odometry" --rawlog "$in/in.rawlog" --params "$params" --out-tum "$d/est.tum" \
    --out-stats "$d/stats.csv" --quiet >"$d/odometry.log" 2>&1; then
    printf '%s\tERROR (see %s)\n' "$name" "$d/odometry.log" >"$d/result.tsv"; return 1
  fi
  local summary; summary=$(stats_summary "$d/stats.csv") ||
    { printf '%s\tERROR (bad %s)\n' "$name" "$d/stats.csv" >"$d/result.tsv"; return 1; }
  read -r scans skipped med p99 max ratio cpumed cpuratio <<<"$summary"
  local rmse=- apemax=- pct=- loop=- static=- target pass=1 acc
  case "$kind" in
    balm | balm2 | sim_lidar | sim_wheel)
      "$BIN/locus-eval" --gt "$in/gt.tum" --est "$d/est.tum" --align origin --json "$d/eval.json" \
        >"$d/eval.log" 2>&1 || { printf '%s\tERROR (see %s)\n' "$name" "$d/eval.log" >"$d/result.tsv"; return 1; }
      rmse=$(printf '%.4f' "$(json_num "$d/eval.json" translation_m rmse)")
      apemax=$(printf '%.4f' "$(json_num "$d/eval.json" translation_m max)")
      local len; len=$(json_num "$d/eval.json" gt_path_length_m gt_path_length_m)
      pct=$(awk -v m="$apemax" -v l="$len" 'BEGIN { printf "%.3f", (l > 0 ? 100 * m / l : 0) }') ;;
  esac
  case "$kind" in
    balm) target="rmse<=0.05m"; acc=$(le "$rmse" 0.05) ;;
    balm2) target="rmse<=0.15m"; acc=$(le "$rmse" 0.15) ;;
    sim_lidar) target="max<=1%"; acc=$(le "$pct" 1.0) ;;
    sim_wheel) target="max<=0.5%"; acc=$(le "$pct" 0.5) ;;
    loop)
      # Loop error: end vs start position over the estimated path length.
      loop=$(awk '!/^#/ && NF >= 8 { n++; if (n == 1) { x0 = $2; y0 = $3; z0 = $4 }
                  else L += sqrt(($2 - px)^2 + ($3 - py)^2 + ($4 - pz)^2); px = $2; py = $3; pz = $4 }
                  END { e = sqrt((px - x0)^2 + (py - y0)^2 + (pz - z0)^2); printf "%.3f", (L > 0 ? 100 * e / L : 0) }' "$d/est.tum")
      target="loop<=0.05%"; acc=$(le "$loop" 0.05) ;;
    static)
      static=$(awk '!/^#/ && NF >= 8 { x = $2; y = $3; z = $4 } END { printf "%.1f", 1000 * sqrt(x * x + y * y + z * z) }' "$d/est.tum")
      target="final<=5mm"; acc=$(le "$static" 5) ;;
  esac
  local lat; lat=$(le "$ratio" 3)
  local verdict=PASS
  if [ "$acc" != 1 ] && [ "$lat" != 1 ]; then verdict="FAIL(acc,lat)"
  elif [ "$acc" != 1 ]; then verdict="FAIL(acc)"
  elif [ "$lat" != 1 ]; then verdict="FAIL(lat)"; fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$split" "$scans" \
    "$skipped" "$rmse" "$apemax" "$pct" "$loop" "$static" "$med" "$p99" "$max" "$ratio" \
    "$target+lat<=3x" "$verdict" "$cpumed" "$cpuratio" >"$d/result.tsv"
}
run_row_task() { run_row "$1"; }

# ---------------------------------------------------------------------------------------------
T0=$(date +%s)
keys=(); for r in "${ROWS[@]}"; do IFS='|' read -r _ _ _ key _ <<<"$r"; keys+=("$key"); done
# Unique, the simulator inputs (the slowest) first.
mapfile -t keys < <(printf '%s\n' "${keys[@]}" | awk '!seen[$0]++' | awk '/^sim_/ { print; next } { rest[++n] = $0 }
                    END { for (i = 1; i <= n; i++) print rest[i] }')
echo "protocol: ${#ROWS[@]} rows, ${#keys[@]} inputs, sim length $SIM_LENGTH m, $JOBS job(s), binaries $BIN" >&2
crashed=0
if [ $TABLE_ONLY = 0 ]; then
  echo "started $(date -u '+%Y-%m-%d %H:%M UTC'), $JOBS job(s), load at start $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo '?'), sim length $SIM_LENGTH m" >"$OUT/run_info.txt"
  run_parallel make_input_task "${keys[@]}" || die "input generation failed (messages above)"
  echo "protocol: inputs ready after $(($(date +%s) - T0)) s; running" >&2
  run_parallel run_row_task "${ROWS[@]}" || crashed=1
fi

if [ $TABLE_ONLY = 1 ]; then NO_RESULT="no result (not run, or still running)"
else NO_RESULT="ERROR (no result: see $OUT/<row>/odometry.log)"; fi
header() {
  printf '%-32s %-8s %5s %4s %8s %8s %6s %7s %7s %7s %7s %7s %7s %7s %7s  %-21s %s\n' \
    row split scans skip rmse_m max_m max_% loop_% stat_mm med_ms p99_ms max_ms max/med cpu_med cpu_x \
    target result
}
fmt_row() {
  awk -F'\t' 'NF == 2 { printf "%-32s %s\n", $1, $2; next }
    { printf "%-32s %-8s %5s %4s %8s %8s %6s %7s %7s %7s %7s %7s %7s %7s %7s  %-21s %s\n",
      $1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, $16, $17, $14, $15 }' "$1"
}
{
  echo "Generalization protocol$([ $TABLE_ONLY = 1 ] && echo ' (table of existing results)'), $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')$(git diff --quiet 2>/dev/null || echo '+changes')"
  echo "binaries $BIN; params $PARAMS (pure-lidar rows: the same with priors.use_odometry/use_imu false); wheel rows: $ODOM_PARAMS"
  echo "sim length $SIM_LENGTH m; alignment: locus-eval --align origin for every row with a reference; latency: wall-clock ms_total"
  echo "run: $(cat "$OUT/run_info.txt" 2>/dev/null || echo 'no run_info.txt'); load at end $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo '?')"
  echo "columns: APE RMSE/max (m), APE max % of distance, loop error %, static final-pose drift (mm), ms_total median/p99/max and max/median, cpu_ms median and max/median (cpu_x)"
  header
  for r in "${ROWS[@]}"; do
    n=${r%%|*}
    if [ -f "$OUT/$n/result.tsv" ]; then fmt_row "$OUT/$n/result.tsv"; else printf '%-32s %s\n' "$n" "$NO_RESULT"; fi
  done
  if printf '%s\n' "${ROWS[@]}" | grep -q '|held-out|'; then
    echo
    echo "Held-out configurations (never to be used for tuning):"
    header
    for r in "${ROWS[@]}"; do
      IFS='|' read -r n sp _ _ d <<<"$r"
      [ "$sp" = held-out ] || continue
      if [ -f "$OUT/$n/result.tsv" ]; then fmt_row "$OUT/$n/result.tsv"; else printf '%-32s %s\n' "$n" "$NO_RESULT"; fi
    done
    for r in "${ROWS[@]}"; do
      IFS='|' read -r n sp _ _ d <<<"$r"
      [ "$sp" = held-out ] && printf '  %-30s %s, %s m\n' "$n" "$d" "$SIM_LENGTH"
    done
  fi
  passed=$(cat "$OUT"/*/result.tsv 2>/dev/null | awk -F'\t' -v list="$(printf '%s\n' "${ROWS[@]}" | cut -d'|' -f1 | tr '\n' ' ')" \
    'BEGIN { split(list, a, " "); for (i in a) want[a[i]] = 1 } ($1 in want) && $15 == "PASS" { p++ } END { print p + 0 }')
  echo "passed $passed of ${#ROWS[@]} rows; $(($(date +%s) - T0)) s"
} | if [ $TABLE_ONLY = 0 ]; then tee "$OUT/table.txt"; else cat; fi
exit $crashed
