#pragma once
// The robot's ground-truth motion along a world's centre-line.
#include <locus/simulation/CentreLine.h>
#include <locus/simulation/SmoothSteps.h>

#include <Eigen/Geometry>
#include <vector>

namespace locus::simulation
{
class World;

struct MotionParams
{
    double speed = 1.0;          ///< cruise speed (m/s)
    double rampTime = 2.0;       ///< seconds from standstill to cruise speed (smooth step)
    double standStill = 1.0;     ///< seconds at rest at the start and at the end
    double maxTurnRateDeg = 30;  ///< the speed drops in bends (and on stair ramps) so that the
                                 ///< yaw and pitch rates stay below this (deg/s)
    double spinYawRateDeg = 0;   ///< > 0: every spinEvery metres stop and turn 360 deg on the
                                 ///< spot, yaw rate peaking at this value (deg/s), alternating
                                 ///< the direction; 0: no spins
    double spinEvery = 25;       ///< metres between spins
    double spinRampTime = 0.5;   ///< seconds to reach the spin yaw rate (and to stop turning)
};

/// Everything the sensors need at one instant, exactly (no finite differences).
struct BodyState
{
    double t = 0;                                            ///< seconds since the start of the run
    double s = 0;                                            ///< centre-line arc length
    double speed = 0;                                        ///< m/s along the path
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< T_world_body
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< world frame, m/s
    Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  ///< world frame, m/s^2 (no gravity)
    Eigen::Vector3d angularVelocity = Eigen::Vector3d::Zero();  ///< body frame, rad/s
};

/// A smooth trajectory: the base_link follows the centre-line with a C1 speed profile s(t)
/// (smooth-step accelerations, exact closed-form integral), heading along the path, pitched with
/// it, no roll; optional on-the-spot spins add a yaw offset psi(t). Orientation
/// R = Rz(theta(s) + psi(t)) * Ry(-gamma(s)). Spins are placed where the path is straight and
/// level (moved forward by up to 10 m, or skipped).
class RobotMotion
{
   public:
    /// Drives the world's centre-line from robotStart() to robotEnd(). Throws locus::Error on
    /// invalid parameters (naming the parameter).
    RobotMotion(const World& world, const MotionParams& params);

    BodyState state(double t) const;
    Eigen::Isometry3d pose(double t) const;
    /// Total duration (s), standstills included.
    double duration() const { return duration_; }
    /// Distance driven at time t (m).
    double distance(double t) const;
    const MotionParams& params() const { return params_; }
    /// Arc lengths of the spins.
    const std::vector<double>& spins() const { return spins_; }

   private:
    struct Zone
    {
        double a, b, v;
    };
    std::vector<Zone> slowZones(double vCruise) const;
    double rampDuration(double dv) const;
    // Construction steps, in order.
    double peakSpeed() const;  ///< the cruise speed, or less on a run too short to reach it
    std::vector<Zone> mergedSlowZones(double vCruise) const;
    bool calmForSpin(double s, double rampDist, const std::vector<Zone>& zones) const;
    void placeSpins(const std::vector<Zone>& zones, double rampDist);
    void buildSpeedProfile(const std::vector<Zone>& zones, double vCruise, double rampDist);
    /// Adds one on-the-spot turn starting at t (direction `sign`); returns when it ends.
    double addSpin(double t, double sign);

    MotionParams params_;
    CentreLine line_;
    double sStart_ = 0, sEnd_ = 0;
    SmoothSteps speed_{0.0};    ///< m/s, function of t
    SmoothSteps yawRate_{0.0};  ///< rad/s, function of t
    double duration_ = 0;
    std::vector<double> spins_;
};

}  // namespace locus::simulation
