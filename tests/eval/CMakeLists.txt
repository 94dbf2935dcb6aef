locus_add_test(NAME test_eval
  SOURCES test_association.cpp test_umeyama.cpp test_metrics.cpp test_report.cpp test_real_data.cpp
          test_app.cpp
  DEPENDS locus::eval)
# test_app.cpp runs the built locus-eval binary.
add_dependencies(test_eval locus-eval)
