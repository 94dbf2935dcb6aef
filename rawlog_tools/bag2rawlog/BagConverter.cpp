#include "BagConverter.h"

#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <locus/io/RawlogWriter.h>
#include <mrpt/obs/VelodyneCalibration.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <ostream>
#include <queue>
#include <sstream>

#include "RosConversions.h"

namespace locus::bag
{
namespace
{
constexpr const char* kPointCloud2 = "sensor_msgs/PointCloud2";
constexpr const char* kImu = "sensor_msgs/Imu";
constexpr const char* kOdometry = "nav_msgs/Odometry";

const char* rosTypeOf(SensorKind k)
{
    switch (k)
    {
        case SensorKind::PointCloud:
            return kPointCloud2;
        case SensorKind::VelodyneScan:
            return VelodyneScanMsg::kDataType;
        case SensorKind::Imu:
            return kImu;
        case SensorKind::Odometry:
            return kOdometry;
        default:
            return "";
    }
}

SensorKind kindOfRosType(const std::string& t)
{
    for (SensorKind k :
         {SensorKind::PointCloud, SensorKind::VelodyneScan, SensorKind::Imu, SensorKind::Odometry})
        if (t == rosTypeOf(k)) return k;
    return SensorKind::Auto;
}

std::string joinLimited(const std::vector<std::string>& v, std::size_t maxItems)
{
    std::string s;
    for (std::size_t i = 0; i < v.size() && i < maxItems; i++) s += (i ? ", " : "") + v[i];
    if (v.size() > maxItems) s += ", ... (" + std::to_string(v.size() - maxItems) + " more)";
    return s.empty() ? "none" : s;
}

/// One-line text of an exception from rosbag (its messages may span lines).
std::string oneLine(std::string s)
{
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    return s;
}

double stampSeconds(const mrpt::Clock::time_point& t)
{
    return mrpt::Clock::toDouble(t);
}
}  // namespace

std::string poseText(double x, double y, double z, double yaw, double pitch, double roll)
{
    char buf[200];
    const double d = 180.0 / M_PI;
    std::snprintf(buf, sizeof(buf), "xyz (%.4f %.4f %.4f) m, ypr (%.3f %.3f %.3f) deg", x, y, z,
                  yaw * d, pitch * d, roll * d);
    return buf;
}

std::unique_ptr<rosbag::Bag> openBag(const std::string& path)
{
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": no such bag file");
    auto bag = std::make_unique<rosbag::Bag>();
    try
    {
        bag->open(path, rosbag::bagmode::Read);
    }
    catch (const std::exception& e)
    {
        throw Error(path + ": not a readable ROS1 bag (" + oneLine(e.what()) + ")");
    }
    return bag;
}

/// The conversion state of one configured sensor.
struct SensorState
{
    SensorConfig cfg;
    SensorKind kind = SensorKind::Auto;
    std::string rosType;
    std::unique_ptr<PointCloud2Converter> cloud;
    std::map<std::string, mrpt::poses::CPose3D> poseByFrame;
    SensorReport report;
};

struct BagConverter::Impl
{
    std::vector<std::string> paths;
    std::vector<std::unique_ptr<rosbag::Bag>> bags;
    std::map<std::string, std::string> topicType;               // topic -> ROS type
    std::map<std::string, std::vector<std::size_t>> topicBags;  // topic -> bag indices
    std::vector<SensorState> sensors;
    std::map<std::string, std::size_t> sensorOfTopic;
    std::size_t tfStatic = 0, tfOverridden = 0;
};

BagConverter::BagConverter(BagConfig cfg, const std::vector<std::string>& bagPaths)
    : cfg_(std::move(cfg)), impl_(std::make_unique<Impl>())
{
    Impl& im = *impl_;
    if (bagPaths.empty()) throw Error("no input bag given");
    im.paths = bagPaths;
    for (std::size_t b = 0; b < bagPaths.size(); b++)
    {
        im.bags.push_back(openBag(bagPaths[b]));
        try
        {
            rosbag::View all(*im.bags.back());
            for (const rosbag::ConnectionInfo* c : all.getConnections())
            {
                auto it = im.topicType.find(c->topic);
                if (it != im.topicType.end() && it->second != c->datatype)
                    throw Error(bagPaths[b] + ": topic '" + c->topic + "' has type " + c->datatype +
                                " but " + it->second + " in an earlier bag");
                im.topicType[c->topic] = c->datatype;
                auto& v = im.topicBags[c->topic];
                if (v.empty() || v.back() != b) v.push_back(b);
            }
        }
        catch (const Error&)
        {
            throw;
        }
        catch (const std::exception& e)
        {
            throw Error(bagPaths[b] + ": corrupted bag index (" + oneLine(e.what()) + ")");
        }
    }

    // Frame tree: the config's frames first and locked (they override tf_static).
    for (const StaticTransform& t : cfg_.frames) tree_.add(t, true);
    if (cfg_.useTfStatic && im.topicBags.count(cfg_.tfStaticTopic))
    {
        for (std::size_t b : im.topicBags[cfg_.tfStaticTopic])
        {
            try
            {
                rosbag::View v(*im.bags[b], rosbag::TopicQuery(cfg_.tfStaticTopic));
                for (const rosbag::MessageInstance& m : v)
                {
                    const auto msg = m.instantiate<tf2_msgs::TFMessage>();
                    if (!msg)
                        throw Error(bagPaths[b] + ": topic '" + cfg_.tfStaticTopic +
                                    "' is not tf2_msgs/TFMessage (it is " + m.getDataType() + ")");
                    for (const auto& ts : msg->transforms)
                    {
                        const auto& r = ts.transform.rotation;
                        const auto& p = ts.transform.translation;
                        const double qn = std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w);
                        if (!std::isfinite(qn) || qn < 1e-6 || !std::isfinite(p.x) ||
                            !std::isfinite(p.y) || !std::isfinite(p.z))
                            throw Error(bagPaths[b] + ": " + cfg_.tfStaticTopic + ": transform " +
                                        ts.header.frame_id + " -> " + ts.child_frame_id +
                                        " is not finite or has a zero quaternion");
                        StaticTransform t;
                        t.parent = normalizeFrame(ts.header.frame_id);
                        t.child = normalizeFrame(ts.child_frame_id);
                        t.T.linear() = Eigen::Quaterniond(r.w / qn, r.x / qn, r.y / qn, r.z / qn)
                                           .toRotationMatrix();
                        t.T.translation() = Eigen::Vector3d(p.x, p.y, p.z);
                        t.source = bagPaths[b] + ": " + cfg_.tfStaticTopic;
                        im.tfStatic++;
                        if (!tree_.add(t, false)) im.tfOverridden++;
                    }
                }
            }
            catch (const Error&)
            {
                throw;
            }
            catch (const std::exception& e)
            {
                throw Error(bagPaths[b] + ": corrupted bag (" + oneLine(e.what()) + ")");
            }
        }
    }

    // Sensors: every topic must exist (unless optional) with a supported, matching type.
    std::vector<std::string> available;
    for (const auto& kv : im.topicType) available.push_back(kv.first + " [" + kv.second + "]");
    for (const SensorConfig& sc : cfg_.sensors)
    {
        SensorState st;
        st.cfg = sc;
        st.report.label = sc.label;
        st.report.topic = sc.topic;
        const std::string where = cfg_.path + ": key '" + sc.key;
        const auto it = im.topicType.find(sc.topic);
        if (it == im.topicType.end())
        {
            if (sc.required)
                throw Error(where + ".topic': topic '" + sc.topic +
                            "' is not in the input bags (they have: " + joinLimited(available, 12) +
                            "); set 'required: false' to allow it");
            st.kind = sc.kind;
            im.sensors.push_back(std::move(st));
            continue;
        }
        st.report.found = true;
        st.rosType = it->second;
        st.report.rosType = it->second;
        const SensorKind fromBag = kindOfRosType(it->second);
        if (fromBag == SensorKind::Auto)
            throw Error(where + ".topic': topic '" + sc.topic + "' has type " + it->second +
                        ", which bag2rawlog does not convert (supported: " + kPointCloud2 + ", " +
                        VelodyneScanMsg::kDataType + ", " + kImu + ", " + kOdometry + ")");
        if (sc.kind != SensorKind::Auto && sc.kind != fromBag)
            throw Error(where + ".type': '" + toString(sc.kind) + "' expects " +
                        rosTypeOf(sc.kind) + " but topic '" + sc.topic + "' is " + it->second);
        st.kind = fromBag;
        if (st.kind == SensorKind::PointCloud)
            st.cloud = std::make_unique<PointCloud2Converter>(sc);
        if (st.kind == SensorKind::VelodyneScan &&
            mrpt::obs::VelodyneCalibration::LoadDefaultCalibration(sc.velodyneModel).empty())
            throw Error(where + ".velodyne_model': MRPT has no default calibration for '" +
                        sc.velodyneModel + "'");
        if (sc.pose && !tree_.lookup(cfg_.bodyFrame, sc.pose->parent))
            throw Error(where + ".pose.parent': frame '" + sc.pose->parent +
                        "' is not connected to the body frame '" + cfg_.bodyFrame + "'");
        if (!sc.frame.empty() && !tree_.lookup(cfg_.bodyFrame, sc.frame))
            throw Error(where + ".frame': frame '" + sc.frame +
                        "' is not connected to the body frame '" + cfg_.bodyFrame +
                        "' (known frames: " + joinLimited(tree_.frames(), 20) + ")");
        im.sensorOfTopic[sc.topic] = im.sensors.size();
        im.sensors.push_back(std::move(st));
    }
}

BagConverter::~BagConverter() = default;

ConversionReport BagConverter::convert(const std::string& outRawlog, std::ostream* progress)
{
    Impl& im = *impl_;
    ConversionReport rep;
    RawlogWriter writer(outRawlog);

    // Sensor pose of a message, from the config pose, the config frame or the message frame.
    auto sensorPoseOf = [&](SensorState& st, const std::string& msgFrame,
                            std::size_t bag) -> const mrpt::poses::CPose3D&
    {
        const std::string frame = st.cfg.pose             ? std::string("@pose")
                                  : !st.cfg.frame.empty() ? st.cfg.frame
                                                          : normalizeFrame(msgFrame);
        auto it = st.poseByFrame.find(frame);
        if (it != st.poseByFrame.end()) return it->second;
        std::optional<Eigen::Isometry3d> T;
        if (st.cfg.pose)
            T = *tree_.lookup(cfg_.bodyFrame, st.cfg.pose->parent) * st.cfg.pose->T;
        else if (frame.empty() && st.kind == SensorKind::Odometry)
            T = Eigen::Isometry3d::Identity();  // no child frame: the odometry is of the body
        else
            T = tree_.lookup(cfg_.bodyFrame, frame);
        if (!T)
            throw Error(cfg_.path + ": key '" + st.cfg.key + "': frame '" + frame + "' of topic '" +
                        st.cfg.topic + "' (in " + im.paths[bag] +
                        ") is not connected to the body frame '" + cfg_.bodyFrame +
                        "' (known frames: " + joinLimited(tree_.frames(), 20) +
                        "); add it under 'frames' or give the sensor a 'frame' or 'pose'");
        const mrpt::poses::CPose3D p = toCPose3D(*T);
        st.report.sensorPose = poseText(p.x(), p.y(), p.z(), p.yaw(), p.pitch(), p.roll());
        return st.poseByFrame.emplace(frame, p).first->second;
    };

    // Reorder buffer: min-heap on (sensor time, arrival order).
    struct Pending
    {
        int64_t ticks;
        std::size_t seq;
        mrpt::obs::CObservation::Ptr obs;
        bool operator>(const Pending& o) const
        {
            return ticks != o.ticks ? ticks > o.ticks : seq > o.seq;
        }
    };
    std::priority_queue<Pending, std::vector<Pending>, std::greater<Pending>> queue;
    const int64_t window = std::llround(cfg_.reorderWindow * 1e7);
    int64_t newest = std::numeric_limits<int64_t>::min();
    int64_t lastWritten = std::numeric_limits<int64_t>::min();
    std::size_t seq = 0;
    auto writeTop = [&]()
    {
        const Pending& p = queue.top();
        if (p.ticks < lastWritten) rep.late++;
        lastWritten = std::max(lastWritten, p.ticks);
        if (rep.written == 0) rep.firstStamp = stampSeconds(p.obs->timestamp);
        rep.lastStamp = std::max(rep.lastStamp, stampSeconds(p.obs->timestamp));
        writer.write(p.obs);
        rep.written++;
        queue.pop();
    };

    // One cursor per bag over its configured topics; merged by record time.
    struct Cursor
    {
        std::unique_ptr<rosbag::View> view;
        rosbag::View::iterator it, end;
    };
    std::vector<Cursor> cursors(im.bags.size());
    std::size_t total = 0;
    for (std::size_t b = 0; b < im.bags.size(); b++)
    {
        std::vector<std::string> topics;
        for (const auto& kv : im.sensorOfTopic)
        {
            const auto& bagsOf = im.topicBags[kv.first];
            if (std::find(bagsOf.begin(), bagsOf.end(), b) != bagsOf.end())
                topics.push_back(kv.first);
        }
        if (topics.empty()) continue;
        try
        {
            cursors[b].view =
                std::make_unique<rosbag::View>(*im.bags[b], rosbag::TopicQuery(topics));
            total += cursors[b].view->size();
            cursors[b].it = cursors[b].view->begin();
            cursors[b].end = cursors[b].view->end();
        }
        catch (const std::exception& e)
        {
            throw Error(im.paths[b] + ": corrupted bag (" + oneLine(e.what()) + ")");
        }
    }
    using HeapItem = std::pair<ros::Time, std::size_t>;  // (record time, bag)
    std::priority_queue<HeapItem, std::vector<HeapItem>, std::greater<HeapItem>> heap;
    for (std::size_t b = 0; b < cursors.size(); b++)
        if (cursors[b].view && cursors[b].it != cursors[b].end)
            heap.emplace(cursors[b].it->getTime(), b);

    std::vector<uint8_t> raw;
    VelodyneScanMsg vscan;
    std::size_t done = 0, nextProgress = 0;
    while (!heap.empty())
    {
        const std::size_t b = heap.top().second;
        heap.pop();
        Cursor& cur = cursors[b];
        try
        {
            const rosbag::MessageInstance& m = *cur.it;
            SensorState& st = im.sensors[im.sensorOfTopic.at(m.getTopic())];
            st.report.messages++;
            std::string problem;
            mrpt::obs::CObservation::Ptr obs;
            switch (st.kind)
            {
                case SensorKind::PointCloud:
                {
                    const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
                    if (msg)
                        obs = st.cloud->convert(*msg, sensorPoseOf(st, msg->header.frame_id, b),
                                                problem);
                    break;
                }
                case SensorKind::Imu:
                {
                    const auto msg = m.instantiate<sensor_msgs::Imu>();
                    if (msg)
                        obs = imuToObservation(*msg, st.cfg.label,
                                               sensorPoseOf(st, msg->header.frame_id, b));
                    break;
                }
                case SensorKind::Odometry:
                {
                    const auto msg = m.instantiate<nav_msgs::Odometry>();
                    if (msg)
                        obs = odometryToObservation(
                            *msg, st.cfg.label, sensorPoseOf(st, msg->child_frame_id, b), problem);
                    break;
                }
                case SensorKind::VelodyneScan:
                {
                    if (m.getMD5Sum() != VelodyneScanMsg::kMd5)
                    {
                        problem =
                            "VelodyneScan with an unknown definition (md5 " + m.getMD5Sum() + ")";
                        break;
                    }
                    raw.resize(m.size());
                    ros::serialization::OStream os(raw.data(), uint32_t(raw.size()));
                    m.write(os);
                    if (parseVelodyneScan(raw.data(), raw.size(), vscan, problem))
                        obs = velodyneScanToObservation(vscan, st.cfg,
                                                        sensorPoseOf(st, vscan.frameId, b));
                    break;
                }
                default:
                    break;
            }
            if (!obs && problem.empty()) problem = "message could not be decoded as " + st.rosType;
            if (!obs)
            {
                st.report.skipped++;
                if (st.report.firstProblem.empty())
                {
                    char t[40];
                    std::snprintf(t, sizeof(t), "%.6f", m.getTime().toSec());
                    st.report.firstProblem = im.paths[b] + " at record time " + t + ": " + problem;
                }
            }
            else
            {
                st.report.written++;
                const int64_t ticks = obs->timestamp.time_since_epoch().count();
                queue.push(Pending{ticks, seq++, obs});
                newest = std::max(newest, ticks);
                while (!queue.empty() && queue.top().ticks <= newest - window) writeTop();
            }
            ++cur.it;
            if (cur.it != cur.end) heap.emplace(cur.it->getTime(), b);
        }
        catch (const Error&)
        {
            throw;
        }
        catch (const std::exception& e)
        {
            throw Error(im.paths[b] + ": corrupted bag (" + oneLine(e.what()) + ")");
        }
        done++;
        if (progress && total > 0 && done >= nextProgress)
        {
            *progress << "\r[bag2rawlog] " << (100 * done / total) << "% (" << done << " of "
                      << total << " messages)" << std::flush;
            nextProgress = done + std::max<std::size_t>(1, total / 50);
        }
    }
    while (!queue.empty()) writeTop();
    writer.close();
    if (progress && total > 0) *progress << "\n";

    rep.tfStaticTransforms = im.tfStatic;
    rep.tfOverriddenByConfig = im.tfOverridden;
    for (SensorState& st : im.sensors)
    {
        SensorReport r = st.report;
        switch (st.kind)
        {
            case SensorKind::PointCloud:
            {
                const auto rp = st.cloud->representation();
                r.mrptClass = rp == CloudRepresentation::VelodynePoints
                                  ? "CObservationVelodyneScan (point_cloud)"
                              : rp == CloudRepresentation::PointCloud
                                  ? "CObservationPointCloud"
                                  : "CObservationPointCloud or CObservationVelodyneScan";
                std::string n;
                if (st.cloud->droppedNonFinite())
                    n +=
                        std::to_string(st.cloud->droppedNonFinite()) + " non-finite points dropped";
                if (st.cloud->intensityChanged())
                    n += std::string(n.empty() ? "" : "; ") +
                         std::to_string(st.cloud->intensityChanged()) +
                         " intensities rounded/clamped to uint8";
                if (!st.cloud->droppedFields().empty())
                    n += std::string(n.empty() ? "" : "; ") +
                         "fields not kept: " + st.cloud->droppedFields() +
                         " (use representation: velodyne_points to keep them)";
                r.notes = n;
                break;
            }
            case SensorKind::VelodyneScan:
                r.mrptClass = "CObservationVelodyneScan (packets)";
                break;
            case SensorKind::Imu:
                r.mrptClass = "CObservationIMU";
                break;
            case SensorKind::Odometry:
                r.mrptClass = "CObservationRobotPose";
                break;
            default:
                r.mrptClass = "-";
        }
        rep.sensors.push_back(r);
    }
    return rep;
}

void BagConverter::describeBags(const std::vector<std::string>& bagPaths, std::ostream& out)
{
    for (const std::string& path : bagPaths)
    {
        const auto bag = openBag(path);
        try
        {
            rosbag::View all(*bag);
            char span[120];
            std::snprintf(span, sizeof(span), "%.3f .. %.3f (%.1f s)", all.getBeginTime().toSec(),
                          all.getEndTime().toSec(),
                          (all.getEndTime() - all.getBeginTime()).toSec());
            out << path << ": " << all.size() << " messages, record time " << span << "\n";
            std::map<std::string, std::string> types;
            for (const rosbag::ConnectionInfo* c : all.getConnections())
                types[c->topic] = c->datatype;
            for (const auto& kv : types)
            {
                rosbag::View v(*bag, rosbag::TopicQuery(kv.first));
                out << "  " << kv.first << "  " << kv.second << "  " << v.size() << " msgs\n";
                if (kv.second != "tf2_msgs/TFMessage") continue;
                for (const rosbag::MessageInstance& m : v)
                {
                    const auto msg = m.instantiate<tf2_msgs::TFMessage>();
                    if (!msg) continue;
                    for (const auto& ts : msg->transforms)
                    {
                        const auto& p = ts.transform.translation;
                        char buf[160];
                        std::snprintf(buf, sizeof(buf), "xyz (%.4f %.4f %.4f)", p.x, p.y, p.z);
                        out << "    " << ts.header.frame_id << " -> " << ts.child_frame_id << "  "
                            << buf << "\n";
                    }
                    if (kv.first != "/tf_static") break;  // dynamic tf: first message only
                }
            }
        }
        catch (const std::exception& e)
        {
            throw Error(path + ": corrupted bag (" + oneLine(e.what()) + ")");
        }
    }
}

}  // namespace locus::bag
