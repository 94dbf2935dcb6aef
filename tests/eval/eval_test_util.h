#pragma once
// Small builders for synthetic trajectories used by the eval tests.
#include <locus/common/Trajectory.h>

#include <cmath>

namespace locus::test
{
inline double deg2rad(double d)
{
    return d * M_PI / 180.0;
}

inline Eigen::Matrix3d rotZ(double rad)
{
    return Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

inline StampedPose pose(double t, const Eigen::Vector3d& p,
                        const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity())
{
    StampedPose s;
    s.t = t;
    s.T.setIdentity();
    s.T.linear() = R;
    s.T.translation() = p;
    return s;
}

/// n poses along +x, `step` metres apart, identity orientation, 10 Hz from t0.
inline Trajectory straightLine(int n, double step, double t0 = 100.0)
{
    Trajectory tr;
    for (int k = 0; k < n; k++) tr.push_back(pose(t0 + 0.1 * k, Eigen::Vector3d(step * k, 0, 0)));
    return tr;
}

/// n poses on a circle of radius r (centre origin, z = 0), heading along the tangent, 10 Hz from
/// t0.
inline Trajectory circle(int n, double r, double t0 = 100.0)
{
    Trajectory tr;
    for (int k = 0; k < n; k++)
    {
        const double a = 2.0 * M_PI * k / n;
        tr.push_back(pose(t0 + 0.1 * k, Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0),
                          rotZ(a + M_PI / 2)));
    }
    return tr;
}

/// Left-multiplies every pose by X (a rigid change of world frame).
inline Trajectory transformed(const Trajectory& tr, const Eigen::Isometry3d& X)
{
    Trajectory out = tr;
    for (auto& p : out) p.T = X * p.T;
    return out;
}
}  // namespace locus::test
