# Installs the library to a scratch prefix and builds + runs an external consumer against it.
add_test(NAME PackageConfig.ExternalConsumerBuildsAndRuns
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(PackageConfig.ExternalConsumerBuildsAndRuns PROPERTIES TIMEOUT 600)
