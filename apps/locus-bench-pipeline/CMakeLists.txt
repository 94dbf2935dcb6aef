# locus-bench-pipeline: LidarOdometry per-scan latency budget (filter, normals, scan-to-scan,
# scan-to-submap, map update), thread scaling, N_desired curve with APE (LOCUS 2.0 Fig. 6) and the
# adaptive voxel filter count check on every shared dataset folder.
if(NOT TARGET mrpt::tclap)
  find_package(mrpt-tclap REQUIRED)  # header-only TCLAP shipped with MRPT
endif()
get_filename_component(_locus_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
locus_add_app(NAME locus-bench-pipeline SOURCES main.cpp
  DEPENDS locus::odometry locus::eval locus::io locus::preprocess mrpt::tclap)
# BenchCommon.h (statistics, load average) is shared with locus-bench-registration.
target_include_directories(locus-bench-pipeline PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/../locus-bench-registration)
target_compile_definitions(locus-bench-pipeline PRIVATE LOCUS_BENCH_DEFAULT_DATA="${_locus_data}")
