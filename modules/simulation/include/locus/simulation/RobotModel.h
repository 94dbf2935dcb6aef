#pragma once
// The simulated robots: sensors, their labels and extrinsics (LOCUS_REFERENCE.md).
#include <locus/simulation/ImuSimulator.h>
#include <locus/simulation/OdometrySimulator.h>
#include <mrpt/poses/CPose3D.h>

#include <cstdint>
#include <string>
#include <vector>

namespace locus::simulation
{
enum class RobotKind
{
    Husky,  ///< 3 VLP-16 (top, front and rear pitched), IMU, wheel(-inertial) odometry
    Spot,   ///< 1 VLP-16, kinematic odometry
};
/// "husky" | "spot"; anything else throws locus::Error.
RobotKind parseRobotKind(const std::string& name);
std::string toString(RobotKind kind);

struct LidarMount
{
    std::string label;
    mrpt::poses::CPose3D pose;  ///< sensorPose: the lidar in base_link
    std::int64_t phaseUs = 0;   ///< sweep start offset (the lidars are not synchronised)
};

struct RobotModel
{
    RobotKind kind = RobotKind::Husky;
    double baseHeight = 0.15;   ///< base_link above the floor (m)
    double nominalSpeed = 1.0;  ///< m/s
    std::vector<LidarMount> lidars;
    std::string imuLabel;  ///< empty: no IMU
    ImuParams imu;
    std::string odometryLabel;    ///< CObservationRobotPose (6-DoF)
    std::string odometry2dLabel;  ///< CObservationOdometry (2-D); empty: none
    OdometryParams odometry;

    /// Husky: base_link 0.15 m above the floor; lidars on the sensor arch (arch in base_link at
    /// (0.114, 0, 0.225)): lidar_top (0.038, 0, 0.405) rpy (0, -0.005, 0.783), lidar_front
    /// (0.138, -0.01, 0.285) rpy (0, 0.445, -0.005), lidar_rear (-0.47, 0, 0.21) rpy
    /// (0, 0.428, 3.156) in the arch frame, sweeps starting 0 / 12 / 24 ms into each 0.1 s
    /// cycle; "imu" at base_link, 100 Hz; "wheel_odom" (6-DoF) and "wheel_odom_2d" (2-D) at
    /// 50 Hz, 1 % slip bias + 1 % varying slip.
    static RobotModel husky();
    /// Spot: base_link 0.45 m above the floor; "lidar" at (0.290, 0, 0.343) yaw -0.037;
    /// "kinematic_odom" (6-DoF) at 50 Hz, 2 % slip bias + 2 % varying slip.
    static RobotModel spot();
    static RobotModel make(RobotKind kind);

    /// All sensor labels (lidars, IMU, odometry).
    std::vector<std::string> labels() const;
};

}  // namespace locus::simulation
