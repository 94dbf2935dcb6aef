# locus::common — the scan point type, error type, TUM trajectory I/O and YAML parameter validation.
# libyaml (yaml-0.1, Debian libyaml-dev) parses the parameter files: see src/YamlParams.cpp.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LOCUS_YAML REQUIRED IMPORTED_TARGET yaml-0.1)
locus_add_module(NAME common
  SOURCES src/PointCloud.cpp src/Trajectory.cpp src/YamlParams.cpp src/ThreadPool.cpp
  DEPENDS mrpt::poses mrpt::containers mrpt::system Eigen3::Eigen nanoflann::nanoflann Threads::Threads)
target_link_libraries(locus_common PRIVATE PkgConfig::LOCUS_YAML)
