#pragma once
#include <ceres/manifold.h>

namespace locus
{
/// Ceres manifold for a rigid pose stored as 7 numbers [tx ty tz qx qy qz qw] (Eigen quaternion
/// order), with a 6-dof tangent [rho, phi]: Plus(x, d) = (t + rho, Exp(phi) * q), i.e. a left
/// perturbation of the rotation (SO(3) x R^3 chart of SE(3)). Analytic Plus/Minus Jacobians.
///
/// Kept instead of Ceres 2.1's ProductManifold<EuclideanManifold<3>, EigenQuaternionManifold>
/// because measured (issue 13, 2026-12-18, this 2-core machine at load 13): that manifold is the
/// same chart with the rotation tangent halved (Ceres: Plus(q, d) = [sin|d| d/|d|, cos|d|] * q),
/// so its Plus with half our rotation step equals ours to 3.3e-16 (4096 random poses, steps of
/// 1 cm / 0.01 rad), but the Levenberg-Marquardt iterates run in a differently scaled tangent,
/// so bit-identical registrations are not to be expected (not run); and Plus + PlusJacobian cost
/// 167 ns per call here against 270 ns for the Ceres product (best of 5 x 1.6 M calls; 442-484 vs
/// 686-777 ns in three reruns at higher load: 1.4-1.6x slower). A registration makes a few hundred
/// such calls (<= 10 solver iterations per outer iteration), well under 1 % of its ~5 ms either
/// way; a per-registration timing on the udacity pairs was not completed (see the issue 13 report).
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

/// The planar restriction of Se3Manifold for robots on a flat floor and 2D lasers (issue 16): the
/// same 7 numbers, a 3-dof tangent [dx, dy, dyaw] with Plus(x, d) = (t + (dx, dy, 0),
/// Exp((0, 0, dyaw)) * q). A level pose stays level at its height: registration in SE(2).
class PlanarSe3Manifold final : public ceres::Manifold
{
   public:
    int AmbientSize() const override { return 7; }
    int TangentSize() const override { return 3; }
    bool Plus(const double* x, const double* delta, double* xPlusDelta) const override;
    bool PlusJacobian(const double* x, double* jacobian) const override;
    bool Minus(const double* y, const double* x, double* yMinusX) const override;
    bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace locus
