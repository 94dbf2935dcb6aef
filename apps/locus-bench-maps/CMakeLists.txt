# locus-bench-maps: sliding-window local maps on a long replay of real scans (LOCUS 2.0 Table II):
# memory / CPU relative to an unbounded map, per-call times, RSS vs distance, rebuild latency.
get_filename_component(_locus_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
locus_add_app(NAME locus-bench-maps SOURCES main.cpp
  DEPENDS locus::maps locus::io locus::preprocess locus::odometry mrpt::tclap)
target_compile_definitions(locus-bench-maps PRIVATE LOCUS_BENCH_DEFAULT_DATA="${_locus_data}"
  LOCUS_BENCH_DEFAULT_PARAMS="${PROJECT_SOURCE_DIR}/params/default.yaml")
