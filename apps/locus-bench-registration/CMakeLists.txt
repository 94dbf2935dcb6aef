# locus-bench-registration: our GICP from normals / classic GICP / point-to-plane against PCL and
# Open3D generalized ICP on real scan pairs (median ms, error vs reference, speed-ups).
# PCL and Open3D are benchmark-only peers: looked for only with -DLOCUS_BENCH_PEERS=ON, linked only
# into this program (never into the library); without them the program times ours alone.
option(LOCUS_BENCH_PEERS "locus-bench-registration: also time PCL and Open3D GICP if installed" OFF)
if(NOT TARGET mrpt::tclap)
  find_package(mrpt-tclap REQUIRED)  # header-only TCLAP shipped with MRPT
endif()
get_filename_component(_locus_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
locus_add_app(NAME locus-bench-registration SOURCES main.cpp OursMethods.cpp
  DEPENDS locus::odometry locus::io locus::preprocess locus::registration mrpt::tclap)
target_compile_definitions(locus-bench-registration PRIVATE
  LOCUS_BENCH_DEFAULT_DATA="${_locus_data}")

if(LOCUS_BENCH_PEERS)
  # GICP needs no VTK; Debian's VTK config would also demand MPI::MPI_C (an error otherwise).
  set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
  find_package(PCL 1.10 QUIET COMPONENTS common kdtree search registration)
  unset(CMAKE_DISABLE_FIND_PACKAGE_VTK)
  if(PCL_FOUND)
    message(STATUS "locus-bench-registration: PCL ${PCL_VERSION} found (peer: pcl::GeneralizedIterativeClosestPoint)")
    target_sources(locus-bench-registration PRIVATE PeerPcl.cpp)
    # GCC 12 false positive inside PCL's inlined Eigen/SSE code (not in our code).
    set_source_files_properties(PeerPcl.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)
    target_include_directories(locus-bench-registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_link_libraries(locus-bench-registration PRIVATE ${PCL_LIBRARIES})
    target_compile_definitions(locus-bench-registration PRIVATE LOCUS_BENCH_HAVE_PCL
      LOCUS_BENCH_PCL_VERSION="${PCL_VERSION}")
  else()
    message(STATUS "locus-bench-registration: PCL not found (apt-get install libpcl-dev): no PCL rows")
  endif()
  find_package(Open3D QUIET)
  find_package(OpenMP QUIET COMPONENTS CXX)
  if(Open3D_FOUND AND OpenMP_CXX_FOUND)
    message(STATUS "locus-bench-registration: Open3D ${Open3D_VERSION} found (peer: RegistrationGeneralizedICP)")
    target_sources(locus-bench-registration PRIVATE PeerOpen3d.cpp)
    target_link_libraries(locus-bench-registration PRIVATE Open3D::Open3D OpenMP::OpenMP_CXX)
    target_compile_definitions(locus-bench-registration PRIVATE LOCUS_BENCH_HAVE_OPEN3D
      LOCUS_BENCH_OPEN3D_VERSION="${Open3D_VERSION}")
  else()
    message(STATUS "locus-bench-registration: Open3D (or OpenMP) not found (apt-get install libopen3d-dev): no Open3D rows")
  endif()
endif()
