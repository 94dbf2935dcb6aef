locus_add_test(NAME test_io
  SOURCES test_scan_readers.cpp test_scan_readers_real.cpp test_conversions_sequence.cpp
          test_rawlog.cpp test_pointclouds2rawlog.cpp test_action_odometry.cpp
          test_simplemap_spool.cpp
  DEPENDS locus::io)
# The end-to-end tests run the converter binary: build it first.
add_dependencies(test_io pointclouds2rawlog)
