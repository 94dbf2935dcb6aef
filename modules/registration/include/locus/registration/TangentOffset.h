#pragma once
#include <Eigen/Geometry>

namespace locus
{
/// The registration tangent around a reference pose P (the motion prior's convention, Registration
/// and MotionPriorResidual): T = (t_P + rho, Exp(phi) R_P), offset [rho, phi]. One definition for
/// every place that measures or applies an offset from a prior pose.
inline Eigen::Matrix<double, 6, 1> tangentOffset(const Eigen::Isometry3d& T,
                                                 const Eigen::Isometry3d& P)
{
    Eigen::Matrix<double, 6, 1> d;
    d.head<3>() = T.translation() - P.translation();
    const Eigen::AngleAxisd aa(T.linear() * P.linear().transpose());
    d.tail<3>() = aa.angle() * aa.axis();
    return d;
}

/// The pose at offset d from P in that tangent (the inverse of tangentOffset).
inline Eigen::Isometry3d applyTangentOffset(const Eigen::Isometry3d& P,
                                            const Eigen::Matrix<double, 6, 1>& d)
{
    Eigen::Isometry3d T = P;
    T.translation() = P.translation() + d.head<3>();
    const Eigen::Vector3d phi = d.tail<3>();
    const double th = phi.norm();
    if (th > 1e-15) T.linear() = Eigen::AngleAxisd(th, phi / th).toRotationMatrix() * P.linear();
    return T;
}

}  // namespace locus
