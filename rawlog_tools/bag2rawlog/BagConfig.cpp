#include "BagConfig.h"

#include <locus/common/EnumNames.h>
#include <locus/common/Error.h>
#include <locus/common/YamlParams.h>

#include <cmath>
#include <map>
#include <set>

namespace locus::bag
{
namespace
{
using node_t = mrpt::containers::yaml::node_t;

/// The keys of the map at `key` inside `parent` (empty if absent or not a map: the YamlSection
/// getter that follows reports a wrong type).
std::vector<std::string> mapKeys(const node_t* parent, const std::string& key)
{
    std::vector<std::string> keys;
    if (!parent || !parent->isMap()) return keys;
    for (const auto& kv : parent->asMap())
    {
        if (!kv.first.isScalar() || std::string(kv.first.internalAsStr()) != key) continue;
        if (!kv.second.isMap()) return keys;
        for (const auto& sub : kv.second.asMap())
            if (sub.first.isScalar()) keys.emplace_back(sub.first.internalAsStr());
    }
    return keys;
}

constexpr double kMaxOffset = 1000.0;  // m
constexpr double kMaxAngle = 7.0;      // rad (a little more than 2 pi)

/// x y z roll pitch yaw (metres, radians) of a pose section.
Eigen::Isometry3d readXyzRpy(YamlSection& s)
{
    const double x = s.getDouble("x", 0, -kMaxOffset, kMaxOffset);
    const double y = s.getDouble("y", 0, -kMaxOffset, kMaxOffset);
    const double z = s.getDouble("z", 0, -kMaxOffset, kMaxOffset);
    const double roll = s.getDouble("roll", 0, -kMaxAngle, kMaxAngle);
    const double pitch = s.getDouble("pitch", 0, -kMaxAngle, kMaxAngle);
    const double yaw = s.getDouble("yaw", 0, -kMaxAngle, kMaxAngle);
    return poseFromXyzRpy(x, y, z, roll, pitch, yaw);
}

bool validName(const std::string& n)
{
    if (n.empty() || n == "/") return false;
    for (char c : n)
        if (std::isspace(static_cast<unsigned char>(c))) return false;
    return true;
}

constexpr auto kSensorKindNames =
    makeEnumNames<SensorKind>("sensor type", {{SensorKind::Auto, "auto"},
                                              {SensorKind::PointCloud, "pointcloud"},
                                              {SensorKind::VelodyneScan, "velodyne_scan"},
                                              {SensorKind::Imu, "imu"},
                                              {SensorKind::Odometry, "odometry"}});
constexpr auto kCloudRepresentationNames = makeEnumNames<CloudRepresentation>(
    "representation", {{CloudRepresentation::Auto, "auto"},
                       {CloudRepresentation::PointCloud, "point_cloud"},
                       {CloudRepresentation::VelodynePoints, "velodyne_points"}});
constexpr auto kTimeOriginNames =
    makeEnumNames<TimeOrigin>("time origin", {{TimeOrigin::Auto, "auto"},
                                              {TimeOrigin::Relative, "relative"},
                                              {TimeOrigin::Absolute, "absolute"}});
}  // namespace

const char* toString(SensorKind k)
{
    return kSensorKindNames.name(k);
}

std::string resolveTopic(const std::string& ns, const std::string& name)
{
    if (!name.empty() && name[0] == '/') return name;
    std::string n = ns;
    while (!n.empty() && n.front() == '/') n.erase(n.begin());
    while (!n.empty() && n.back() == '/') n.pop_back();
    return n.empty() ? "/" + name : "/" + n + "/" + name;
}

std::string resolveFrame(const std::string& ns, const std::string& name)
{
    return resolveTopic(ns, name).substr(1);
}

std::string normalizeFrame(const std::string& frameId)
{
    std::size_t b = 0;
    while (b < frameId.size() && frameId[b] == '/') b++;
    return frameId.substr(b);
}

Eigen::Isometry3d poseFromXyzRpy(double x, double y, double z, double roll, double pitch,
                                 double yaw)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, z);
    return T;
}

BagConfig loadBagConfig(const std::string& path, const std::optional<std::string>& nsOverride)
{
    const mrpt::containers::yaml y = loadYamlFile(path);
    const node_t* root = &y.node();
    YamlSection top(y, path);
    BagConfig c;
    c.path = path;
    c.ns = top.getString("namespace", "");
    if (nsOverride) c.ns = *nsOverride;
    const std::string body = top.getString("body_frame", "base_link");
    if (!validName(body)) throw Error(top.where("body_frame") + ": must be a frame name");
    c.bodyFrame = resolveFrame(c.ns, body);
    c.useTfStatic = top.getBool("use_tf_static", true);
    c.tfStaticTopic = resolveTopic(c.ns, top.getString("tf_static_topic", "/tf_static"));
    c.reorderWindow = top.getDouble("reorder_window", 0.5, 0.0, 60.0);

    // frames: { <child>: {parent, x, y, z, roll, pitch, yaw} }
    YamlSection frames = top.section("frames");
    std::set<std::string> children;
    for (const std::string& name : mapKeys(root, "frames"))
    {
        YamlSection f = frames.section(name);
        StaticTransform t;
        t.child = resolveFrame(c.ns, name);
        const std::string parent = f.getString("parent", "");
        if (!validName(parent)) throw Error(f.where("parent") + ": a parent frame is required");
        t.parent = resolveFrame(c.ns, parent);
        if (t.parent == t.child)
            throw Error(f.where("parent") + ": a frame cannot be its own parent");
        t.T = readXyzRpy(f);
        t.source = frames.where(name);
        f.finish();
        if (!children.insert(t.child).second)
            throw Error(frames.where(name) + ": frame '" + t.child + "' is defined twice");
        c.frames.push_back(t);
    }
    frames.finish();

    // sensors: { <label>: {topic, type, frame, pose, required, ...} }
    YamlSection sensors = top.section("sensors");
    std::set<std::string> topics;
    for (const std::string& label : mapKeys(root, "sensors"))
    {
        YamlSection s = sensors.section(label);
        SensorConfig sc;
        sc.label = label;
        sc.key = "sensors." + label;
        const std::string topic = s.getString("topic", "");
        if (!validName(topic)) throw Error(s.where("topic") + ": a topic name is required");
        sc.topic = resolveTopic(c.ns, topic);
        if (!topics.insert(sc.topic).second)
            throw Error(s.where("topic") + ": topic '" + sc.topic + "' is used by two sensors");
        sc.kind = s.getEnum("type", SensorKind::Auto, kSensorKindNames);
        const std::string frame = s.getString("frame", "");
        if (!frame.empty()) sc.frame = resolveFrame(c.ns, frame);
        sc.required = s.getBool("required", true);
        if (s.has("pose"))
        {
            YamlSection p = s.section("pose");
            StaticTransform t;
            t.parent = resolveFrame(c.ns, p.getString("parent", body));
            t.child = sc.label;
            t.T = readXyzRpy(p);
            t.source = s.where("pose");
            p.finish();
            sc.pose = t;
        }
        sc.representation =
            s.getEnum("representation", CloudRepresentation::Auto, kCloudRepresentationNames);
        sc.intensityField = s.getString("intensity_field", "intensity");
        sc.ringField = s.getString("ring_field", "ring");
        sc.timeField = s.getString("time_field", "auto");
        sc.timeScale = s.getDouble("time_scale", 0.0, 0.0, 1e6);
        sc.timeOrigin = s.getEnum("time_origin", TimeOrigin::Auto, kTimeOriginNames);
        sc.velodyneModel = s.getEnum("velodyne_model", "VLP16", {"VLP16", "HDL32", "HDL64"});
        sc.minRange = s.getDouble("min_range", 0.5, 0.0, 1000.0);
        sc.maxRange = s.getDouble("max_range", 130.0, 0.0, 1000.0);
        if (sc.maxRange <= sc.minRange)
            throw Error(s.where("max_range") + ": must be greater than min_range");
        s.finish();
        c.sensors.push_back(sc);
    }
    sensors.finish();
    top.finish();
    if (c.sensors.empty())
        throw Error(path +
                    ": key 'sensors': at least one sensor (label: {topic: ...}) is required");
    return c;
}

}  // namespace locus::bag
