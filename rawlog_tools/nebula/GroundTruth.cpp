#include "GroundTruth.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <locus/common/Error.h>
#include <locus/common/YamlParams.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "BagConverter.h"

namespace locus::nebula
{
namespace
{
const std::set<std::string> kPoseTypes = {"nav_msgs/Odometry", "geometry_msgs/PoseStamped",
                                          "geometry_msgs/PoseWithCovarianceStamped"};

std::string oneLine(std::string s)
{
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    return s;
}

/// False if the pose is not finite or its quaternion is zero.
bool toPose(const geometry_msgs::Pose& p, Eigen::Isometry3d& T)
{
    const auto& q = p.orientation;
    const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    if (!std::isfinite(n) || n < 1e-6 || !std::isfinite(p.position.x) ||
        !std::isfinite(p.position.y) || !std::isfinite(p.position.z))
        return false;
    T.setIdentity();
    T.linear() = Eigen::Quaterniond(q.w / n, q.x / n, q.y / n, q.z / n).toRotationMatrix();
    T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    return true;
}
}  // namespace

Trajectory readGroundTruth(const std::vector<std::string>& bags, const GroundTruthOptions& opt,
                           std::string* topicUsed)
{
    if (bags.empty()) throw Error("no ground-truth bag given");
    std::vector<std::unique_ptr<rosbag::Bag>> open;
    std::map<std::string, std::string> poseTopics, allTopics;
    for (const std::string& path : bags)
    {
        open.push_back(bag::openBag(path));
        try
        {
            rosbag::View v(*open.back());
            for (const rosbag::ConnectionInfo* c : v.getConnections())
            {
                allTopics[c->topic] = c->datatype;
                if (kPoseTypes.count(c->datatype)) poseTopics[c->topic] = c->datatype;
            }
        }
        catch (const std::exception& e)
        {
            throw Error(path + ": corrupted bag index (" + oneLine(e.what()) + ")");
        }
    }
    std::string topic = opt.topic;
    std::string list;
    for (const auto& kv : poseTopics) list += (list.empty() ? "" : ", ") + kv.first;
    if (topic.empty())
    {
        if (poseTopics.size() != 1)
            throw Error(bags.front() + ": " +
                        (poseTopics.empty()
                             ? std::string("no pose topic (nav_msgs/Odometry, "
                                           "geometry_msgs/PoseStamped) in the bags")
                             : "several pose topics (" + list + "): choose one with --topic"));
        topic = poseTopics.begin()->first;
    }
    else
    {
        if (topic[0] != '/') topic = "/" + topic;
        if (!allTopics.count(topic))
            throw Error("--topic: '" + topic + "' is not in the bags (pose topics: " +
                        (list.empty() ? "none" : list) + ")");
        if (!poseTopics.count(topic))
            throw Error("--topic: '" + topic + "' is " + allTopics[topic] +
                        ", not a pose message (nav_msgs/Odometry, geometry_msgs/PoseStamped)");
    }
    if (topicUsed) *topicUsed = topic;

    Trajectory traj;
    for (std::size_t b = 0; b < open.size(); b++)
    {
        try
        {
            rosbag::View v(*open[b], rosbag::TopicQuery(topic));
            for (const rosbag::MessageInstance& m : v)
            {
                StampedPose sp;
                ros::Time stamp;
                bool ok = false;
                if (const auto o = m.instantiate<nav_msgs::Odometry>())
                {
                    stamp = o->header.stamp;
                    ok = toPose(o->pose.pose, sp.T);
                }
                else if (const auto ps = m.instantiate<geometry_msgs::PoseStamped>())
                {
                    stamp = ps->header.stamp;
                    ok = toPose(ps->pose, sp.T);
                }
                else if (const auto pc = m.instantiate<geometry_msgs::PoseWithCovarianceStamped>())
                {
                    stamp = pc->header.stamp;
                    ok = toPose(pc->pose.pose, sp.T);
                }
                if (!ok)
                    throw Error(bags[b] + ": " + topic + ": pose at record time " +
                                std::to_string(m.getTime().toSec()) +
                                " is not finite or has a zero quaternion");
                sp.t = double(stamp.sec) + 1e-9 * double(stamp.nsec);
                traj.push_back(sp);
            }
        }
        catch (const Error&)
        {
            throw;
        }
        catch (const std::exception& e)
        {
            throw Error(bags[b] + ": corrupted bag (" + oneLine(e.what()) + ")");
        }
    }
    if (traj.empty()) throw Error(bags.front() + ": topic '" + topic + "' has no messages");
    std::stable_sort(traj.begin(), traj.end(),
                     [](const StampedPose& a, const StampedPose& b) { return a.t < b.t; });
    return traj;
}

Eigen::Isometry3d loadFiducialPose(const std::string& path)
{
    const mrpt::containers::yaml y = loadYamlFile(path);
    YamlSection top(y, path);
    YamlSection fid = [&]() -> YamlSection
    {
        if (top.has("fiducial_calibration")) return top.section("fiducial_calibration");
        // One robot-name key above it (e.g. "husky4: {fiducial_calibration: ...}").
        if (y.isMap() && y.asMap().size() == 1 && y.asMap().begin()->second.isMap())
        {
            const std::string ns(y.asMap().begin()->first.internalAsStr());
            YamlSection robot = top.section(ns);
            if (robot.has("fiducial_calibration")) return robot.section("fiducial_calibration");
        }
        throw Error(path +
                    ": key 'fiducial_calibration': missing (expected "
                    "fiducial_calibration: {position: {x, y, z}, orientation: {x, y, z, "
                    "w}})");
    }();
    if (!fid.has("position")) throw Error(fid.where("position") + ": missing");
    if (!fid.has("orientation")) throw Error(fid.where("orientation") + ": missing");
    YamlSection p = fid.section("position"), o = fid.section("orientation");
    const double big = 1e7;
    const double x = p.getDouble("x", 0, -big, big), yy = p.getDouble("y", 0, -big, big),
                 z = p.getDouble("z", 0, -big, big);
    const double qx = o.getDouble("x", 0, -1.01, 1.01), qy = o.getDouble("y", 0, -1.01, 1.01),
                 qz = o.getDouble("z", 0, -1.01, 1.01), qw = o.getDouble("w", 1, -1.01, 1.01);
    p.finish();
    o.finish();
    fid.finish();
    const Eigen::Quaterniond q(qw, qx, qy, qz);
    if (std::abs(q.norm() - 1.0) > 1e-3)
        throw Error(fid.where("orientation") + ": quaternion is not unit (norm " +
                    std::to_string(q.norm()) + ")");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, yy, z);
    return T;
}

void expressRelativeTo(Trajectory& traj, const Eigen::Isometry3d& T_start)
{
    const Eigen::Isometry3d inv = T_start.inverse();
    for (StampedPose& p : traj) p.T = inv * p.T;
}

}  // namespace locus::nebula
