#pragma once
// A MEMS IMU (VectorNav VN-100 class) on the robot's base_link.
#include <locus/simulation/Random.h>
#include <locus/simulation/RobotMotion.h>
#include <mrpt/core/Clock.h>
#include <mrpt/obs/CObservationIMU.h>

#include <Eigen/Core>
#include <string>

namespace locus::simulation
{
struct ImuParams
{
    double rateHz = 100;
    double gyroNoise = 1e-3;         ///< rad/s, white, sigma per sample
    double gyroBias = 5e-4;          ///< rad/s, sigma of the constant turn-on bias (per axis)
    double gyroBiasWalk = 1e-5;      ///< rad/s/sqrt(s), bias random walk
    double accelNoise = 0.02;        ///< m/s^2, white, sigma per sample
    double accelBias = 0.03;         ///< m/s^2, sigma of the turn-on bias
    double accelBiasWalk = 1e-4;     ///< m/s^2/sqrt(s)
    double orientationNoise = 2e-3;  ///< rad, white noise on the reported orientation
    double gravity = 9.80665;        ///< m/s^2
};

/// Samples CObservationIMU at the body state: gyro IMU_WX..WZ = body angular velocity + bias +
/// noise; accelerometer IMU_X_ACC..Z_ACC = specific force R^T (a + g z) + bias + noise (z up, so
/// 9.8 m/s^2 on z at rest); orientation IMU_ORI_QUAT_X..W (and IMU_YAW/PITCH/ROLL) = an AHRS
/// estimate in the world frame: the true attitude with white noise and a heading error that
/// integrates the gyro bias about the vertical (roll and pitch stay referenced to gravity).
/// sensorPose is identity (the IMU is at base_link). Biases random-walk between calls: sample in
/// time order.
class ImuSimulator
{
   public:
    ImuSimulator(std::string label, const ImuParams& params, std::uint64_t seed);

    mrpt::obs::CObservationIMU::Ptr sample(const BodyState& st, mrpt::Clock::time_point stamp);

    const Eigen::Vector3d& gyroBias() const { return bg_; }
    const Eigen::Vector3d& accelBias() const { return ba_; }
    const ImuParams& params() const { return params_; }
    const std::string& label() const { return label_; }

   private:
    std::string label_;
    ImuParams params_;
    Rng rng_;
    Eigen::Vector3d bg_, ba_;
    double headingError_ = 0, lastT_ = -1;
};

}  // namespace locus::simulation
