# locus::registration — ICP-like registration of a source scan to a target (scan or local map):
# GICP-from-normals (LOCUS 2.0), classic GICP (Segal et al. 2009; neighbourhood covariances from
# locus::preprocess) and point-to-plane, solved with Ceres.
locus_add_module(NAME registration
  SOURCES src/GicpCovariance.cpp src/Se3Manifold.cpp src/RegistrationTarget.cpp src/Registration.cpp
  DEPENDS locus::common locus::preprocess Ceres::ceres Eigen3::Eigen)
