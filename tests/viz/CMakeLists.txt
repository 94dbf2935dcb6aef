locus_add_test(NAME test_viz
  SOURCES test_snapshot.cpp
  DEPENDS locus::viz)
