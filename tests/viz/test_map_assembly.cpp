// Re-assembling a map from a rawlog along a trajectory.
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/RawlogWriter.h>
#include <locus/viz/MapAssembly.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/poses/CPose3D.h>

#include "locus_test_data.h"

namespace
{
const mrpt::poses::CPose3D kSensorPose(0.5, 0, 1.0, 0.3, 0, 0);

/// Body pose of scan k: 2 m steps along x, turning 0.2 rad per scan.
Eigen::Isometry3d bodyPose(int k)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translate(Eigen::Vector3d(2.0 * k, 0.5 * k, 0));
    T.rotate(Eigen::AngleAxisd(0.2 * k, Eigen::Vector3d::UnitZ()));
    return T;
}

/// 4 scans at t = 10 + k s, each 3 points (sensor frame) with intensities; an IMU in between.
std::string writeRawlog(const std::string& dir)
{
    const std::string path = dir + "/scans.rawlog";
    locus::RawlogWriter w(path);
    for (int k = 0; k < 4; k++)
    {
        locus::PointCloud c;
        c.push_back(1, 0, 0);
        c.push_back(0, 2, 0);
        c.push_back(0, 0, 3 + k);
        c.intensity = {10.0f * k, 1, 2};
        auto o = mrpt::obs::CObservationPointCloud::Create();
        o->sensorLabel = "lidar";
        o->timestamp = mrpt::Clock::fromDouble(10.0 + k);
        o->sensorPose = kSensorPose;
        o->pointcloud = locus::toPointsMap(c);
        w.write(o);
        mrpt::obs::CObservationIMU imu;
        imu.timestamp = mrpt::Clock::fromDouble(10.5 + k);
        w.write(imu);
    }
    w.close();
    return path;
}

locus::Trajectory trajectory(double t0)
{
    locus::Trajectory t;
    for (int k = 0; k < 4; k++) t.push_back({t0 + k + 0.01, bodyPose(k)});  // 10 ms off
    return t;
}
}  // namespace

TEST(VizMapAssembly, PointsArePlacedByPoseTimesSensorPose)
{
    const std::string dir = locus::test::scratchDir("viz_assembly");
    const std::string rawlog = writeRawlog(dir);
    locus::MapAssemblyOptions o;
    o.voxel = 0;  // keep all points, in order
    locus::MapAssemblyStats st;
    const locus::PointCloud map = locus::assembleMapFromRawlog(rawlog, trajectory(10), o, &st);
    EXPECT_EQ(st.scansRead, 4u);
    EXPECT_EQ(st.scansUsed, 4u);
    EXPECT_EQ(st.pointsIn, 12u);
    ASSERT_EQ(map.size(), 12u);
    ASSERT_TRUE(map.hasIntensity());
    const Eigen::Isometry3d S = locus::toIsometry(kSensorPose);
    for (int k = 0; k < 4; k++)
    {
        const Eigen::Vector3d local[3] = {{1, 0, 0}, {0, 2, 0}, {0, 0, 3.0 + k}};
        for (int i = 0; i < 3; i++)
        {
            const Eigen::Vector3d want = bodyPose(k) * S * local[i];
            const std::size_t j = 3 * k + i;
            EXPECT_NEAR(map.x[j], want.x(), 1e-5) << k << "/" << i;
            EXPECT_NEAR(map.y[j], want.y(), 1e-5) << k << "/" << i;
            EXPECT_NEAR(map.z[j], want.z(), 1e-5) << k << "/" << i;
        }
        EXPECT_FLOAT_EQ(map.intensity[3 * k], 10.0f * k);
    }
}

TEST(VizMapAssembly, ScanStepTimeToleranceAndVoxelDecimation)
{
    const std::string dir = locus::test::scratchDir("viz_assembly2");
    const std::string rawlog = writeRawlog(dir);
    locus::MapAssemblyOptions o;
    o.voxel = 0;
    o.scanStep = 2;
    locus::MapAssemblyStats st;
    auto map = locus::assembleMapFromRawlog(rawlog, trajectory(10), o, &st);
    EXPECT_EQ(st.scansUsed, 2u);  // scans 0 and 2
    EXPECT_EQ(map.size(), 6u);
    // Poses 10 ms away from the scans do not match with a 5 ms tolerance.
    o.scanStep = 1;
    o.maxDt = 0.005;
    try
    {
        locus::assembleMapFromRawlog(rawlog, trajectory(10), o);
        FAIL() << "no error";
    }
    catch (const locus::Error& e)
    {
        const std::string m = e.what();
        EXPECT_NE(m.find("scans.rawlog"), std::string::npos) << m;
        EXPECT_NE(m.find("none within"), std::string::npos) << m;
    }
    // A trajectory on another clock matches nothing either.
    o.maxDt = 0.05;
    EXPECT_THROW(locus::assembleMapFromRawlog(rawlog, trajectory(5000), o), locus::Error);
    EXPECT_THROW(locus::assembleMapFromRawlog(rawlog, {}, o), locus::Error);
    EXPECT_THROW(locus::assembleMapFromRawlog(dir + "/none.rawlog", trajectory(10), o),
                 locus::Error);
    // A 100 m voxel holds everything near the origin in few voxels: far fewer points, each an
    // input point.
    o.voxel = 100;
    map = locus::assembleMapFromRawlog(rawlog, trajectory(10), o, &st);
    EXPECT_GE(map.size(), 1u);
    EXPECT_LE(map.size(), 4u);
    EXPECT_EQ(st.pointsOut, map.size());
    // Range limits: only the points within [1.5, 2.5] m of the sensor (the (0, 2, 0) ones).
    o.voxel = 0;
    o.minRange = 1.5;
    o.maxRange = 2.5;
    map = locus::assembleMapFromRawlog(rawlog, trajectory(10), o);
    EXPECT_EQ(map.size(), 4u);
}

TEST(VizMapAssembly, RealSampleRawlogAlongItsReference)
{
    const std::string rawlog = locus::test::sourcePath("sample/balm_os0_indoor_30.rawlog");
    const std::string gt = locus::test::sourcePath("sample/balm_os0_indoor_30_gt.tum");
    if (!std::filesystem::exists(rawlog)) GTEST_SKIP() << "sample not found: " << rawlog;
    locus::MapAssemblyOptions o;
    o.voxel = 0.2;
    locus::MapAssemblyStats st;
    const auto map = locus::assembleMapFromRawlog(rawlog, locus::readTum(gt), o, &st);
    EXPECT_EQ(st.scansRead, 30u);
    EXPECT_EQ(st.scansUsed, 30u);
    EXPECT_EQ(st.pointsIn, 559220u);  // the sample's documented point count
    // Overlapping scans of one hall collapse onto far fewer 0.2 m voxels.
    EXPECT_LT(map.size(), st.pointsIn / 3);
    EXPECT_GT(map.size(), 10000u);
    EXPECT_TRUE(map.hasIntensity());
}
