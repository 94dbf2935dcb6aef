#pragma once
#include <mrpt/poses/CPose3DPDFGaussian.h>

#include <Eigen/Geometry>

namespace locus
{
/// A pose with a covariance over the registration tangent [t, phi] (t + rho, R' = Exp(phi) R, a
/// world-frame rotation increment) as MRPT's Gaussian over x y z yaw pitch roll: the rotation block
/// mapped to yaw/pitch/roll increments by a numerical Jacobian at the pose.
mrpt::poses::CPose3DPDFGaussian posePdfFromTangent(const Eigen::Isometry3d& T,
                                                   const Eigen::Matrix<double, 6, 6>& cov);
}  // namespace locus
