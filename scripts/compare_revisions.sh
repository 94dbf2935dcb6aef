#!/usr/bin/env bash
# Builds two revisions and compares what their odometry outputs on the same inputs (issue 13): the
# check that a refactoring or an "equivalent" rewrite changes nothing, or by how much it does.
#   scripts/compare_revisions.sh [--bench] [--jobs N] [--only REGEX] [BASE [HEAD]]
#     BASE  a git revision; default: the merge-base of HEAD with main (= HEAD itself on main)
#     HEAD  a git revision; default: HEAD (the commit checked out here). '.' = this working tree as it
#           is: HEAD plus the uncommitted changes and untracked files (a trial edit before committing)
#     --bench     afterwards, locus-bench-pipeline on udacity HDL-64E data_1 (N_desired 3000, one
#                 thread) for both revisions, interleaved BENCH_ROUNDS times (default 6, one loop
#                 each): medians of the per-scan minimum over the rounds side by side, with the ratio
#     --jobs N    odometry runs in parallel (default: nproc). Outputs do not depend on the load
#     --only RE   only the runs whose name matches the (grep -E) regex, e.g. --only 'udacity|sim_cave'
# Each revision is checked out with `git worktree add --detach` in out/compare/{base,head}/src (kept
# and re-used: an existing worktree is moved to the revision) and built there (Release, no tests,
# only locus-odometry, locus-simulate, pointclouds2rawlog [+ locus-bench-pipeline with --bench];
# through ccache when installed, CCACHE_BASEDIR=out/compare so the two trees share the cache).
# Inputs (out/compare/inputs): every shared data folder the test suite runs, converted with BASE's
# pointclouds2rawlog as the tests read them (10 Hz unless the folder has times), the embedded
# sample, and short locus-simulate runs (Husky and Spot in tunnel / cave / urban, one lidar drop-out,
# Spot spins at 90 deg/s). HEAD's tools convert/simulate the same inputs again: a line 'input NAME'
# says whether its bytes equal BASE's. Both odometries then run on BASE's inputs: each input with
# params/default.yaml and with the params file meant for it (hdl64_driving.yaml on the HDL-64E
# drives, vlp16_husky.yaml / vlp16_spot.yaml on the simulated Husky / Spot), 1 and 2 threads.
# A run is identical when the TUM trajectories are the same bytes (cmp; TUM has 1e-9 m / 1e-9
# resolution), the stats CSVs agree in every non-timing column (all but ms_*, cpu_ms,
# minor_faults and map_points, which counts what the double-buffered map's background thread has not merged yet) and the
# final local maps (--out-map, binary PLY: float bits) are the same bytes. One line per run:
#   NAME  SCANS  identical: yes|no  [max |dp| D m, max rot D deg over the common TUM stamps; what
#   differs: tum / stats (the columns) / map]   (input lines: NAME  SIZE MB  identical: yes|no)
# then `compare: N identical, M different` (exit 1 if M > 0; exit 2 if a build fails). A run that
# fails (non-zero exit) in either revision counts as different. Cost after the builds: ~6 CPU-min
# for both revisions (odometry 290 CPU-s, inputs ~70), i.e. ~4 min on 2 free cores; measured 20 min
# wall at load 13 on 2 shared cores. Builds: ~15 min each from scratch at that load, ~10-60 s with a
# warm ccache and for an incremental change.
# Data: $LOCUS_DATA_DIR (default ../shared/data next to this checkout, else next to the main one);
# missing folders are listed as skipped. Outputs: out/compare/runs/{base,head}/NAME/ (TUM, stats,
# map, log), out/compare/bench/. Remove the worktrees with `git worktree remove out/compare/base/src`.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"

BENCH=0
JOBS=$(nproc)
ONLY=
POS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --bench) BENCH=1 ;;
    --jobs) JOBS=$2; shift ;;
    --only) ONLY=$2; shift ;;
    -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -*) echo "error: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) POS+=("$1") ;;
  esac
  shift
done
[ ${#POS[@]} -le 2 ] || { echo "error: at most two revisions (BASE HEAD)" >&2; exit 2; }
[[ "$JOBS" =~ ^[1-9][0-9]*$ ]] || { echo "error: --jobs: expected a positive integer" >&2; exit 2; }

OUT=${COMPARE_OUT:-$ROOT/out/compare}
if [ -n "${LOCUS_DATA_DIR:-}" ]; then
  DATA=$LOCUS_DATA_DIR
elif [ -d "$ROOT/../shared/data" ]; then
  DATA=$(cd "$ROOT/../shared/data" && pwd)
else  # a linked worktree elsewhere: next to the main checkout
  main_tree=$(dirname "$(cd "$(git rev-parse --git-common-dir)" && pwd)")
  DATA=$main_tree/../shared/data
  [ -d "$DATA" ] && DATA=$(cd "$DATA" && pwd)
fi
[ -d "$DATA" ] || { echo "error: $DATA: no shared data folder (set LOCUS_DATA_DIR)" >&2; exit 2; }

# ---- revisions ------------------------------------------------------------------------------------
resolve() {  # rev -> sha (or '.')
  if [ "$1" = "." ]; then echo .; return; fi
  git rev-parse --verify -q "$1^{commit}" || { echo "error: '$1' is not a revision" >&2; exit 2; }
}
HEAD_REV=${POS[1]:-HEAD}
if [ -n "${POS[0]:-}" ]; then
  BASE_REV=${POS[0]}
else
  mainref=main
  git rev-parse -q --verify main >/dev/null || mainref=origin/main
  BASE_REV=$(git merge-base "$mainref" HEAD)
fi
BASE_SHA=$(resolve "$BASE_REV")
HEAD_SHA=$(resolve "$HEAD_REV")
[ "$BASE_SHA" != "." ] || { echo "error: BASE must be a revision ('.' is for HEAD)" >&2; exit 2; }
describe() {
  if [ "$1" = "." ]; then
    echo "working tree of $ROOT at $(git log -1 --format='%h %s' HEAD | cut -c1-70)" \
      "($(git status --porcelain --untracked-files=no | wc -l) modified files)"
  else
    git log -1 --format='%h %s' "$1" | cut -c1-90
  fi
}
echo "compare: base $BASE_REV = $(describe "$BASE_SHA")"
echo "compare: head $HEAD_REV = $(describe "$HEAD_SHA")"
echo "compare: data $DATA, $JOBS parallel runs, outputs in $OUT"
mkdir -p "$OUT"
T_START=$(date +%s)

# ---- builds ---------------------------------------------------------------------------------------
TARGETS=(locus-odometry locus-simulate pointclouds2rawlog)
[ "$BENCH" = 1 ] && TARGETS+=(locus-bench-pipeline)
LAUNCHER=()
if command -v ccache >/dev/null; then
  LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR=$OUT  # relative paths: base/src and head/src hit the same cache entries
fi
export PATH=/usr/bin:$PATH  # Debian python for the ROS CMake configs (bag2rawlog), as build.sh does

prepare_src() {  # role sha: checks the revision out in $OUT/role/src ('.': HEAD + uncommitted changes)
  local role=$1 sha=$2 src=$OUT/$1/src
  [ "$sha" = "." ] && sha=$(git rev-parse HEAD)
  git worktree prune
  if [ -e "$src/.git" ]; then
    git -C "$src" checkout -q -f --detach "$sha"
    git -C "$src" clean -fdq
  else
    rm -rf "$src"
    git worktree add -q -f --detach "$src" "$sha" >/dev/null
  fi
  if [ "$2" = "." ]; then  # the same tree layout as a revision: ccache and make stay incremental
    if ! git diff --quiet HEAD; then git diff HEAD --binary | git -C "$src" apply; fi
    git ls-files -z --others --exclude-standard | tar --null -T - -cf - | tar -C "$src" -xf -
  fi
}

build() {  # role sha
  local role=$1 sha=$2 src=$OUT/$1/src bdir=$OUT/$1/build t0
  t0=$(date +%s)
  prepare_src "$role" "$sha"
  mkdir -p "$bdir"
  if ! cmake -S "$src" -B "$bdir" -DCMAKE_BUILD_TYPE=Release -DLOCUS_BUILD_TESTS=OFF "${LAUNCHER[@]}" \
    >"$OUT/$role/build.log" 2>&1 ||
    ! cmake --build "$bdir" --target "${TARGETS[@]}" -j"$(nproc)" >>"$OUT/$role/build.log" 2>&1; then
    tail -30 "$OUT/$role/build.log" >&2
    echo "error: $role ($sha) does not build: $OUT/$role/build.log" >&2
    exit 2
  fi
  echo "compare: built $role in $(( $(date +%s) - t0 )) s ($bdir)"
  BUILT_SRC=$src BUILT_BIN=$bdir/bin
}
build base "$BASE_SHA"
BASE_SRC=$BUILT_SRC BASE_BIN=$BUILT_BIN
build head "$HEAD_SHA"
HEAD_SRC=$BUILT_SRC HEAD_BIN=$BUILT_BIN
T_BUILT=$(date +%s)

# ---- inputs -------------------------------------------------------------------------------------
# NAME|KIND|ARGS|PARAMS (KIND conv: pointclouds2rawlog ARGS; sim: locus-simulate ARGS; file: ARGS is
# a rawlog path relative to the source tree). PARAMS: the params/*.yaml files to run it with.
# Lengths of the simulated runs (m) keep each run well under a minute (the tests use 0.3-2 m).
SIM_LEN=${COMPARE_SIM_LENGTH:-20}
INPUTS=(
  "sample_balm30|file|sample/balm_os0_indoor_30.rawlog|default"
  "balm_os0_indoor|conv|--input balm_os0_indoor/scans --format bin --times balm_os0_indoor/times.txt|default"
  "udacity_data_1|conv|--input udacity_kitti_raw_hdl64/data_1 --format pcd|default hdl64_driving"
  "udacity_data_2_first50|conv|--input udacity_kitti_raw_hdl64/data_2_first50 --format pcd|default hdl64_driving"
  "nebula_velodyne_vlp16|conv|--input nebula_static_vlp16_hesai/velodyne_vlp16 --format pcd|default"
  "nebula_hesai_pandarqt64|conv|--input nebula_static_vlp16_hesai/hesai_pandarqt64 --format pcd|default"
  "nebula_hesai_pandarxt32m|conv|--input nebula_static_vlp16_hesai/hesai_pandarxt32m --format pcd|default"
  "nebula_hesai_pandar40p|conv|--input nebula_static_vlp16_hesai/hesai_pandar40p --format pcd|default"
  "ouster_os1_128|conv|--input ouster_os1_128_3frames/decoded_pcd --format pcd|default"
  "kitti00_pair|conv|--input gtsam_points_kitti_newer/kitti_00_pair --format bin3|default hdl64_driving"
  "argoverse2_pair|conv|--input argoverse2_sweep_pair/decoded --format pcd|default"
  "pair_small_gicp|conv|--input registration_pairs/small_gicp --format ply|default"
  "pair_fast_gicp|conv|--input registration_pairs/fast_gicp --format pcd|default"
  "pair_locus_garage|conv|--input registration_pairs/locus_garage --format pcd|default"
  "sim_tunnel_husky|sim|--world tunnel --robot husky --length $SIM_LEN --dropout lidar_front:6:3|default vlp16_husky"
  "sim_cave_husky|sim|--world cave --robot husky --length $SIM_LEN|default vlp16_husky"
  "sim_urban_husky|sim|--world urban --robot husky --length $SIM_LEN|default vlp16_husky"
  "sim_tunnel_spot|sim|--world tunnel --robot spot --length $SIM_LEN|default vlp16_spot"
  "sim_cave_spot|sim|--world cave --robot spot --length $SIM_LEN|default vlp16_spot"
  "sim_urban_spot_spins|sim|--world urban --robot spot --length $SIM_LEN --yaw-rate-deg 90 --spin-every 8|default vlp16_spot"
)
THREADS=(1 2)

selected() {  # input name -> true if one of its runs passes --only
  local name=$1 p t
  [ -z "$ONLY" ] && return 0
  for p in $2; do for t in "${THREADS[@]}"; do
    echo "$name/$p/t$t" | grep -qE -- "$ONLY" && return 0
  done; done
  return 1
}

INDIR=$OUT/inputs
rm -rf "$INDIR" "$OUT/runs"
mkdir -p "$INDIR/base" "$INDIR/head"
make_input() {  # role name kind args -> $INDIR/role/name.rawlog (+ .tum for sim)
  local role=$1 name=$2 kind=$3 args=$4 bin src dst=$INDIR/$1/$2
  bin=$([ "$role" = base ] && echo "$BASE_BIN" || echo "$HEAD_BIN")
  src=$([ "$role" = base ] && echo "$BASE_SRC" || echo "$HEAD_SRC")
  case "$kind" in
    file) cp "$src/$args" "$dst.rawlog" ;;
    conv)  # paths in args are relative to the data folder
      local words=() w
      for w in $args; do
        if [[ "$w" == */* ]]; then words+=("$DATA/$w"); else words+=("$w"); fi
      done
      "$bin/pointclouds2rawlog" "${words[@]}" --out "$dst.rawlog" >"$dst.log" 2>&1 ;;
    sim)
      # shellcheck disable=SC2086
      "$bin/locus-simulate" --quiet $args --out "$dst.rawlog" --out-gt "$dst.tum" >"$dst.log" 2>&1 ;;
  esac
}
run_input() {
  local rc=0
  make_input "$@" || rc=$?
  echo "$rc" >"$INDIR/$1/$2.rc"
}
# Runs "$@" in the background, at most $JOBS at a time.
spawn() {
  while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n || true; done
  "$@" &
}

declare -A SKIP=()
for entry in "${INPUTS[@]}"; do
  IFS='|' read -r name kind args params <<<"$entry"
  selected "$name" "$params" || { SKIP[$name]=filtered; continue; }
  if [ "$kind" = conv ]; then
    read -r _ dir _ <<<"$args"  # --input DIR ...
    [ -d "$DATA/$dir" ] || { SKIP[$name]="missing $DATA/$dir"; continue; }
  fi
  for role in base head; do spawn run_input "$role" "$name" "$kind" "$args"; done
done
wait

# ---- comparison helpers ---------------------------------------------------------------------------
N_SAME=0
N_DIFF=0
verdict() {  # name scans same(yes/no) detail
  printf '%-46s %6s  identical: %-3s %s\n' "$1" "$2" "$3" "$4"
  if [ "$3" = yes ]; then N_SAME=$((N_SAME + 1)); else N_DIFF=$((N_DIFF + 1)); fi
}
# Max position (m) and rotation (deg) difference over the stamps both TUMs have, and the row counts.
tum_diff() {
  awk 'FNR == 1 { f++ } /^#/ { next }
       f == 1 { p[$1] = $2 " " $3 " " $4 " " $5 " " $6 " " $7 " " $8; nb++; next }
       { nh++; if (!($1 in p)) next; split(p[$1], b, " "); n++
         d = sqrt(($2 - b[1])^2 + ($3 - b[2])^2 + ($4 - b[3])^2); if (d > dp) dp = d
         # rotation angle between the quaternions, well conditioned near 0: 4 atan2(|q-p|, |q+p|)
         na = sqrt($5^2 + $6^2 + $7^2 + $8^2); nq = sqrt(b[4]^2 + b[5]^2 + b[6]^2 + b[7]^2)
         sg = ($5 * b[4] + $6 * b[5] + $7 * b[6] + $8 * b[7] < 0) ? -1 : 1; m2 = 0; p2 = 0
         for (i = 5; i <= 8; i++) { u = $i / na; v = sg * b[i - 1] / nq; m2 += (u - v)^2; p2 += (u + v)^2 }
         a = 4 * atan2(sqrt(m2), sqrt(p2)) * 45 / atan2(1, 1); if (a > dr) dr = a }
       END { printf "max |dp| %.3g m, max rot %.3g deg over %d common stamps", dp, dr, n
             if (nb != nh) printf " (base %d poses, head %d)", nb, nh }' "$1" "$2"
}
# Differences in the non-timing columns of two stats CSVs, by header name: all but ms_*, cpu_ms,
# minor_faults (the allocator's state) and map_points (the double-buffered map's size counts the background rebuild's pending points: it
# depends on how far that thread got, measured to differ between two runs of one binary).
stats_diff() {
  awk -F, 'FNR == 1 { f++
             if (f == 1) { for (i = 1; i <= NF; i++) ib[$i] = i; nbc = NF; split($0, hb, ",") }
             else for (i = 1; i <= NF; i++) {
               if (!($i in ib)) { added = added " " $i; continue }
               seen[$i] = 1
               if ($i ~ /^ms_/ || $i == "cpu_ms" || $i == "minor_faults" || $i == "map_points") continue
               k++; cn[k] = $i; cb[k] = ib[$i]; ch[k] = i }
             next }
           f == 1 { row[FNR] = $0; nb = FNR; next }
           { nh = FNR; if (!(FNR in row)) next; split(row[FNR], b, ","); bad = 0
             for (j = 1; j <= k; j++) if (b[cb[j]] != $ch[j]) { d[j]++; bad = 1 }
             rows += bad }
           END { for (i = 1; i <= nbc; i++) if (!(hb[i] in seen)) removed = removed " " hb[i]
                 out = ""
                 if (rows > 0) { out = "stats: " rows " rows differ in"
                   for (j = 1; j <= k; j++) if (d[j]) out = out " " cn[j] }
                 if (nb != nh) out = out (out != "" ? "; " : "") "stats rows " nb - 1 " vs " nh - 1
                 if (added != "") out = out (out != "" ? "; " : "") "columns added:" added
                 if (removed != "") out = out (out != "" ? "; " : "") "columns removed:" removed
                 print out }' "$1" "$2"
}

# ---- inputs: the same bytes from both revisions' tools? -------------------------------------------
echo
echo "== inputs (HEAD's pointclouds2rawlog / locus-simulate / sample vs BASE's)"
declare -A BAD_INPUT=()
for entry in "${INPUTS[@]}"; do
  IFS='|' read -r name kind args params <<<"$entry"
  if [ -n "${SKIP[$name]:-}" ]; then
    [ "${SKIP[$name]}" != filtered ] && echo "input $name: skipped (${SKIP[$name]})"
    continue
  fi
  rb=$(cat "$INDIR/base/$name.rc") rh=$(cat "$INDIR/head/$name.rc")
  if [ "$rb" != 0 ]; then
    BAD_INPUT[$name]=1
    verdict "input $name" - no "BASE failed (exit $rb): $(tail -1 "$INDIR/base/$name.log")"
    continue
  fi
  if [ "$rh" != 0 ]; then
    verdict "input $name" - no "HEAD failed (exit $rh): $(tail -1 "$INDIR/head/$name.log")"
    continue
  fi
  same=yes detail=
  cmp -s "$INDIR/base/$name.rawlog" "$INDIR/head/$name.rawlog" || { same=no; detail="rawlog bytes differ"; }
  if [ "$kind" = sim ] && ! cmp -s "$INDIR/base/$name.tum" "$INDIR/head/$name.tum"; then
    same=no
    detail="${detail:+$detail; }ground truth differs: $(tum_diff "$INDIR/base/$name.tum" "$INDIR/head/$name.tum")"
  fi
  verdict "input $name" "$(($(stat -c %s "$INDIR/base/$name.rawlog") / 1000000)) MB" $same "$detail"
done
T_INPUTS=$(date +%s)

# ---- odometry runs ------------------------------------------------------------------------------
run_odom() {  # role name params threads: locus-odometry of that revision on BASE's input
  local role=$1 name=$2 p=$3 t=$4 bin src d=$OUT/runs/$1/$2/$3/t$4 rc=0
  bin=$([ "$role" = base ] && echo "$BASE_BIN" || echo "$HEAD_BIN")
  src=$([ "$role" = base ] && echo "$BASE_SRC" || echo "$HEAD_SRC")
  mkdir -p "$d"
  "$bin/locus-odometry" --rawlog "$INDIR/base/$name.rawlog" --params "$src/params/$p.yaml" \
    --threads "$t" --quiet --out-tum "$d/traj.tum" --out-stats "$d/stats.csv" \
    --out-map "$d/map.ply" >"$d/log.txt" 2>&1 || rc=$?
  echo "$rc" >"$d/rc"
}
RUNS=()
for entry in "${INPUTS[@]}"; do
  IFS='|' read -r name kind args params <<<"$entry"
  [ -n "${SKIP[$name]:-}" ] || [ -n "${BAD_INPUT[$name]:-}" ] && continue
  for p in $params; do for t in "${THREADS[@]}"; do
    [ -z "$ONLY" ] || echo "$name/$p/t$t" | grep -qE -- "$ONLY" || continue
    RUNS+=("$name|$p|$t|$kind")
  done; done
done
# The long (simulated) runs first, base and head of a run side by side (same load).
for pass in sim other; do
  for r in "${RUNS[@]}"; do
    IFS='|' read -r name p t kind <<<"$r"
    if [ "$pass" = sim ] && [ "$kind" != sim ]; then continue; fi
    if [ "$pass" = other ] && [ "$kind" = sim ]; then continue; fi
    for role in base head; do spawn run_odom "$role" "$name" "$p" "$t"; done
  done
done
wait

echo
echo "== odometry runs (locus-odometry --params params/P.yaml --threads T; name = input/P/tT)"
for r in "${RUNS[@]}"; do
  IFS='|' read -r name p t kind <<<"$r"
  db=$OUT/runs/base/$name/$p/t$t dh=$OUT/runs/head/$name/$p/t$t
  rb=$(cat "$db/rc") rh=$(cat "$dh/rc")
  scans=$(grep -vc '^#' "$dh/traj.tum" || true)
  nbase=$(grep -vc '^#' "$db/traj.tum" || true)
  [ "$scans" = "$nbase" ] || scans="$nbase/$scans"
  if [ "$rb" != 0 ] || [ "$rh" != 0 ]; then
    msg="FAILED:"
    [ "$rb" != 0 ] && msg="$msg base exit $rb ($(tail -1 "$db/log.txt"))"
    [ "$rh" != 0 ] && msg="$msg head exit $rh ($(tail -1 "$dh/log.txt"))"
    verdict "$name/$p/t$t" "$scans" no "$msg"
    continue
  fi
  what=()
  cmp -s "$db/traj.tum" "$dh/traj.tum" || what+=("tum")
  sd=$(stats_diff "$db/stats.csv" "$dh/stats.csv")
  case "$sd" in stats:* | "stats rows"*) what+=("stats") ;; esac
  cmp -s "$db/map.ply" "$dh/map.ply" || what+=("map")
  if [ ${#what[@]} -eq 0 ]; then
    verdict "$name/$p/t$t" "$scans" yes "$sd"
  else
    verdict "$name/$p/t$t" "$scans" no \
      "$(tum_diff "$db/traj.tum" "$dh/traj.tum"); differ: ${what[*]}${sd:+; $sd}"
  fi
done
T_RUNS=$(date +%s)
echo
echo "compare: times: builds $((T_BUILT - T_START)) s, inputs $((T_INPUTS - T_BUILT)) s," \
  "odometry runs $((T_RUNS - T_INPUTS)) s ($(uptime | sed 's/.*load/load/'))"

# ---- benchmark ------------------------------------------------------------------------------------
if [ "$BENCH" = 1 ]; then
  B=$OUT/bench
  rm -rf "$B"
  mkdir -p "$B"
  ROUNDS=${BENCH_ROUNDS:-6}
  flags=(--data "$DATA" --datasets udacity --n-desired 3000 --threads 1 --loops 1 --no-voxel-check)
  if "$BASE_BIN/locus-bench-pipeline" --help 2>&1 | grep -q -- --no-split &&
    "$HEAD_BIN/locus-bench-pipeline" --help 2>&1 | grep -q -- --no-split; then
    flags+=(--no-split)
  fi
  echo
  echo "== bench: locus-bench-pipeline ${flags[*]:2} --params params/default.yaml," \
    "$ROUNDS rounds interleaved ($(uptime | sed 's/.*load/load/'))"
  for r in $(seq 1 "$ROUNDS"); do
    order="base head"
    [ $((r % 2)) = 0 ] && order="head base"
    for role in $order; do
      bin=$([ "$role" = base ] && echo "$BASE_BIN" || echo "$HEAD_BIN")
      src=$([ "$role" = base ] && echo "$BASE_SRC" || echo "$HEAD_SRC")
      "$bin/locus-bench-pipeline" "${flags[@]}" --params "$src/params/default.yaml" \
        --csv "$B/$role-$r.csv" >"$B/$role-$r.log" 2>&1 ||
        { tail -3 "$B/$role-$r.log" >&2; echo "error: bench $role failed" >&2; exit 2; }
    done
  done
  # Median over scans 1.. (scan 0 registers nothing) of the per-scan minimum over the rounds.
  medmin() {  # role column
    awk -F, -v col="$2" 'FNR == 1 { for (i = 1; i <= NF; i++) if ($i == col) c = i; next }
         $5 > 0 { k = $5; if (!(k in m) || $c + 0 < m[k]) m[k] = $c + 0 }
         END { for (k in m) print m[k] }' "$B/$1"-*.csv | sort -g |
      awk '{ v[NR] = $1 } END { if (NR == 0) print "nan"; else if (NR % 2) print v[(NR + 1) / 2];
                               else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
  }
  printf '%-34s %10s %10s %10s\n' "ms per scan (median of min)" base head head/base
  for col in ms_total cpu_ms ms_preprocess ms_scan_to_scan ms_scan_to_map ms_map_update; do
    mb=$(medmin base "$col") mh=$(medmin head "$col")
    printf '%-34s %10.3f %10.3f %10s\n' "$col" "$mb" "$mh" \
      "$(awk -v a="$mb" -v b="$mh" 'BEGIN { if (a > 0) printf "%.3f", b / a; else print "-" }')"
  done
  echo "bench: per-round CSVs and logs in $B ($(uptime | sed 's/.*load/load/'))"
fi

echo
echo "compare: $N_SAME identical, $N_DIFF different"
[ "$N_DIFF" -eq 0 ]
