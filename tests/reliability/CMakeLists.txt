# Reliability: bad files, bad params, bad scans inside a good run, interrupted runs, disk full.
locus_add_test(NAME test_reliability
  SOURCES test_bad_files.cpp test_bad_params.cpp test_bad_scans.cpp test_interruption.cpp
          test_fuzz_regressions.cpp
  DEPENDS locus::odometry locus::io locus::viz)
target_include_directories(test_reliability PRIVATE ${PROJECT_SOURCE_DIR}/tests/registration)
add_dependencies(test_reliability locus-odometry)

# Soak run (not a test: scripts/soak.sh runs it): synthetic data in process or replayed scans.
add_executable(locus-soak soak.cpp)
target_link_libraries(locus-soak PRIVATE locus::odometry locus::io locus::simulation mrpt::tclap
  locus_warnings)
