#include <locus/common/EnumNames.h>
#include <locus/simulation/RobotModel.h>

namespace locus::simulation
{
namespace
{
constexpr auto kRobotKindNames =
    makeEnumNames<RobotKind>("robot", {{RobotKind::Husky, "husky"}, {RobotKind::Spot, "spot"}});
}  // namespace

RobotKind parseRobotKind(const std::string& name)
{
    return kRobotKindNames.parse(name);
}

std::string toString(RobotKind kind)
{
    return kRobotKindNames.name(kind);
}

namespace
{
/// ROS xyz + rpy (roll, pitch, yaw about fixed x, y, z: R = Rz Ry Rx) as an MRPT pose.
mrpt::poses::CPose3D fromXyzRpy(double x, double y, double z, double roll, double pitch, double yaw)
{
    return mrpt::poses::CPose3D(x, y, z, yaw, pitch, roll);
}
}  // namespace

RobotModel RobotModel::husky()
{
    RobotModel r;
    r.kind = RobotKind::Husky;
    r.baseHeight = 0.15;
    r.nominalSpeed = 1.0;
    const mrpt::poses::CPose3D arch(0.114, 0, 0.225, 0, 0, 0);
    r.lidars = {
        {"lidar_top", arch + fromXyzRpy(0.038, 0, 0.405, 0, -0.005, 0.783), 0},
        {"lidar_front", arch + fromXyzRpy(0.138, -0.01, 0.285, 0, 0.445, -0.005), 12000},
        {"lidar_rear", arch + fromXyzRpy(-0.47, 0, 0.21, 0, 0.428, 3.156), 24000},
    };
    r.imuLabel = "imu";
    r.odometryLabel = "wheel_odom";
    r.odometry2dLabel = "wheel_odom_2d";
    return r;
}

RobotModel RobotModel::spot()
{
    RobotModel r;
    r.kind = RobotKind::Spot;
    r.baseHeight = 0.45;
    r.nominalSpeed = 1.0;
    r.lidars = {{"lidar", fromXyzRpy(0.290, 0, 0.343, 0, 0, -0.037), 0}};
    r.odometryLabel = "kinematic_odom";
    r.odometry.slipBias = 0.02;
    r.odometry.slipSigma = 0.02;
    r.odometry.yawNoiseDistance = 0.004;
    r.odometry.tiltNoise = 0.002;
    return r;
}

RobotModel RobotModel::make(RobotKind kind)
{
    return kind == RobotKind::Husky ? husky() : spot();
}

std::vector<std::string> RobotModel::labels() const
{
    std::vector<std::string> out;
    for (const auto& l : lidars) out.push_back(l.label);
    if (!imuLabel.empty()) out.push_back(imuLabel);
    if (!odometryLabel.empty()) out.push_back(odometryLabel);
    if (!odometry2dLabel.empty()) out.push_back(odometry2dLabel);
    return out;
}

}  // namespace locus::simulation
