locus_add_test(NAME test_maps
  SOURCES test_exact_search.cpp test_window.cpp test_ikd_tree.cpp test_voxel_hash.cpp
          test_double_buffered.cpp test_concurrency.cpp test_memory.cpp test_factory.cpp
          test_whole_run_map.cpp test_normal_tilt.cpp
  DEPENDS locus::maps)
