// The pieces of bag2rawlog with exact answers, no bag needed: covariance reordering, frame-tree
// chaining and overrides, name resolution, time conversion, PointCloud2 decoding of unusual and
// malformed layouts, VelodyneScan parsing, config validation.
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationVelodyneScan.h>

#include <cstring>
#include <limits>

#include "BagConfig.h"
#include "FrameTree.h"
#include "RosConversions.h"
#include "bag_scenario.h"

using namespace locus::bag;

namespace
{
StaticTransform tf(const std::string& parent, const std::string& child, double x, double y,
                   double z, double roll, double pitch, double yaw)
{
    StaticTransform t;
    t.parent = parent;
    t.child = child;
    t.T = poseFromXyzRpy(x, y, z, roll, pitch, yaw);
    t.source = "test";
    return t;
}

sensor_msgs::PointField field(const std::string& name, uint32_t offset, uint8_t type)
{
    sensor_msgs::PointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    return f;
}

template <class T>
void putLE(std::vector<uint8_t>& d, std::size_t at, T v)
{
    std::memcpy(d.data() + at, &v, sizeof(T));
}

/// A 2-point cloud: x y z float32 at 0/4/8, intensity float32 at 12, point_step 16.
sensor_msgs::PointCloud2 twoPoints()
{
    sensor_msgs::PointCloud2 m;
    m.header.stamp.sec = 1600000000;
    m.header.stamp.nsec = 123456789;
    m.height = 1;
    m.width = 2;
    m.point_step = 16;
    m.row_step = 32;
    m.fields = {field("x", 0, sensor_msgs::PointField::FLOAT32),
                field("y", 4, sensor_msgs::PointField::FLOAT32),
                field("z", 8, sensor_msgs::PointField::FLOAT32),
                field("intensity", 12, sensor_msgs::PointField::FLOAT32)};
    m.data.assign(32, 0);
    for (int j = 0; j < 2; j++)
    {
        putLE<float>(m.data, 16 * j + 0, 1.5f + j);
        putLE<float>(m.data, 16 * j + 4, -2.0f);
        putLE<float>(m.data, 16 * j + 8, 0.25f);
        putLE<float>(m.data, 16 * j + 12, 300.5f);
    }
    return m;
}
}  // namespace

TEST(BagUnits, CovarianceIsASymmetricPermutationOfTheRotationBlock)
{
    double ros[36];
    for (int i = 0; i < 36; i++) ros[i] = i;  // distinct entries: every source is identifiable
    const auto m = rosPoseCovarianceToMrpt(ros);
    const int p[6] = {0, 1, 2, 5, 4, 3};
    for (int r = 0; r < 6; r++)
        for (int c = 0; c < 6; c++) EXPECT_EQ(m(r, c), p[r] * 6 + p[c]) << r << "," << c;
    // Only a yaw (ROS rotZ) variance: MRPT puts it at index 3; roll (rotX) goes to 5.
    double only[36] = {};
    only[5 * 6 + 5] = 4.0;
    only[3 * 6 + 3] = 9.0;
    only[0 * 6 + 5] = only[5 * 6 + 0] = 0.5;  // x-yaw correlation
    const auto o = rosPoseCovarianceToMrpt(only);
    EXPECT_EQ(o(3, 3), 4.0);
    EXPECT_EQ(o(5, 5), 9.0);
    EXPECT_EQ(o(0, 3), 0.5);
    EXPECT_EQ(o(3, 0), 0.5);
    EXPECT_EQ(o(4, 4), 0.0);
}

TEST(BagUnits, FrameTreeChainsBothWaysAndConfigOverridesTf)
{
    FrameTree t;
    t.add(tf("base_link", "arch", 0.114, 0, 0.225, 0, 0, 0), false);
    t.add(tf("arch", "velodyne", 0.038, 0, 0.405, 0, -0.005, 0.783), false);
    t.add(tf("base_link", "imu", 1, 2, 3, 0.1, 0.2, 0.3), false);
    const Eigen::Isometry3d expected = poseFromXyzRpy(0.114, 0, 0.225, 0, 0, 0) *
                                       poseFromXyzRpy(0.038, 0, 0.405, 0, -0.005, 0.783);
    ASSERT_TRUE(t.lookup("base_link", "velodyne"));
    EXPECT_LT(
        (t.lookup("base_link", "velodyne")->matrix() - expected.matrix()).cwiseAbs().maxCoeff(),
        1e-15);
    // Reverse direction and across branches.
    EXPECT_LT((t.lookup("velodyne", "base_link")->matrix() - expected.inverse().matrix())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-15);
    const Eigen::Isometry3d imuToVel = poseFromXyzRpy(1, 2, 3, 0.1, 0.2, 0.3).inverse() * expected;
    EXPECT_LT((t.lookup("imu", "velodyne")->matrix() - imuToVel.matrix()).cwiseAbs().maxCoeff(),
              1e-12);
    EXPECT_TRUE(t.lookup("base_link", "base_link"));
    EXPECT_FALSE(t.lookup("base_link", "unknown"));
    EXPECT_FALSE(t.lookup("unknown", "other"));
    // A locked (config) transform is not replaced by a later tf one; an unlocked one is.
    EXPECT_TRUE(t.add(tf("base_link", "arch", 9, 9, 9, 0, 0, 0), true));
    EXPECT_FALSE(t.add(tf("base_link", "arch", 0.114, 0, 0.225, 0, 0, 0), false));
    EXPECT_NEAR(t.lookup("base_link", "arch")->translation().x(), 9.0, 0);
    EXPECT_TRUE(t.add(tf("base_link", "imu", 0, 0, 0, 0, 0, 0), false));
    EXPECT_NEAR(t.lookup("base_link", "imu")->translation().norm(), 0.0, 0);
    // Cycles are not connected (and do not hang).
    FrameTree c;
    c.add(tf("a", "b", 1, 0, 0, 0, 0, 0), false);
    c.add(tf("b", "a", 1, 0, 0, 0, 0, 0), false);
    EXPECT_FALSE(c.lookup("a", "b"));
}

TEST(BagUnits, RosStyleNameResolution)
{
    EXPECT_EQ(resolveTopic("husky4", "velodyne_points"), "/husky4/velodyne_points");
    EXPECT_EQ(resolveTopic("/husky4/", "vn100/imu"), "/husky4/vn100/imu");
    EXPECT_EQ(resolveTopic("husky4", "/tf_static"), "/tf_static");
    EXPECT_EQ(resolveTopic("", "velodyne_points"), "/velodyne_points");
    EXPECT_EQ(resolveFrame("husky4", "base_link"), "husky4/base_link");
    EXPECT_EQ(resolveFrame("husky4", "/base_link"), "base_link");
    EXPECT_EQ(resolveFrame("", "arch"), "arch");
    EXPECT_EQ(normalizeFrame("/husky4/velodyne"), "husky4/velodyne");
}

TEST(BagUnits, RosTimeToMrptClockIsExactTo100ns)
{
    const auto t = toMrptTime(1600000000u, 123456789u);
    EXPECT_EQ(t.time_since_epoch().count(),
              locus::test::bag::kEpochTicks + 16000000000000000LL + 1234567LL);  // 89 ns dropped
    EXPECT_NEAR(mrpt::Clock::toDouble(t), 1600000000.1234567, 1e-6);
    EXPECT_EQ(toMrptTime(0u, 0u).time_since_epoch().count(),
              mrpt::Clock::fromDouble(0.0).time_since_epoch().count());
    EXPECT_EQ(toMrptTime(1600000000.25).time_since_epoch().count(),
              toMrptTime(1600000000u, 250000000u).time_since_epoch().count());
}

TEST(BagUnits, PointCloud2IntensityKeptExactlyInXyzi)
{
    SensorConfig cfg;
    cfg.label = "l";
    PointCloud2Converter conv(cfg);
    std::string problem;
    const auto obs =
        conv.convert(twoPoints(), mrpt::poses::CPose3D(1, 2, 3, 0.1, 0.2, 0.3), problem);
    ASSERT_TRUE(obs) << problem;
    EXPECT_EQ(conv.representation(), CloudRepresentation::PointCloud);  // no time field
    const auto pc = std::dynamic_pointer_cast<mrpt::obs::CObservationPointCloud>(obs);
    ASSERT_TRUE(pc);
    const auto m = std::dynamic_pointer_cast<mrpt::maps::CPointsMapXYZI>(pc->pointcloud);
    ASSERT_TRUE(m);
    ASSERT_EQ(m->size(), 2u);
    EXPECT_EQ(m->getPointsBufferRef_x()[1], 2.5f);
    EXPECT_EQ(m->getPointsBufferRef_intensity()[0], 300.5f);  // not divided by 255, not clamped
    EXPECT_EQ(pc->sensorLabel, "l");
    EXPECT_NEAR(pc->sensorPose.yaw(), 0.1, 1e-12);
}

TEST(BagUnits, PointCloud2VelodynePointsClampsIntensityAndAbsoluteTime)
{
    SensorConfig cfg;
    cfg.label = "l";
    cfg.representation = CloudRepresentation::VelodynePoints;
    cfg.timeField = "stamp";
    auto msg = twoPoints();
    // Append an absolute float64 time field "stamp" at offset 16 (point_step 24).
    std::vector<uint8_t> d(48, 0);
    for (int j = 0; j < 2; j++)
    {
        std::memcpy(d.data() + 24 * j, msg.data.data() + 16 * j, 16);
        putLE<double>(d, 24 * j + 16, 1600000000.5 + 0.25 * j);
    }
    msg.data = d;
    msg.point_step = 24;
    msg.row_step = 48;
    msg.fields.push_back(field("stamp", 16, sensor_msgs::PointField::FLOAT64));
    PointCloud2Converter conv(cfg);
    std::string problem;
    const auto obs = conv.convert(msg, mrpt::poses::CPose3D(), problem);
    ASSERT_TRUE(obs) << problem;
    const auto v = std::dynamic_pointer_cast<mrpt::obs::CObservationVelodyneScan>(obs);
    ASSERT_TRUE(v);
    ASSERT_EQ(v->point_cloud.size(), 2u);
    EXPECT_EQ(v->point_cloud.intensity[0], 255);  // 300.5 clamped
    EXPECT_EQ(conv.intensityChanged(), 2u);
    EXPECT_TRUE(v->point_cloud.laser_id.empty());  // no ring field
    ASSERT_EQ(v->point_cloud.timestamp.size(), 2u);
    EXPECT_EQ(v->point_cloud.timestamp[1].time_since_epoch().count(),
              toMrptTime(1600000000u, 750000000u).time_since_epoch().count());
}

TEST(BagUnits, MalformedPointCloud2IsRejectedWithAReason)
{
    SensorConfig cfg;
    cfg.label = "l";
    std::string problem;
    {
        PointCloud2Converter conv(cfg);
        auto m = twoPoints();
        m.data.resize(20);
        EXPECT_FALSE(conv.convert(m, {}, problem));
        EXPECT_NE(problem.find("shorter than its layout"), std::string::npos) << problem;
    }
    {
        PointCloud2Converter conv(cfg);
        auto m = twoPoints();
        m.fields.erase(m.fields.begin() + 2);  // no z
        problem.clear();
        EXPECT_FALSE(conv.convert(m, {}, problem));
        EXPECT_NE(problem.find("without x, y and z"), std::string::npos) << problem;
    }
    {
        PointCloud2Converter conv(cfg);
        auto m = twoPoints();
        m.fields[3].offset = 14;  // float32 at 14..17 overruns point_step 16
        problem.clear();
        EXPECT_FALSE(conv.convert(m, {}, problem));
        EXPECT_NE(problem.find("field 'intensity'"), std::string::npos) << problem;
    }
    {
        PointCloud2Converter conv(cfg);
        auto m = twoPoints();
        putLE<float>(m.data, 4, std::numeric_limits<float>::infinity());
        problem.clear();
        const auto obs = conv.convert(m, {}, problem);
        ASSERT_TRUE(obs);
        EXPECT_EQ(conv.droppedNonFinite(), 1u);
    }
}

TEST(BagUnits, VelodyneScanParsingDetectsTruncation)
{
    // Header(seq, stamp 7.5 s, frame "v"), 1 packet (stamp, 1206 bytes).
    std::vector<uint8_t> b;
    auto u32 = [&](uint32_t v)
    {
        const auto* p = reinterpret_cast<const uint8_t*>(&v);
        b.insert(b.end(), p, p + 4);
    };
    u32(0);
    u32(7);
    u32(500000000);
    u32(1);
    b.push_back('v');
    u32(1);
    u32(7);
    u32(600000000);
    for (int i = 0; i < 1206; i++) b.push_back(uint8_t(i));
    VelodyneScanMsg msg;
    std::string problem;
    ASSERT_TRUE(parseVelodyneScan(b.data(), b.size(), msg, problem)) << problem;
    EXPECT_EQ(msg.frameId, "v");
    EXPECT_EQ(msg.packets(), 1u);
    EXPECT_EQ(msg.nsec, 500000000u);
    EXPECT_EQ(msg.data[1205], uint8_t(1205 % 256));
    SensorConfig cfg;
    const auto obs = velodyneScanToObservation(msg, cfg, mrpt::poses::CPose3D());
    const auto v = std::dynamic_pointer_cast<mrpt::obs::CObservationVelodyneScan>(obs);
    ASSERT_TRUE(v);
    ASSERT_EQ(v->scan_packets.size(), 1u);
    EXPECT_EQ(reinterpret_cast<const uint8_t*>(&v->scan_packets[0])[1000], uint8_t(1000 % 256));
    EXPECT_FALSE(parseVelodyneScan(b.data(), b.size() - 1, msg, problem));
    EXPECT_NE(problem.find("truncated"), std::string::npos);
    EXPECT_FALSE(parseVelodyneScan(b.data(), 10, msg, problem));
}

TEST(BagUnits, ConfigValidationNamesTheKey)
{
    const std::string dir = locus::test::scratchDir("bag_units_cfg");
    auto expectError = [&](const std::string& text, const std::string& needle)
    {
        locus::test::bag::writeText(dir + "/c.yaml", text);
        try
        {
            loadBagConfig(dir + "/c.yaml");
            ADD_FAILURE() << "no error for: " << text;
        }
        catch (const locus::Error& e)
        {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
                << e.what() << " (expected " << needle << ")";
        }
    };
    expectError("sensors: {}\n", "key 'sensors': at least one sensor");
    expectError("sensors: {a: {topic: x}, b: {topic: /x}}\n", "key 'sensors.b.topic'");
    expectError("sensors: {a: {type: imu}}\n", "key 'sensors.a.topic': a topic name is required");
    expectError("sensors: {a: {topic: x, type: laser}}\n", "key 'sensors.a.type'");
    expectError("frames: {arch: {x: 1}}\nsensors: {a: {topic: x}}\n", "key 'frames.arch.parent'");
    expectError("frames: {arch: {parent: arch}}\nsensors: {a: {topic: x}}\n", "its own parent");
    expectError("sensors: {a: {topic: x, time_origin: later}}\n", "key 'sensors.a.time_origin'");
    expectError("reorder_window: -1\nsensors: {a: {topic: x}}\n", "key 'reorder_window'");
    expectError("sensorz: {a: {topic: x}}\n", "key 'sensorz': unknown key");

    locus::test::bag::writeText(dir + "/ok.yaml",
                                "namespace: r1\nframes:\n  lidar: {parent: base_link, z: 1}\n"
                                "sensors:\n  l: {topic: points, frame: lidar, pose: {x: 2}}\n");
    const BagConfig c = loadBagConfig(dir + "/ok.yaml", std::string("r2"));
    EXPECT_EQ(c.ns, "r2");  // --namespace wins
    EXPECT_EQ(c.bodyFrame, "r2/base_link");
    ASSERT_EQ(c.frames.size(), 1u);
    EXPECT_EQ(c.frames[0].child, "r2/lidar");
    EXPECT_EQ(c.frames[0].parent, "r2/base_link");
    ASSERT_EQ(c.sensors.size(), 1u);
    EXPECT_EQ(c.sensors[0].topic, "/r2/points");
    EXPECT_EQ(c.sensors[0].frame, "r2/lidar");
    ASSERT_TRUE(c.sensors[0].pose);
    EXPECT_EQ(c.sensors[0].pose->parent, "r2/base_link");
    EXPECT_EQ(c.sensors[0].pose->T.translation().x(), 2.0);
}
