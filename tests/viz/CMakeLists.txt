locus_add_test(NAME test_viz
  SOURCES test_snapshot.cpp test_plot.cpp test_report.cpp test_map_assembly.cpp test_apps.cpp
  DEPENDS locus::viz)
# test_apps.cpp runs the built programs.
add_dependencies(test_viz locus-snapshot locus-eval)

# The live viewer under a virtual X server (xvfb-run, xwd, xdotool), kept apart because it takes
# several seconds.
locus_add_test(NAME test_viewer SOURCES test_viewer.cpp DEPENDS locus::viz locus_test_xwd)
add_dependencies(test_viewer locus-viewer)
