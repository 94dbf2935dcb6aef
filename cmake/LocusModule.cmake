# locus_add_module(NAME <name> SOURCES ... DEPENDS ...)
# Builds library locus_<name> (alias locus::<name>) from modules/<name>/src, public headers in
# modules/<name>/include/locus/<name>/, exported in the locus_mrpt CMake package.
function(locus_add_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;DEPENDS" ${ARGN})
  set(tgt locus_${M_NAME})
  add_library(${tgt} ${M_SOURCES})
  add_library(locus::${M_NAME} ALIAS ${tgt})
  set_target_properties(${tgt} PROPERTIES EXPORT_NAME ${M_NAME})
  target_include_directories(${tgt} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(${tgt} PUBLIC ${M_DEPENDS} PRIVATE $<BUILD_INTERFACE:locus_warnings>)
  install(TARGETS ${tgt} EXPORT locus_mrptTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
  install(DIRECTORY include/ DESTINATION include)
endfunction()

# locus_add_app(NAME <exe> SOURCES ... DEPENDS ...): a thin command-line program in build/bin.
function(locus_add_app)
  cmake_parse_arguments(A "" "NAME" "SOURCES;DEPENDS" ${ARGN})
  add_executable(${A_NAME} ${A_SOURCES})
  target_link_libraries(${A_NAME} PRIVATE ${A_DEPENDS} locus_warnings)
  install(TARGETS ${A_NAME} RUNTIME DESTINATION bin)
endfunction()
