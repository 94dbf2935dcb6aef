#pragma once
#include <Eigen/Core>

namespace locus
{
/// LOCUS 2.0 "GICP from normals" point covariance (paper Sec. III-B): C = R diag(eps, 1, 1) R^T
/// with R = [n u2 u3] any orthonormal completion of the unit normal n. Since u2 u2^T + u3 u3^T = I
/// - n n^T, C = I - (1 - eps) n n^T exactly, with no in-plane basis at all: this avoids the paper's
/// u2 = normalize(1, 0, -n_x/n_z), singular for n_z = 0, that the original clamps.
inline Eigen::Matrix3d covarianceFromNormal(const Eigen::Vector3d& n, double eps)
{
    return Eigen::Matrix3d::Identity() - (1.0 - eps) * n * n.transpose();
}

/// The eigen-construction written out: R diag(eps,1,1) R^T with a robustly chosen in-plane basis
/// (u2 from the coordinate axis least aligned with n). Used by tests to check the closed form.
Eigen::Matrix3d covarianceFromNormalByBasis(const Eigen::Vector3d& n, double eps);

/// Classic GICP (Segal et al., RSS 2009, Sec. III-B "plane-to-plane"): the sample covariance of a
/// neighbourhood with its eigenvalues replaced by (eps, 1, 1), smallest first.
Eigen::Matrix3d regularizeCovariance(const Eigen::Matrix3d& sampleCov, double eps);

}  // namespace locus
