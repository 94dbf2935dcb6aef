# mrpt::slam only for the side-by-side with MRPT's own CICP.
find_package(MRPT 2.5 REQUIRED COMPONENTS slam)
locus_add_test(NAME test_interop
  SOURCES test_points_map_icp.cpp test_local_map_views.cpp
  DEPENDS locus::interop locus::io mrpt::slam)
