# pointclouds2rawlog: a folder of scan files (KITTI .bin, 3-float .bin, PCD, PLY) -> MRPT .rawlog of
# CObservationPointCloud, optionally with a TUM ground truth from KITTI poses.
if(NOT TARGET mrpt::tclap)
  find_package(mrpt-tclap REQUIRED)  # header-only TCLAP shipped with MRPT
endif()
locus_add_app(NAME pointclouds2rawlog SOURCES pointclouds2rawlog.cpp DEPENDS locus::io mrpt::tclap)
