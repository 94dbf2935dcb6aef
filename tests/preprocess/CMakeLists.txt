locus_add_test(NAME test_preprocess
  SOURCES test_range_filter.cpp test_voxel_filter.cpp test_normals.cpp test_observation_processor.cpp
          test_multi_lidar.cpp test_rotating_scan.cpp
  DEPENDS locus::preprocess)

# Timing printout on real scans (not a test): build/bin/bench_preprocess [data_dir]
add_executable(bench_preprocess bench_preprocess.cpp)
target_link_libraries(bench_preprocess PRIVATE locus::preprocess locus_test_support locus_warnings GTest::gtest)
