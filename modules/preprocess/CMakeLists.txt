# locus::preprocess — observation processors: range filter, adaptive voxel grid, PCA normals, and the
# MRPT observation -> body-frame registration scan pipeline (LOCUS 2.0 steps 1, 4, 5), the multi-lidar merger with health monitor (2), body filter (3) and
# motion-distortion correction.
locus_add_module(NAME preprocess
  SOURCES src/RangeFilter.cpp src/AdaptiveVoxelFilter.cpp src/NormalEstimator.cpp
          src/ObservationProcessor.cpp src/BodyFilter.cpp src/CloudMerger.cpp src/MotionCompensation.cpp
          src/ScanAssembler.cpp
  DEPENDS locus::common mrpt::maps mrpt::obs Eigen3::Eigen nanoflann::nanoflann Threads::Threads)
