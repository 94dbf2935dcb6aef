#pragma once
// NeBula ground truth: the odometry bag (nav_msgs/Odometry, poses of the robot in the survey map)
// -> a TUM trajectory, optionally re-expressed relative to a start pose (the dataset's fiducial
// calibration yaml) or to its own first pose, so it starts where locus-odometry starts.
#include <locus/common/Trajectory.h>

#include <string>
#include <vector>

namespace locus::nebula
{
struct GroundTruthOptions
{
    /// Topic to read; empty: the only pose topic (nav_msgs/Odometry, geometry_msgs/PoseStamped or
    /// geometry_msgs/PoseWithCovarianceStamped) of the bags.
    std::string topic;
};

/// Reads the poses of one topic from the bags, sorted by header stamp (t = header.stamp, UNIX
/// seconds; T = pose of the robot in the message's frame). Throws locus::Error naming the bag or
/// the topic.
Trajectory readGroundTruth(const std::vector<std::string>& bags, const GroundTruthOptions& opt,
                           std::string* topicUsed = nullptr);

/// Start pose T_map_start from a NeBula fiducial calibration yaml:
///   fiducial_calibration: {position: {x, y, z}, orientation: {x, y, z, w}}
/// (at the top level or under one robot-name key). Throws locus::Error naming the file and key.
Eigen::Isometry3d loadFiducialPose(const std::string& path);

/// T_i <- T_start^-1 * T_i for every pose.
void expressRelativeTo(Trajectory& traj, const Eigen::Isometry3d& T_start);

}  // namespace locus::nebula
