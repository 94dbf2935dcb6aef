# locus::common — the scan point type, error type, TUM trajectory I/O and YAML parameter validation.
locus_add_module(NAME common
  SOURCES src/PointCloud.cpp src/Trajectory.cpp src/YamlParams.cpp src/YamlDuplicateKeys.cpp
          src/ThreadPool.cpp
  DEPENDS mrpt::poses mrpt::containers mrpt::system Eigen3::Eigen nanoflann::nanoflann Threads::Threads)
