# locus-viewer: live CDisplayWindow3D view of the odometry over a rawlog (needs an X display).
if(NOT TARGET mrpt::tclap)
  find_package(mrpt-tclap REQUIRED)  # header-only TCLAP shipped with MRPT
endif()
locus_add_app(NAME locus-viewer SOURCES main.cpp ViewerScene.cpp
  DEPENDS locus::odometry locus::io locus::viz mrpt::gui mrpt::tclap)
