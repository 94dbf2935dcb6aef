#pragma once
// The bag2rawlog configuration: which topics become which MRPT observations, the body frame, and
// static extrinsics that complement (or override) the bags' /tf_static. Parsed and validated once
// from YAML (see rawlog_tools/nebula/README.md for the format).
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace locus::bag
{
/// What a topic is converted into (Auto: decided from the ROS message type in the bag).
enum class SensorKind
{
    Auto,
    PointCloud,    // sensor_msgs/PointCloud2
    VelodyneScan,  // velodyne_msgs/VelodyneScan
    Imu,           // sensor_msgs/Imu
    Odometry       // nav_msgs/Odometry
};
const char* toString(SensorKind k);

/// MRPT class a PointCloud2 becomes:
///  - PointCloud: mrpt::obs::CObservationPointCloud with a CPointsMapXYZI (x y z, intensity as
///    the exact float of the bag) or a CSimplePointsMap when the cloud has no intensity; ring and
///    per-point time are dropped (MRPT 2.5.8 points maps have no such channels).
///  - VelodynePoints: mrpt::obs::CObservationVelodyneScan with an empty packet list and its
///    `point_cloud` filled: x y z (float), intensity (uint8, rounded and clamped to 0..255),
///    laser_id = ring, timestamp = absolute time of each point (100 ns ticks).
///  - Auto: VelodynePoints if the first message of the topic has a per-point time field,
///    otherwise PointCloud.
enum class CloudRepresentation
{
    Auto,
    PointCloud,
    VelodynePoints
};

/// How per-point time values relate to the message: offsets from header.stamp (Relative) or
/// absolute UNIX times (Absolute); Auto: Absolute if |value| > 1e5 s.
enum class TimeOrigin
{
    Auto,
    Relative,
    Absolute
};

/// A static transform T_parent_child (child pose in the parent frame).
struct StaticTransform
{
    std::string parent, child;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    std::string source;  // "file: key" or "bag: /tf_static", for messages
};

struct SensorConfig
{
    std::string label;  ///< sensorLabel of the observations (the YAML key)
    std::string key;    ///< "sensors.<label>" (for error messages)
    std::string topic;  ///< resolved, with a leading '/'
    SensorKind kind = SensorKind::Auto;
    /// Resolved frame that replaces the message's frame (header.frame_id; child_frame_id for
    /// odometry); empty: use the message's.
    std::string frame;
    /// Pose of the sensor given in the config (T_parent_sensor): overrides every frame lookup.
    std::optional<StaticTransform> pose;
    bool required = true;  ///< a missing topic is an error (else only reported)

    // PointCloud2
    CloudRepresentation representation = CloudRepresentation::Auto;
    std::string intensityField = "intensity";
    std::string ringField = "ring";
    std::string timeField = "auto";  ///< "auto" (time, t, timestamp, time_stamp) or "none"
    double timeScale = 0;            ///< seconds per unit; 0 = 1e-9 for integers, 1 for floats
    TimeOrigin timeOrigin = TimeOrigin::Auto;

    // VelodyneScan
    std::string velodyneModel = "VLP16";  ///< MRPT default calibration (VLP16, HDL32, HDL64)
    double minRange = 0.5, maxRange = 130.0;
};

struct BagConfig
{
    std::string path;       ///< the config file (error messages name it)
    std::string ns;         ///< robot namespace prepended to relative topic and frame names
    std::string bodyFrame;  ///< resolved robot body frame (sensorPose is relative to it)
    bool useTfStatic = true;
    std::string tfStaticTopic = "/tf_static";
    double reorderWindow = 0.5;  ///< s of sensor time by which the output is re-sorted
    std::vector<StaticTransform> frames;
    std::vector<SensorConfig> sensors;
};

/// Loads and validates a config; `nsOverride` (e.g. from --namespace) replaces its namespace.
/// Throws locus::Error naming "<file>: key '<path>'" and the problem.
BagConfig loadBagConfig(const std::string& path, const std::optional<std::string>& nsOverride = {});

/// ROS-style name resolution: "/abs" stays, "rel" becomes "/<ns>/rel" ("/rel" if ns is empty).
std::string resolveTopic(const std::string& ns, const std::string& name);
/// Same for tf frames, which carry no leading '/': "/abs" -> "abs", "rel" -> "<ns>/rel".
std::string resolveFrame(const std::string& ns, const std::string& name);
/// A frame id as found in a message: leading '/' removed (tf2 convention).
std::string normalizeFrame(const std::string& frameId);

/// T = Rz(yaw) Ry(pitch) Rx(roll) with translation (x, y, z): the URDF/ROS rpy convention, equal
/// to mrpt::poses::CPose3D(x, y, z, yaw, pitch, roll).
Eigen::Isometry3d poseFromXyzRpy(double x, double y, double z, double roll, double pitch,
                                 double yaw);

}  // namespace locus::bag
