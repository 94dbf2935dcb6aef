#include <locus/registration/GicpCovariance.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>

namespace locus
{
Eigen::Matrix3d covarianceFromNormalByBasis(const Eigen::Vector3d& n, double eps)
{
    // Axis least aligned with n, so the cross product is well conditioned.
    Eigen::Vector3d a = Eigen::Vector3d::UnitX();
    if (std::abs(n.y()) < std::abs(n.x()) && std::abs(n.y()) <= std::abs(n.z()))
        a = Eigen::Vector3d::UnitY();
    else if (std::abs(n.z()) < std::abs(n.x()) && std::abs(n.z()) < std::abs(n.y()))
        a = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d u2 = n.cross(a).normalized();
    const Eigen::Vector3d u3 = n.cross(u2);
    Eigen::Matrix3d R;
    R.col(0) = n;
    R.col(1) = u2;
    R.col(2) = u3;
    return R * Eigen::Vector3d(eps, 1.0, 1.0).asDiagonal() * R.transpose();
}

Eigen::Matrix3d regularizeCovariance(const Eigen::Matrix3d& sampleCov, double eps)
{
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(sampleCov);
    const Eigen::Matrix3d& V = es.eigenvectors();  // eigenvalues ascending
    return V * Eigen::Vector3d(eps, 1.0, 1.0).asDiagonal() * V.transpose();
}

}  // namespace locus
