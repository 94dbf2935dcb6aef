#pragma once
// Dead-reckoning odometry (wheel or legged kinematics) with slip.
#include <locus/simulation/Random.h>
#include <locus/simulation/RobotMotion.h>
#include <mrpt/core/Clock.h>
#include <mrpt/obs/CObservation.h>
#include <mrpt/poses/CPose2D.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace locus::simulation
{
struct OdometryParams
{
    double rateHz = 50;
    double slipBias = 0.01;           ///< constant relative over-estimate of the distance (slip)
    double slipSigma = 0.01;          ///< sigma of the slowly varying slip (Ornstein-Uhlenbeck)
    double slipTimeConstant = 5;      ///< s, correlation time of the varying slip
    double lateralNoise = 0.003;      ///< m/sqrt(m): sideways random walk per distance travelled
    double verticalNoise = 0.003;     ///< m/sqrt(m)
    double yawNoiseDistance = 0.002;  ///< rad/sqrt(m): heading random walk per distance
    double yawNoiseTurn = 0.01;       ///< rad/sqrt(rad): heading random walk per angle turned
    double tiltNoise = 0.001;         ///< rad/sqrt(m): pitch / roll random walk per distance
};

/// Integrates the true body motion between samples, corrupted by slip and random walks, from
/// the run's start pose (the world origin). Each sample yields:
///  - a 6-DoF mrpt::obs::CObservationRobotPose (label6d): the dead-reckoned pose with a
///    covariance that grows with the accumulated step variances (diagonal, MRPT order
///    x y z yaw pitch roll, in the body frame: an approximation documented as such);
///  - optionally a 2-D mrpt::obs::CObservationOdometry (label2d): x, y, yaw integrated from the
///    same noisy planar increments (forward/sideways distance and yaw change, ignoring pitch,
///    as a 2-D wheel odometry does), with the local velocities (TTwist2D).
/// Call in time order.
class OdometrySimulator
{
   public:
    OdometrySimulator(std::string label6d, std::string label2d, const OdometryParams& params,
                      std::uint64_t seed);

    void sample(const BodyState& st, mrpt::Clock::time_point stamp,
                std::vector<mrpt::obs::CObservation::Ptr>& out);

    const Eigen::Isometry3d& pose() const { return odom_; }
    const OdometryParams& params() const { return params_; }
    const std::string& label6d() const { return label6d_; }
    const std::string& label2d() const { return label2d_; }

   private:
    std::string label6d_, label2d_;
    OdometryParams params_;
    Rng rng_;
    bool first_ = true;
    double lastT_ = 0, slip_ = 0;
    Eigen::Isometry3d lastTrue_ = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d odom_ = Eigen::Isometry3d::Identity();
    mrpt::poses::CPose2D odom2d_;
    Eigen::Matrix<double, 6, 1> var_ = Eigen::Matrix<double, 6, 1>::Zero();
};

}  // namespace locus::simulation
