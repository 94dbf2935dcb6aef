# locus-mrpt: LOCUS 2.0 lidar odometry (Reinke et al., RA-L 2022) re-implemented on MRPT 2.5, without ROS.
cmake_minimum_required(VERSION 3.16)
project(locus_mrpt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

option(LOCUS_WERROR "Treat compiler warnings as errors" OFF)
option(LOCUS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LOCUS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LOCUS_TSAN "Build with ThreadSanitizer (not together with LOCUS_SANITIZE)" OFF)
option(LOCUS_LSAN "Build with LeakSanitizer alone (leak check at exit, ~no slowdown: soak runs)" OFF)

find_package(MRPT 2.5 REQUIRED COMPONENTS maps obs poses system io serialization containers config opengl img gui tclap)
find_package(Ceres 2.1 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(Threads REQUIRED)

# Warnings for our own targets only (third-party headers are included as SYSTEM by their imported targets).
add_library(locus_warnings INTERFACE)
target_compile_options(locus_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor)
if(LOCUS_WERROR)
  target_compile_options(locus_warnings INTERFACE -Werror)
endif()
if(LOCUS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12 reports spurious maybe-uninitialized in instrumented libstdc++ code (std::regex's
  # std::function): keep it a warning there; the plain -Werror build still checks it.
  add_compile_options(-Wno-error=maybe-uninitialized)
endif()
if(LOCUS_TSAN)
  if(LOCUS_SANITIZE)
    message(FATAL_ERROR "LOCUS_TSAN and LOCUS_SANITIZE cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -Wno-error=maybe-uninitialized)
  add_link_options(-fsanitize=thread)
endif()
if(LOCUS_LSAN)
  if(LOCUS_SANITIZE OR LOCUS_TSAN)
    message(FATAL_ERROR "LOCUS_LSAN is standalone: LOCUS_SANITIZE already includes LeakSanitizer")
  endif()
  add_compile_options(-fsanitize=leak -fno-omit-frame-pointer)
  add_link_options(-fsanitize=leak)
endif()

include(cmake/LocusModule.cmake)

add_subdirectory(modules)
add_subdirectory(apps)
add_subdirectory(rawlog_tools)
add_subdirectory(gui)

if(LOCUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# --- install + CMake package so a robot program can find_package(locus_mrpt) ---
include(CMakePackageConfigHelpers)
install(EXPORT locus_mrptTargets NAMESPACE locus:: DESTINATION lib/cmake/locus_mrpt)
configure_package_config_file(cmake/locus_mrptConfig.cmake.in
  ${PROJECT_BINARY_DIR}/locus_mrptConfig.cmake INSTALL_DESTINATION lib/cmake/locus_mrpt)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/locus_mrptConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/locus_mrptConfig.cmake ${PROJECT_BINARY_DIR}/locus_mrptConfigVersion.cmake
  DESTINATION lib/cmake/locus_mrpt)
