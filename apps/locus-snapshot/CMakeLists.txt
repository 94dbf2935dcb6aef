# locus-snapshot: headless PNG snapshot of a map (PLY, or a rawlog re-assembled along a TUM
# trajectory) with trajectories, legend, colour bar and scale bar.
if(NOT TARGET mrpt::tclap)
  find_package(mrpt-tclap REQUIRED)  # header-only TCLAP shipped with MRPT
endif()
locus_add_app(NAME locus-snapshot SOURCES main.cpp DEPENDS locus::viz locus::io mrpt::tclap)
