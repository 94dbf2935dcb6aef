#pragma once
#include <Eigen/Core>
#include <algorithm>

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

/// The same with the normal's tilt variance (rad^2, PointCloud::tilt) taken into account for a
/// match at squared distance d2: a normal n' off the true n by an angle th changes the plane's
/// distance to a point at offset d by |(n' - n).d| <= th |d| whatever th, so tilt * d2 bounds
/// that variance, and it is added along the normal: eps' = min(1, eps + tilt d2) (1: isotropic,
/// the normal carries nothing). tilt = 0 gives covarianceFromNormal(n, eps) exactly.
inline Eigen::Matrix3d covarianceFromTiltedNormal(const Eigen::Vector3d& n, double eps, double tilt,
                                                  double d2)
{
    return covarianceFromNormal(n, tilt > 0 ? std::min(1.0, eps + tilt * d2) : eps);
}

/// The eigen-construction written out: R diag(eps,1,1) R^T with a robustly chosen in-plane basis
/// (u2 from the coordinate axis least aligned with n). Used by tests to check the closed form.
Eigen::Matrix3d covarianceFromNormalByBasis(const Eigen::Vector3d& n, double eps);

/// Classic GICP (Segal et al., RSS 2009, Sec. III-B "plane-to-plane"): the sample covariance of a
/// neighbourhood with its eigenvalues replaced by (eps, 1, 1), smallest first.
Eigen::Matrix3d regularizeCovariance(const Eigen::Matrix3d& sampleCov, double eps);

}  // namespace locus
