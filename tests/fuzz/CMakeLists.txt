# libFuzzer targets (clang only): configure with -DLOCUS_FUZZ=ON and
# CMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined"; scripts/fuzz.sh does it all.
if(NOT LOCUS_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LOCUS_FUZZ needs clang (libFuzzer): CXX=clang++")
endif()

function(locus_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;DEPENDS;DEFINES" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_DEPENDS})
  target_compile_definitions(${name} PRIVATE ${F_DEFINES})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

locus_add_fuzzer(fuzz_kitti_bin SOURCES fuzz_scan_readers.cpp DEPENDS locus::io
  DEFINES LOCUS_FUZZ_FORMAT="bin")
locus_add_fuzzer(fuzz_pcd SOURCES fuzz_scan_readers.cpp DEPENDS locus::io
  DEFINES LOCUS_FUZZ_FORMAT="pcd")
locus_add_fuzzer(fuzz_ply SOURCES fuzz_scan_readers.cpp DEPENDS locus::io
  DEFINES LOCUS_FUZZ_FORMAT="ply")
locus_add_fuzzer(fuzz_rawlog SOURCES fuzz_rawlog.cpp DEPENDS locus::io locus::preprocess)
locus_add_fuzzer(fuzz_params SOURCES fuzz_params.cpp DEPENDS locus::odometry)
