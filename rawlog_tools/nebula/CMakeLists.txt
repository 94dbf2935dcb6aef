# nebula_gt2tum: NeBula ground-truth odometry bag -> TUM (optionally relative to the fiducial start
# pose). Needs bag2rawlog's ROS1 bag support; skipped with it. The folder also holds the NeBula
# robot configs (husky.yaml, spot.yaml) and the user guide (README.md).
if(NOT TARGET bag2rawlog_core)
  message(STATUS "nebula_gt2tum: SKIPPED (bag2rawlog is disabled)")
  return()
endif()
locus_add_app(NAME nebula_gt2tum SOURCES nebula_gt2tum.cpp GroundTruth.cpp
  DEPENDS bag2rawlog_core mrpt::tclap)
target_include_directories(nebula_gt2tum PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
