locus_add_test(NAME test_common SOURCES test_yaml_params.cpp test_yaml_duplicates.cpp test_trajectory.cpp
          test_point_cloud.cpp test_enum_names.cpp test_statistics.cpp
  DEPENDS locus::common)
