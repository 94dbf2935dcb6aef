// End to end: real ROS1 bags written by write_test_bags.py (Debian python3-rosbag) -> the built
// bag2rawlog -> the rawlog read back with locus::RawlogReader; every value checked exactly
// against the formulas of bag_scenario.h.
#include <gtest/gtest.h>
#include <locus/common/Trajectory.h>
#include <locus/io/RawlogReader.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/obs/CObservationVelodyneScan.h>

#include <map>
#include <vector>

#include "bag_scenario.h"

namespace tb = locus::test::bag;
using mrpt::obs::CObservation;

namespace
{
const char* kTestConfig = R"(namespace: husky4
body_frame: base_link
sensors:
  lidar_top: {topic: velodyne_points}
  lidar_front: {topic: velodyne_front/velodyne_points, type: pointcloud}
  lidar_rear: {topic: velodyne_rear/velodyne_points}
  velodyne_packets: {topic: velodyne_packets, type: velodyne_scan}
  imu: {topic: vn100/imu_wori_wcov, type: imu}
  wio: {topic: hero/wio_ekf/odom, type: odometry}
  broken: {topic: broken_points, representation: point_cloud}
)";

struct Converted
{
    tb::RunResult run;
    std::vector<CObservation::Ptr> obs;
    std::map<std::string, std::vector<CObservation::Ptr>> byLabel;
    std::string rawlog;
};

/// Converts the three sensor bags with `config` (once per config text per process).
const Converted& convert(const std::string& bags, const std::string& configText,
                         const std::string& name)
{
    static std::map<std::string, Converted> cache;
    auto it = cache.find(configText);
    if (it != cache.end()) return it->second;
    Converted c;
    const std::string dir = locus::test::scratchDir("bag_" + name);
    tb::writeText(dir + "/cfg.yaml", configText);
    c.rawlog = dir + "/out.rawlog";
    c.run = tb::runTool("bag2rawlog",
                        "--config " + dir + "/cfg.yaml --out " + c.rawlog + " " + bags +
                            "/lidar_top.bag " + bags + "/lidar_fr.bag " + bags + "/imu_odom.bag",
                        dir);
    if (c.run.exitCode == 0)
    {
        locus::RawlogReader rd(c.rawlog);
        CObservation::Ptr o;
        while (rd.next(o))
        {
            c.obs.push_back(o);
            c.byLabel[o->sensorLabel].push_back(o);
        }
    }
    return cache.emplace(configText, std::move(c)).first->second;
}

const Converted& testConversion(const std::string& bags)
{
    return convert(bags, kTestConfig, "main");
}

/// Max |A - B| over the 4x4 homogeneous matrices.
double poseDiff(const mrpt::poses::CPose3D& p, const Eigen::Isometry3d& T)
{
    return (locus::toIsometry(p).matrix() - T.matrix()).cwiseAbs().maxCoeff();
}

template <class T>
std::shared_ptr<T> as(const CObservation::Ptr& o)
{
    return std::dynamic_pointer_cast<T>(o);
}
}  // namespace

TEST(BagConversion, CountsPerLabelAndClass)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Converted& c = testConversion(bags);
    ASSERT_EQ(c.run.exitCode, 0) << c.run.out << c.run.err;
    EXPECT_EQ(c.obs.size(), 100u + 50u + 10u * 4u + 1u);  // imu, odom, 3 lidars + packets, broken
    const std::map<std::string, std::size_t> expected = {
        {"imu", 100},        {"wio", 50},        {"lidar_top", 10},
        {"lidar_front", 10}, {"lidar_rear", 10}, {"velodyne_packets", 10},
        {"broken", 1}};
    for (const auto& kv : expected)
    {
        const auto it = c.byLabel.find(kv.first);
        ASSERT_NE(it, c.byLabel.end()) << kv.first;
        EXPECT_EQ(it->second.size(), kv.second) << kv.first;
    }
    EXPECT_EQ(c.byLabel.size(), expected.size());  // the std_msgs/String topic is not converted
    for (const auto& o : c.byLabel.at("imu")) EXPECT_TRUE(as<mrpt::obs::CObservationIMU>(o));
    for (const auto& o : c.byLabel.at("wio")) EXPECT_TRUE(as<mrpt::obs::CObservationRobotPose>(o));
    for (const auto& o : c.byLabel.at("lidar_front"))
        EXPECT_TRUE(as<mrpt::obs::CObservationPointCloud>(o));
    for (const char* l : {"lidar_top", "lidar_rear", "velodyne_packets"})
        for (const auto& o : c.byLabel.at(l))
            EXPECT_TRUE(as<mrpt::obs::CObservationVelodyneScan>(o)) << l;
    // The truncated cloud is skipped with a one-line warning naming the bag.
    EXPECT_NE(c.run.err.find("warning: broken: 1 message(s) skipped"), std::string::npos)
        << c.run.err;
    EXPECT_NE(c.run.err.find("lidar_fr.bag"), std::string::npos) << c.run.err;
    EXPECT_NE(c.run.out.find("10 non-finite points dropped"), std::string::npos) << c.run.out;
}

TEST(BagConversion, TimestampsExactAndSortedBySensorTime)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Converted& c = testConversion(bags);
    ASSERT_EQ(c.run.exitCode, 0) << c.run.err;
    // The bags' record order differs from sensor order (per-topic latency): the output is sorted.
    for (std::size_t i = 1; i < c.obs.size(); i++)
        ASSERT_LE(c.obs[i - 1]->timestamp, c.obs[i]->timestamp) << i;
    auto ticks = [](const CObservation::Ptr& o) { return o->timestamp.time_since_epoch().count(); };
    const auto& top = c.byLabel.at("lidar_top");
    const auto& front = c.byLabel.at("lidar_front");
    const auto& rear = c.byLabel.at("lidar_rear");
    const auto& pk = c.byLabel.at("velodyne_packets");
    for (int k = 0; k < 10; k++)
    {
        EXPECT_EQ(ticks(top[k]), tb::ticksAt(k)) << k;
        EXPECT_EQ(ticks(front[k]), tb::ticksAt(k, 20000000)) << k;
        EXPECT_EQ(ticks(rear[k]), tb::ticksAt(k, 40000000)) << k;
        EXPECT_EQ(ticks(pk[k]), tb::ticksAt(k, 5000000)) << k;
    }
    const auto& imu = c.byLabel.at("imu");
    for (int i = 0; i < 100; i++) EXPECT_EQ(ticks(imu[i]), tb::ticksAt(0, i * 10000000LL)) << i;
    const auto& odo = c.byLabel.at("wio");
    for (int i = 0; i < 50; i++) EXPECT_EQ(ticks(odo[i]), tb::ticksAt(0, i * 20000000LL)) << i;
    // UNIX seconds through MRPT's own conversion.
    EXPECT_NEAR(mrpt::Clock::toDouble(top[3]->timestamp), 1600000000.3, 1e-6);
}

TEST(BagConversion, TopCloudKeepsIntensityRingAndPerPointTime)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Converted& c = testConversion(bags);
    ASSERT_EQ(c.run.exitCode, 0) << c.run.err;
    for (int k = 0; k < 10; k++)
    {
        const auto v = as<mrpt::obs::CObservationVelodyneScan>(c.byLabel.at("lidar_top")[k]);
        ASSERT_TRUE(v);
        EXPECT_TRUE(v->scan_packets.empty());
        const auto& pc = v->point_cloud;
        ASSERT_EQ(pc.size(), std::size_t(tb::kTopPoints));
        ASSERT_EQ(pc.intensity.size(), pc.size());
        ASSERT_EQ(pc.laser_id.size(), pc.size());
        ASSERT_EQ(pc.timestamp.size(), pc.size());
        for (int j = 0; j < tb::kTopPoints; j++)
        {
            EXPECT_EQ(pc.x[j], tb::topX(k, j));
            EXPECT_EQ(pc.y[j], tb::topY(k, j));
            EXPECT_EQ(pc.z[j], tb::topZ(k, j));
            EXPECT_EQ(float(pc.intensity[j]), tb::topIntensity(j));
            EXPECT_EQ(pc.laser_id[j], tb::topRing(j));
            // header stamp + float32 relative time, in 100 ns ticks.
            const int64_t expected = tb::ticksAt(k) + std::llround(double(tb::topTime(j)) * 1e7);
            EXPECT_EQ(pc.timestamp[j].time_since_epoch().count(), expected) << k << " " << j;
        }
    }
}

TEST(BagConversion, FrontCloudIsXyziWithExactFloatIntensityAndNaNDropped)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Converted& c = testConversion(bags);
    ASSERT_EQ(c.run.exitCode, 0) << c.run.err;
    for (int k = 0; k < 10; k++)
    {
        const auto o = as<mrpt::obs::CObservationPointCloud>(c.byLabel.at("lidar_front")[k]);
        ASSERT_TRUE(o);
        const auto m = std::dynamic_pointer_cast<mrpt::maps::CPointsMapXYZI>(o->pointcloud);
        ASSERT_TRUE(m) << "intensity needs a CPointsMapXYZI";
        ASSERT_EQ(m->size(), std::size_t(tb::kFrontPoints - 1));  // the NaN point is dropped
        const auto& xs = m->getPointsBufferRef_x();
        const auto& ys = m->getPointsBufferRef_y();
        const auto& zs = m->getPointsBufferRef_z();
        const auto& is = m->getPointsBufferRef_intensity();
        std::size_t i = 0;
        for (int j = 0; j < tb::kFrontPoints; j++)
        {
            if (j == tb::kFrontNaN) continue;
            EXPECT_EQ(xs[i], tb::frontX(j));
            EXPECT_EQ(ys[i], tb::frontY(k));
            EXPECT_EQ(zs[i], tb::frontZ(j));
            EXPECT_EQ(is[i], tb::frontIntensity(j));  // e.g. 0.75: kept as is, not / 255
            i++;
        }
    }
}

TEST(BagConversion, RearCloudBigEndianFloat64WithIntegerNanosecondTime)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Converted& c = testConversion(bags);
    ASSERT_EQ(c.run.exitCode, 0) << c.run.err;
    for (int k = 0; k < 10; k++)
    {
        const auto v = as<mrpt::obs::CObservationVelodyneScan>(c.byLabel.at("lidar_rear")[k]);
        ASSERT_TRUE(v);
        const auto& pc = v->point_cloud;
        ASSERT_EQ(pc.size(), std::size_t(tb::kRearPoints));
        ASSERT_EQ(pc.timestamp.size(), pc.size());
        for (int j = 0; j < tb::kRearPoints; j++)
        {
            EXPECT_EQ(pc.x[j], float(tb::rearX(k, j)));
            EXPECT_EQ(pc.y[j], float(tb::rearY(j)));
            EXPECT_EQ(pc.z[j], float(tb::kRearZ));
            EXPECT_EQ(int(pc.intensity[j]), tb::rearIntensity(j));
            EXPECT_EQ(pc.laser_id[j], tb::rearRing(j));
            EXPECT_EQ(pc.timestamp[j].time_since_epoch().count(),
                      tb::ticksAt(k, 40000000) + tb::rearTimeNs(j) / 100);
        }
    }
}

TEST(BagConversion, SensorPosesEqualTheTfStaticChain)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Converted& c = testConversion(bags);
    ASSERT_EQ(c.run.exitCode, 0) << c.run.err;
    const std::map<std::string, std::string> frameOf = {{"lidar_top", "velodyne"},
                                                        {"velodyne_packets", "velodyne"},
                                                        {"lidar_front", "velodyne_front"},
                                                        {"lidar_rear", "velodyne_rear"},
                                                        {"imu", "vn100"}};
    for (const auto& kv : frameOf)
    {
        const Eigen::Isometry3d expected = tb::bodyToFrame(kv.second);
        for (const auto& o : c.byLabel.at(kv.first))
        {
            mrpt::poses::CPose3D p;
            o->getSensorPose(p);
            EXPECT_LT(poseDiff(p, expected), 1e-9) << kv.first << ": " << p;
        }
    }
    // Sanity of the chain itself: the top lidar is 0.63 m above base_link.
    EXPECT_NEAR(tb::bodyToFrame("velodyne").translation().z(), 0.225 + 0.405, 1e-12);
    // The odometry is of husky4/base_link = the body frame.
    for (const auto& o : c.byLabel.at("wio"))
        EXPECT_LT(poseDiff(as<mrpt::obs::CObservationRobotPose>(o)->sensorPose,
                           Eigen::Isometry3d::Identity()),
                  1e-12);
}

TEST(BagConversion, ImuOrientationRatesAccelerationsAndMissingOrientation)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Converted& c = testConversion(bags);
    ASSERT_EQ(c.run.exitCode, 0) << c.run.err;
    using namespace mrpt::obs;
    const auto& imu = c.byLabel.at("imu");
    for (int i = 0; i < 100; i++)
    {
        const auto m = as<CObservationIMU>(imu[i]);
        ASSERT_TRUE(m);
        EXPECT_DOUBLE_EQ(m->get(IMU_WX), 0.1);
        EXPECT_DOUBLE_EQ(m->get(IMU_WY), -0.2);
        EXPECT_DOUBLE_EQ(m->get(IMU_WZ), 1.0 + 0.001 * i);
        EXPECT_DOUBLE_EQ(m->get(IMU_X_ACC), 0.5);
        EXPECT_DOUBLE_EQ(m->get(IMU_Y_ACC), -0.25);
        EXPECT_DOUBLE_EQ(m->get(IMU_Z_ACC), 9.81);
        if (i == 5)
        {
            // orientation_covariance[0] = -1: no orientation (ROS convention).
            EXPECT_FALSE(m->has(IMU_ORI_QUAT_W));
            EXPECT_FALSE(m->has(IMU_YAW));
            continue;
        }
        ASSERT_TRUE(m->has(IMU_ORI_QUAT_W));
        EXPECT_NEAR(m->get(IMU_YAW), 0.01 * i, 1e-12);
        EXPECT_NEAR(m->get(IMU_PITCH), 0.0, 1e-12);
        EXPECT_NEAR(m->get(IMU_ROLL), 0.0, 1e-12);
        EXPECT_NEAR(m->get(IMU_ORI_QUAT_Z), std::sin(0.005 * i), 1e-12);
        EXPECT_NEAR(m->get(IMU_ORI_QUAT_W), std::cos(0.005 * i), 1e-12);
    }
}

TEST(BagConversion, OdometryPoseAndCovarianceReorderedForMrpt)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Converted& c = testConversion(bags);
    ASSERT_EQ(c.run.exitCode, 0) << c.run.err;
    const auto& odo = c.byLabel.at("wio");
    for (int i = 0; i < 50; i++)
    {
        const auto m = as<mrpt::obs::CObservationRobotPose>(odo[i]);
        ASSERT_TRUE(m);
        const auto& p = m->pose.mean;
        EXPECT_NEAR(p.x(), 0.1 * i, 1e-12);
        EXPECT_NEAR(p.y(), 0.05 * i, 1e-12);
        EXPECT_NEAR(p.z(), 0.01, 1e-12);
        EXPECT_NEAR(p.yaw(), 0.02 * i, 1e-9);
        EXPECT_NEAR(p.pitch(), -0.02, 1e-9);
        EXPECT_NEAR(p.roll(), 0.01, 1e-9);
        // MRPT order x y z yaw pitch roll <- ROS order x y z roll pitch yaw.
        const int rosOf[6] = {0, 1, 2, 5, 4, 3};
        for (int r = 0; r < 6; r++)
            for (int col = 0; col < 6; col++)
                EXPECT_DOUBLE_EQ(m->pose.cov(r, col), tb::rosCov(rosOf[r], rosOf[col]))
                    << r << "," << col;
    }
    // Spelled out: MRPT yaw variance is the ROS rotZ variance, MRPT roll the ROS rotX.
    const auto m = as<mrpt::obs::CObservationRobotPose>(odo[0]);
    EXPECT_DOUBLE_EQ(m->pose.cov(3, 3), tb::rosCov(5, 5));
    EXPECT_DOUBLE_EQ(m->pose.cov(5, 5), tb::rosCov(3, 3));
    EXPECT_DOUBLE_EQ(m->pose.cov(0, 3), tb::rosCov(0, 5));
    EXPECT_DOUBLE_EQ(m->pose.cov(2, 2), tb::rosCov(2, 2));
}

TEST(BagConversion, VelodynePacketsCopiedByteForByte)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Converted& c = testConversion(bags);
    ASSERT_EQ(c.run.exitCode, 0) << c.run.err;
    const auto& pk = c.byLabel.at("velodyne_packets");
    for (int k = 0; k < 10; k++)
    {
        const auto v = as<mrpt::obs::CObservationVelodyneScan>(pk[k]);
        ASSERT_TRUE(v);
        ASSERT_EQ(v->scan_packets.size(), 2u);
        EXPECT_EQ(v->point_cloud.size(), 0u);
        EXPECT_FALSE(v->calibration.empty());  // MRPT's default VLP-16 calibration
        for (int p = 0; p < 2; p++)
        {
            const auto* bytes = reinterpret_cast<const uint8_t*>(&v->scan_packets[p]);
            for (int i = 0; i < 1206; i++)
                ASSERT_EQ(bytes[i], tb::packetByte(k, p, i)) << k << " " << p << " " << i;
        }
    }
}

TEST(BagConversion, MrptRawlogEditReadsTheOutput)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Converted& c = testConversion(bags);
    ASSERT_EQ(c.run.exitCode, 0) << c.run.err;
    if (!std::filesystem::exists("/usr/bin/rawlog-edit"))
        GTEST_SKIP() << "/usr/bin/rawlog-edit not installed (mrpt-apps)";
    const std::string dir = locus::test::scratchDir("bag_rawlog_edit");
    const auto r = tb::runCommand("/usr/bin/rawlog-edit --info -i " + c.rawlog, dir);
    ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("Overall number of objects         : 191"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("imu, lidar_front, lidar_rear, lidar_top, velodyne_packets, wio"),
              std::string::npos)
        << r.out;
    // keep-label + cut, as in rawlog_tools/nebula/README.md.
    const auto k = tb::runCommand(
        "/usr/bin/rawlog-edit --keep-label lidar_top -i " + c.rawlog + " -o " + dir + "/top.rawlog",
        dir);
    ASSERT_EQ(k.exitCode, 0) << k.out << k.err;
    locus::RawlogReader rd(dir + "/top.rawlog");
    CObservation::Ptr o;
    std::size_t n = 0;
    while (rd.next(o))
    {
        EXPECT_EQ(o->sensorLabel, "lidar_top");
        n++;
    }
    EXPECT_EQ(n, 10u);
}

TEST(BagConversion, ShippedHuskyConfigOverridesTfWithTheReferenceExtrinsics)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const std::string cfg = tb::readText(locus::test::sourcePath("rawlog_tools/nebula/husky.yaml"));
    ASSERT_FALSE(cfg.empty());
    const Converted& c = convert(bags, cfg, "husky");
    ASSERT_EQ(c.run.exitCode, 0) << c.run.out << c.run.err;
    EXPECT_NE(c.run.out.find("5 tf_static transforms (5 overridden by the config)"),
              std::string::npos)
        << c.run.out;
    // husky.yaml = the same reference extrinsics plus the VLP-16 mount-to-scan offset (0.0377 m
    // along the lidar's z, from the VLP-16 URDF).
    Eigen::Isometry3d scanOffset = Eigen::Isometry3d::Identity();
    scanOffset.translation().z() = 0.0377;
    const std::map<std::string, std::string> frameOf = {{"lidar_top", "velodyne"},
                                                        {"lidar_front", "velodyne_front"},
                                                        {"lidar_rear", "velodyne_rear"}};
    for (const auto& kv : frameOf)
    {
        ASSERT_EQ(c.byLabel.count(kv.first), 1u) << kv.first;
        mrpt::poses::CPose3D p;
        c.byLabel.at(kv.first).front()->getSensorPose(p);
        EXPECT_LT(poseDiff(p, tb::bodyToFrame(kv.second) * scanOffset), 1e-9) << kv.first;
    }
    EXPECT_EQ(c.byLabel.at("wio_odom").size(), 50u);
    EXPECT_EQ(c.byLabel.count("wheel_odom"), 0u);  // optional topic, not in the bags
    EXPECT_NE(c.run.out.find("wheel_odom"), std::string::npos);
}
