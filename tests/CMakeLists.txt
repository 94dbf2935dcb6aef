# GoogleTest suite: one folder per module. Tests find the shared real data through the LOCUS_DATA_DIR
# environment variable (default: ../shared/data next to the repository).
find_package(GTest REQUIRED)
include(GoogleTest)
get_filename_component(LOCUS_DEFAULT_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

add_library(locus_test_support INTERFACE)
target_include_directories(locus_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(locus_test_support INTERFACE
  LOCUS_DEFAULT_DATA_DIR="${LOCUS_DEFAULT_DATA_DIR}"
  LOCUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOCUS_BIN_DIR="${PROJECT_BINARY_DIR}/bin")

# X Window Dump reader for the tests that screenshot a live window (not part of any module).
add_library(locus_test_xwd STATIC support/XwdReader.cpp)
target_include_directories(locus_test_xwd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(locus_test_xwd PUBLIC locus::common mrpt::img PRIVATE locus_warnings)

# locus_add_test(NAME <name> SOURCES ... DEPENDS ...)
function(locus_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;DEPENDS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPENDS} locus_test_support locus_warnings GTest::gtest_main)
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# LOCUS_TEST_DIRS (optional, a list) limits the suite to some module folders during development.
if(LOCUS_TEST_DIRS)
  set(_subdirs ${LOCUS_TEST_DIRS})
else()
  file(GLOB _subdirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT _subdirs)
endif()
foreach(d ${_subdirs})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
