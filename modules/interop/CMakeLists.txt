# locus::interop — the library seen from an MRPT program: an ICP-like registration over any two
# mrpt::maps::CPointsMap in the style of mrpt::slam::CICP (our GICP-from-normals instead of its
# point-to-point ICP), and the odometry's sliding local map as an MRPT points map or an
# mrpt::opengl object.
locus_add_module(NAME interop
  SOURCES src/PointsMapIcp.cpp src/LocalMapViews.cpp
  DEPENDS locus::common locus::io locus::preprocess locus::registration locus::maps
          locus::odometry mrpt::maps mrpt::poses mrpt::opengl)
