#pragma once
// The smooth path a simulated world is built around and the robot drives along.
#include <locus/simulation/SmoothSteps.h>

#include <Eigen/Core>
#include <vector>

namespace locus::simulation
{
/// An arc-length parametrised 3-D curve s in [0, length]: heading theta(s) (about the world z
/// axis) and climb angle gamma(s) (positive up) are C2 SmoothSteps, the unit tangent is
/// T = (cos gamma cos theta, cos gamma sin theta, sin gamma) and the position is its integral,
/// evaluated with 5-point Gauss-Legendre quadrature from knots 0.5 m apart, split at the profiles'
/// step boundaries (error ~1e-12 m), so
/// positions, tangents and their s-derivatives are exact up to rounding.
/// position(origin) = 0: the world frame of a run is the robot's start pose.
class CentreLine
{
   public:
    struct Point
    {
        Eigen::Vector3d position = Eigen::Vector3d::Zero();
        Eigen::Vector3d tangent = Eigen::Vector3d::UnitX();   ///< dP/ds (unit)
        Eigen::Vector3d curvature = Eigen::Vector3d::Zero();  ///< dT/ds
        SmoothSteps::Value heading, pitch;  ///< theta, gamma with their s-derivatives
    };

    CentreLine() = default;
    CentreLine(SmoothSteps heading, SmoothSteps pitch, double length, double origin);

    Point at(double s) const;
    Eigen::Vector3d position(double s) const;
    Eigen::Vector3d tangent(double s) const;
    static Eigen::Vector3d tangentOf(double heading, double pitch);

    double length() const { return length_; }
    double origin() const { return origin_; }
    const SmoothSteps& heading() const { return heading_; }
    const SmoothSteps& pitch() const { return pitch_; }

   private:
    Eigen::Vector3d integrate(double s0, double s1) const;

    SmoothSteps heading_, pitch_;
    double length_ = 0, origin_ = 0;
    static constexpr double kKnotStep = 0.5;
    std::vector<Eigen::Vector3d> knots_;  ///< position at k * kKnotStep
};

}  // namespace locus::simulation
