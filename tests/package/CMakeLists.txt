# Installs the library to a scratch prefix and builds + runs an external consumer against it.
# A sanitizer build installs instrumented static libraries: the consumer links the same runtime.
set(_consumer_link_flags "")
if(LOCUS_SANITIZE)
  set(_consumer_link_flags "-fsanitize=address,undefined")
elseif(LOCUS_TSAN)
  set(_consumer_link_flags "-fsanitize=thread")
elseif(LOCUS_LSAN)
  set(_consumer_link_flags "-fsanitize=leak")
endif()
add_test(NAME PackageConfig.ExternalConsumerBuildsAndRuns
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    "-DLINK_FLAGS=${_consumer_link_flags}"
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(PackageConfig.ExternalConsumerBuildsAndRuns PROPERTIES TIMEOUT 600)
