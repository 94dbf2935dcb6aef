#pragma once
#include <ceres/manifold.h>

namespace locus
{
/// Ceres manifold for a rigid pose stored as 7 numbers [tx ty tz qx qy qz qw] (Eigen quaternion
/// order), with a 6-dof tangent [rho, phi]: Plus(x, d) = (t + rho, Exp(phi) * q), i.e. a left
/// perturbation of the rotation (SO(3) x R^3 chart of SE(3)). Analytic Plus/Minus Jacobians.
class Se3Manifold final : public ceres::Manifold
{
   public:
    int AmbientSize() const override { return 7; }
    int TangentSize() const override { return 6; }
    bool Plus(const double* x, const double* delta, double* xPlusDelta) const override;
    bool PlusJacobian(const double* x, double* jacobian) const override;
    bool Minus(const double* y, const double* x, double* yMinusX) const override;
    bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace locus
