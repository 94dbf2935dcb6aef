#pragma once
#include <Eigen/Core>

namespace locus
{
/// x -> s * R * x + t (s = 1 for a rigid transform).
struct Similarity3
{
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    double s = 1.0;

    Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return s * (R * x) + t; }
};

struct UmeyamaResult
{
    Similarity3 transform;
    /// True when the cross-covariance has rank < 2 (points collinear or coincident): the rotation
    /// about the degenerate axis is then arbitrary, although the fitted positions are still
    /// least-squares.
    bool degenerate = false;
};

/// Closed-form least-squares transform mapping the columns of `src` onto those of `dst`
/// (minimises sum_i |dst_i - (s R src_i + t)|^2), from S. Umeyama, "Least-squares estimation of
/// transformation parameters between two point patterns", IEEE TPAMI 13(4), 1991 (eqs. 34-43).
/// With `withScale` false s = 1 (rigid, the same rotation as Horn's method). R is always a proper
/// rotation (det +1), never a reflection. Throws locus::Error if the sizes differ, there are no
/// points, or withScale is set and all src points coincide (scale undefined).
UmeyamaResult umeyama(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, bool withScale);

}  // namespace locus
