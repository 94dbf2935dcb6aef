#include <locus/registration/Se3Manifold.h>

#include <Eigen/Geometry>
#include <cmath>

namespace locus
{
namespace
{
Eigen::Quaterniond expSO3(const Eigen::Vector3d& phi)
{
    const double theta = phi.norm();
    if (theta < 1e-12)
        return Eigen::Quaterniond(1, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
    const Eigen::Vector3d axis = phi / theta;
    return Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis));
}

// d(Exp(phi) * q)/dphi at phi = 0, rows (qx qy qz qw): 0.5 * [qw I - [qv]x ; -qv^T].
Eigen::Matrix<double, 4, 3> quatPlusJacobian(const double* q)
{
    const Eigen::Vector3d v(q[0], q[1], q[2]);
    const double w = q[3];
    Eigen::Matrix3d vx;
    vx << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    Eigen::Matrix<double, 4, 3> J;
    J.topRows<3>() = 0.5 * (w * Eigen::Matrix3d::Identity() - vx);
    J.row(3) = -0.5 * v.transpose();
    return J;
}
}  // namespace

bool Se3Manifold::Plus(const double* x, const double* delta, double* out) const
{
    for (int i = 0; i < 3; i++) out[i] = x[i] + delta[i];
    const Eigen::Quaterniond q(x[6], x[3], x[4], x[5]);
    const Eigen::Quaterniond qn =
        (expSO3(Eigen::Vector3d(delta[3], delta[4], delta[5])) * q).normalized();
    out[3] = qn.x();
    out[4] = qn.y();
    out[5] = qn.z();
    out[6] = qn.w();
    return true;
}

bool Se3Manifold::PlusJacobian(const double* x, double* jacobian) const
{
    Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    J.topLeftCorner<3, 3>().setIdentity();
    J.bottomRightCorner<4, 3>() = quatPlusJacobian(x + 3);
    return true;
}

bool Se3Manifold::Minus(const double* y, const double* x, double* out) const
{
    for (int i = 0; i < 3; i++) out[i] = y[i] - x[i];
    const Eigen::Quaterniond qy(y[6], y[3], y[4], y[5]), qx(x[6], x[3], x[4], x[5]);
    const Eigen::AngleAxisd aa(qy * qx.conjugate());
    double angle = aa.angle();
    Eigen::Vector3d axis = aa.axis();
    if (angle > M_PI)
    {
        angle = 2 * M_PI - angle;
        axis = -axis;
    }
    const Eigen::Vector3d phi = angle * axis;
    out[3] = phi.x();
    out[4] = phi.y();
    out[5] = phi.z();
    return true;
}

bool Se3Manifold::MinusJacobian(const double* x, double* jacobian) const
{
    // Left inverse of PlusJacobian: the quaternion block P satisfies P^T P = I/4.
    Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    J.topLeftCorner<3, 3>().setIdentity();
    J.bottomRightCorner<3, 4>() = 4.0 * quatPlusJacobian(x + 3).transpose();
    return true;
}

bool PlanarSe3Manifold::Plus(const double* x, const double* delta, double* out) const
{
    const double full[6] = {delta[0], delta[1], 0, 0, 0, delta[2]};
    return Se3Manifold().Plus(x, full, out);
}

bool PlanarSe3Manifold::PlusJacobian(const double* x, double* jacobian) const
{
    double full[7 * 6];
    Se3Manifold().PlusJacobian(x, full);
    const Eigen::Map<const Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> F(full);
    Eigen::Map<Eigen::Matrix<double, 7, 3, Eigen::RowMajor>> J(jacobian);
    J.col(0) = F.col(0);
    J.col(1) = F.col(1);
    J.col(2) = F.col(5);
    return true;
}

bool PlanarSe3Manifold::Minus(const double* y, const double* x, double* out) const
{
    double full[6];
    Se3Manifold().Minus(y, x, full);
    out[0] = full[0];
    out[1] = full[1];
    out[2] = full[5];
    return true;
}

bool PlanarSe3Manifold::MinusJacobian(const double* x, double* jacobian) const
{
    double full[6 * 7];
    Se3Manifold().MinusJacobian(x, full);
    const Eigen::Map<const Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> F(full);
    Eigen::Map<Eigen::Matrix<double, 3, 7, Eigen::RowMajor>> J(jacobian);
    J.row(0) = F.row(0);
    J.row(1) = F.row(1);
    J.row(2) = F.row(5);
    return true;
}

}  // namespace locus
