locus_add_test(NAME test_odometry
  SOURCES test_params.cpp test_pipeline_synthetic.cpp test_pipeline_real.cpp test_odometry_app.cpp
          test_stages.cpp test_bad_priors.cpp test_mrpt_outputs.cpp
          test_mrpt_inputs.cpp
  DEPENDS locus::odometry locus::io locus::eval)
target_include_directories(test_odometry PRIVATE ${PROJECT_SOURCE_DIR}/tests/registration)
add_dependencies(test_odometry locus-odometry)
