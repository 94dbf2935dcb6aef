locus_add_test(NAME test_registration SOURCES test_gicp_covariance.cpp test_registration_synthetic.cpp
  test_normal_tilt.cpp
          test_planar.cpp
  DEPENDS locus::registration locus::preprocess)
