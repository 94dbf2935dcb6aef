locus_add_test(NAME test_viz
  SOURCES test_snapshot.cpp test_plot.cpp test_report.cpp test_map_assembly.cpp
  DEPENDS locus::viz)
