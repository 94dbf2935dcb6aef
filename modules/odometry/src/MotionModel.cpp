#include <locus/odometry/MotionModel.h>

#include <cmath>

namespace locus
{
namespace
{
Eigen::Matrix3d skew(const Eigen::Vector3d& v)
{
    Eigen::Matrix3d S;
    S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return S;
}
// Left Jacobian V of SO(3): t = V rho (Barfoot, "State Estimation for Robotics", eq. 7.85).
Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& phi)
{
    const double th = phi.norm();
    const Eigen::Matrix3d W = skew(phi);
    if (th < 1e-9) return Eigen::Matrix3d::Identity() + 0.5 * W;
    return Eigen::Matrix3d::Identity() + (1 - std::cos(th)) / (th * th) * W +
           (th - std::sin(th)) / (th * th * th) * W * W;
}
}  // namespace

Eigen::Matrix<double, 6, 1> logSE3(const Eigen::Isometry3d& T)
{
    const Eigen::AngleAxisd aa(T.linear());
    const Eigen::Vector3d phi = aa.angle() * aa.axis();
    Eigen::Matrix<double, 6, 1> xi;
    xi.head<3>() = leftJacobian(phi).inverse() * T.translation();
    xi.tail<3>() = phi;
    return xi;
}

Eigen::Isometry3d expSE3(const Eigen::Matrix<double, 6, 1>& xi)
{
    const Eigen::Vector3d phi = xi.tail<3>();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const double th = phi.norm();
    if (th > 1e-12) T.linear() = Eigen::AngleAxisd(th, phi / th).toRotationMatrix();
    T.translation() = leftJacobian(phi) * xi.head<3>();
    return T;
}

void ConstantVelocityModel::update(const Eigen::Isometry3d& delta, double dt)
{
    if (!(dt > 1e-6)) return;
    twist_ = logSE3(delta) / dt;
    valid_ = true;
}

Eigen::Isometry3d ConstantVelocityModel::predict(double dt) const
{
    if (!valid_ || !(dt > 0)) return Eigen::Isometry3d::Identity();
    return expSE3(twist_ * dt);
}

}  // namespace locus
