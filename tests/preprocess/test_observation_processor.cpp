#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/preprocess/ObservationProcessor.h>
#include <mrpt/io/lazy_load_path.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservation3DRangeScan.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/system/datetime.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "locus_test_data.h"
#include "scan_readers.h"

namespace
{
mrpt::obs::CObservationPointCloud::Ptr makeCloudObs(const locus::PointCloud& c)
{
    auto m = mrpt::maps::CPointsMapXYZI::Create();
    m->resize(c.size());
    for (std::size_t i = 0; i < c.size(); i++)
    {
        m->setPointFast(i, c.x[i], c.y[i], c.z[i]);
        m->setPointIntensity(i, c.hasIntensity() ? c.intensity[i] : 0.0f);
    }
    auto obs = mrpt::obs::CObservationPointCloud::Create();
    obs->pointcloud = m;
    obs->timestamp = mrpt::Clock::now();
    return obs;
}

// Index of the output point nearest to p, and its distance.
double nearest(const locus::PointCloud& c, const Eigen::Vector3d& p, std::size_t& idx)
{
    double best = 1e30;
    for (std::size_t i = 0; i < c.size(); i++)
    {
        const double d = (c.pointd(i) - p).norm();
        if (d < best)
        {
            best = d;
            idx = i;
        }
    }
    return best;
}
}  // namespace

TEST(ObservationProcessor, PointCloudIsRangeFilteredInTheSensorFrameThenMovedToTheBody)
{
    // Sensor 1 m forward, 2 m left, 3 m up, yawed +90 deg.
    const mrpt::poses::CPose3D sensorPose(1, 2, 3, M_PI / 2, 0, 0);
    locus::PointCloud s;
    const float pts[][3] = {
        {5, 0, 0},        // kept
        {0, 7, 1},        // kept
        {-4, -4, 2},      // kept
        {0.2f, 0, 0},     // 0.2 m from the sensor: dropped (it is 2.2 m from the body origin)
        {0, 119, 0},      // 119 m from the sensor: kept (about 117 m from the body origin)
        {0, -119.5f, 0},  // kept (121 m from the body origin: would be lost if filtered there)
        {121, 0, 0},      // dropped: too far from the sensor
    };
    for (const auto& p : pts) s.push_back(p[0], p[1], p[2]);
    for (std::size_t i = 0; i < s.size(); i++) s.intensity.push_back(float(10 * i));
    auto obs = makeCloudObs(s);
    obs->sensorPose = sensorPose;

    locus::ObservationProcessorParams p;
    p.voxel.n_desired = 1000;  // far more than available: leaf shrinks, points stay separate
    p.normals.radius = 1.0;    // isolated points: no neighbours within 1 m, normals face the sensor
    locus::ObservationProcessor proc(p);
    locus::PointCloud body;
    ASSERT_TRUE(proc.process(*obs, body));
    const auto& st = proc.lastStats();
    EXPECT_EQ(st.points_in, 7u);
    EXPECT_EQ(st.after_range, 5u);
    EXPECT_EQ(st.after_voxel, 5u);
    ASSERT_EQ(body.size(), 5u);
    ASSERT_TRUE(body.hasIntensity());
    ASSERT_TRUE(body.hasNormals());
    EXPECT_EQ(st.degenerate_normals, 5u);  // 5 isolated points: normals face the sensor
    EXPECT_GT(st.t_total_ms, 0.0);
    for (const int i : {0, 1, 2, 4, 5})
    {
        const Eigen::Vector3d local(pts[i][0], pts[i][1], pts[i][2]);
        // yaw 90: (x, y, z) -> (-y, x, z), then + (1, 2, 3)
        const Eigen::Vector3d expected(1 - local.y(), 2 + local.x(), 3 + local.z());
        std::size_t k = 0;
        EXPECT_LT(nearest(body, expected, k), 2e-5) << i;
        EXPECT_EQ(body.intensity[k], float(10 * i));
        // flagged normals point from the point to the sensor origin (1, 2, 3) in the body frame
        const Eigen::Vector3d toSensor = (Eigen::Vector3d(1, 2, 3) - expected).normalized();
        EXPECT_NEAR(body.normald(k).dot(toSensor), 1.0, 1e-6);
    }
}

TEST(ObservationProcessor, GroundNormalsPointUpToTheSensorInTheBodyFrame)
{
    // Ground plane 1.8 m below a sensor mounted at z = 2 with a yaw; normals must be +z in body.
    locus::PointCloud s;
    for (int j = 0; j < 60; j++)
        for (int i = 0; i < 60; i++) s.push_back(-6 + 0.2f * i, -6 + 0.2f * j, -1.8f);
    auto obs = makeCloudObs(s);
    obs->sensorPose = mrpt::poses::CPose3D(0.5, 0, 2, 0.7, 0, 0);
    locus::ObservationProcessorParams p;
    p.voxel.n_desired = 1000;
    locus::ObservationProcessor proc(p);
    locus::PointCloud body;
    ASSERT_TRUE(proc.process(*obs, body));
    ASSERT_GT(body.size(), 800u);
    EXPECT_EQ(proc.lastStats().degenerate_normals, 0u);
    for (std::size_t i = 0; i < body.size(); i++)
    {
        EXPECT_NEAR(body.z[i], 0.2f, 1e-5);
        EXPECT_NEAR(body.nz[i], 1.0f, 1e-6);
    }
}

TEST(ObservationProcessor, ObservationsWithoutPointsGiveFalseOrEmpty)
{
    locus::ObservationProcessor proc;
    locus::PointCloud out;
    out.push_back(1, 2, 3);
    mrpt::obs::CObservationIMU imu;
    EXPECT_FALSE(proc.process(imu, out));
    EXPECT_TRUE(out.empty());
    EXPECT_FALSE(locus::ObservationProcessor::extractSensorPoints(imu, out));

    mrpt::obs::CObservation3DRangeScan empty3d;  // neither points nor range image
    out.push_back(1, 2, 3);
    EXPECT_TRUE(proc.process(empty3d, out));
    EXPECT_TRUE(out.empty());
    EXPECT_EQ(proc.lastStats().points_in, 0u);

    mrpt::obs::CObservationVelodyneScan emptyVelo;  // no packets, no point_cloud
    out.push_back(1, 2, 3);
    EXPECT_TRUE(proc.process(emptyVelo, out));
    EXPECT_TRUE(out.empty());
    EXPECT_EQ(proc.lastStats().after_voxel, 0u);

    mrpt::obs::CObservationPointCloud noMap;  // null pointcloud
    EXPECT_TRUE(proc.process(noMap, out));
    EXPECT_TRUE(out.empty());
    EXPECT_DOUBLE_EQ(proc.voxelFilter().nextLeafSize(), 0.25);  // controller untouched
}

TEST(ObservationProcessor, VelodynePointCloudWithIntensityAndPerPointTime)
{
    mrpt::obs::CObservationVelodyneScan v;
    v.timestamp = mrpt::Clock::fromDouble(1000.0);
    for (int i = 0; i < 4; i++)
    {
        v.point_cloud.x.push_back(float(i + 1));
        v.point_cloud.y.push_back(0);
        v.point_cloud.z.push_back(0);
        v.point_cloud.intensity.push_back(uint8_t(50 * i));
        v.point_cloud.timestamp.push_back(mrpt::Clock::fromDouble(1000.0 + 0.025 * i));
    }
    locus::PointCloud s;
    ASSERT_TRUE(locus::ObservationProcessor::extractSensorPoints(v, s));
    ASSERT_EQ(s.size(), 4u);
    ASSERT_TRUE(s.hasIntensity());
    ASSERT_TRUE(s.hasTime());
    EXPECT_EQ(s.x[3], 4.0f);
    EXPECT_EQ(s.intensity[2], 100.0f);
    EXPECT_NEAR(s.time[3], 0.075, 1e-6);
}

namespace
{
// One synthetic VLP-16 data packet (strongest return): 12 blocks, 0.4 deg apart from `rot0`
// (hundredths of degree), every return at `dist_m` with intensity 77, GPS time `gps_us`.
// Layout per the MRPT 2.5.8 header (little-endian, packed, 1206 bytes).
mrpt::obs::CObservationVelodyneScan::TVelodyneRawPacket vlp16Packet(double dist_m, int rot0,
                                                                    uint32_t gps_us)
{
    using V = mrpt::obs::CObservationVelodyneScan;
    static_assert(sizeof(V::TVelodyneRawPacket) == 1206, "packet layout");
    unsigned char raw[1206] = {};
    for (int b = 0; b < 12; b++)
    {
        unsigned char* blk = raw + 100 * b;
        blk[0] = 0xFF;  // header 0xEEFF (upper bank)
        blk[1] = 0xEE;
        const uint16_t rot = uint16_t(rot0 + 40 * b);  // hundredths of degree
        std::memcpy(blk + 2, &rot, 2);
        for (int r = 0; r < 32; r++)
        {
            const uint16_t d = uint16_t(std::lround(dist_m / 0.002));
            std::memcpy(blk + 4 + 3 * r, &d, 2);
            blk[4 + 3 * r + 2] = 77;
        }
    }
    std::memcpy(raw + 1200, &gps_us, 4);
    raw[1204] = 0x37;  // strongest return
    raw[1205] = 0x22;  // VLP-16
    V::TVelodyneRawPacket pkt;
    std::memcpy(&pkt, raw, sizeof raw);
    return pkt;
}
}  // namespace

TEST(ObservationProcessor, VelodyneRawPacketsAreDecodedWithoutTouchingTheObservation)
{
    mrpt::obs::CObservationVelodyneScan v;
    v.timestamp = mrpt::Clock::fromDouble(2000.0);
    v.calibration = mrpt::obs::VelodyneCalibration::LoadDefaultCalibration("VLP16");
    ASSERT_FALSE(v.calibration.empty());
    v.scan_packets.push_back(vlp16Packet(5.0, 1000, 5000));
    v.scan_packets.push_back(vlp16Packet(5.0, 1480, 6327));  // 1.327 ms later
    locus::PointCloud s;
    ASSERT_TRUE(locus::ObservationProcessor::extractSensorPoints(v, s));
    EXPECT_EQ(v.point_cloud.size(), 0u);  // the caller's observation was not modified
    std::printf("synthetic VLP-16 packet: %zu points\n", s.size());
    // MRPT 2.5.8 decodes 16 returns per VLP-16 block (one firing; 384 here), not all 32.
    ASSERT_GE(s.size(), 24u * 16u);
    ASSERT_LE(s.size(), 24u * 32u);
    ASSERT_TRUE(s.hasIntensity());
    ASSERT_TRUE(s.hasTime());
    // MRPT 2.5.8 stamps points per PACKET (obs.timestamp + packet GPS time offset), not per firing.
    std::size_t first = 0, second = 0;
    for (std::size_t i = 0; i < s.size(); i++)
    {
        EXPECT_NEAR(s.pointd(i).norm(), 5.0, 0.05) << i;
        EXPECT_EQ(s.intensity[i], 77.0f);
        if (std::abs(s.time[i]) < 1e-6) first++;
        if (std::abs(s.time[i] - 1.327e-3) < 5e-6) second++;  // Clock::fromDouble rounding
    }
    EXPECT_EQ(first, s.size() / 2);
    EXPECT_EQ(second, s.size() / 2);
}

TEST(ObservationProcessor, RangeCameraPointsAndDepthImage)
{
    mrpt::obs::CObservation3DRangeScan withPts;
    withPts.hasPoints3D = true;
    withPts.points3D_x = {1, 2};
    withPts.points3D_y = {0, 1};
    withPts.points3D_z = {0, -1};
    locus::PointCloud s;
    ASSERT_TRUE(locus::ObservationProcessor::extractSensorPoints(withPts, s));
    ASSERT_EQ(s.size(), 2u);
    EXPECT_EQ(s.z[1], -1.0f);

    // 8 x 6 depth image, all 2.0 m (Kinect-like depth along +x); one invalid (0) pixel.
    mrpt::obs::CObservation3DRangeScan depth;
    depth.hasRangeImage = true;
    depth.range_is_depth = true;
    depth.rangeUnits = 0.001f;
    depth.rangeImage_setSize(6, 8);
    depth.rangeImage.fill(2000);
    depth.rangeImage(0, 0) = 0;
    depth.cameraParams.ncols = 8;
    depth.cameraParams.nrows = 6;
    depth.cameraParams.fx(4.0);
    depth.cameraParams.fy(4.0);
    depth.cameraParams.cx(3.5);
    depth.cameraParams.cy(2.5);
    ASSERT_TRUE(locus::ObservationProcessor::extractSensorPoints(depth, s));
    ASSERT_EQ(s.size(), 47u);
    double minY = 1e9, maxY = -1e9, minZ = 1e9, maxZ = -1e9;
    for (std::size_t i = 0; i < s.size(); i++)
    {
        EXPECT_NEAR(s.x[i], 2.0, 1e-6);
        minY = std::min(minY, double(s.y[i]));
        maxY = std::max(maxY, double(s.y[i]));
        minZ = std::min(minZ, double(s.z[i]));
        maxZ = std::max(maxZ, double(s.z[i]));
    }
    // y = (cx - c) x / fx for c in 0..7, z = (cy - r) x / fy for r in 0..5
    EXPECT_NEAR(minY, (3.5 - 7) * 2 / 4, 1e-5);
    EXPECT_NEAR(maxY, 3.5 * 2 / 4, 1e-5);
    EXPECT_NEAR(minZ, (2.5 - 5) * 2 / 4, 1e-5);
    EXPECT_NEAR(maxZ, 2.5 * 2 / 4, 1e-5);
    EXPECT_FALSE(depth.hasPoints3D);  // the caller's observation was not modified
}

TEST(ObservationProcessor, PlanarLaserScan)
{
    mrpt::obs::CObservation2DRangeScan scan;
    scan.aperture = float(M_PI);
    scan.rightToLeft = true;
    scan.resizeScan(3);
    for (int i = 0; i < 3; i++)
    {
        scan.setScanRange(i, 2.0f + i);
        scan.setScanRangeValidity(i, i != 1);
    }
    locus::PointCloud s;
    ASSERT_TRUE(locus::ObservationProcessor::extractSensorPoints(scan, s));
    ASSERT_EQ(s.size(), 2u);
    EXPECT_NEAR(s.x[0], 0.0, 1e-6);
    EXPECT_NEAR(s.y[0], -2.0, 1e-6);  // first ray at -90 deg
    EXPECT_NEAR(s.y[1], 4.0, 1e-6);   // last ray at +90 deg
}

TEST(ObservationProcessor, ExternallyStoredKittiBinOfARealScan)
{
    LOCUS_REQUIRE_DATA("balm_os0_indoor/scans/000000.bin");
    const std::string dir = locus::test::dataPath("balm_os0_indoor/scans");
    const locus::PointCloud ref = locus::test::readKittiBin(dir + "/000000.bin");
    auto obs = mrpt::obs::CObservationPointCloud::Create();
    mrpt::io::setLazyLoadPathBase(dir);
    obs->setAsExternalStorage(
        "000000.bin", mrpt::obs::CObservationPointCloud::ExternalStorageFormat::KittiBinFile);
    obs->pointcloud.reset();  // setAsExternalStorage keeps nothing loaded
    locus::PointCloud s;
    ASSERT_TRUE(locus::ObservationProcessor::extractSensorPoints(*obs, s));
    ASSERT_EQ(s.size(), ref.size());
    EXPECT_EQ(s.x[123], ref.x[123]);
    EXPECT_EQ(s.z[ref.size() - 1], ref.z[ref.size() - 1]);
    ASSERT_TRUE(s.hasIntensity());
    EXPECT_EQ(s.intensity[123], ref.intensity[123]);
    EXPECT_FALSE(obs->pointcloud);  // unloaded again

    locus::ObservationProcessor proc;  // n_desired 3000
    locus::PointCloud body;
    for (int t = 0; t < 3; t++) ASSERT_TRUE(proc.process(*obs, body));
    const auto& st = proc.lastStats();
    std::printf(
        "balm scan 0 (third time): in %zu, after range %zu, after voxel %zu (leaf %.3f, %d "
        "passes), %zu "
        "degenerate normals\n",
        st.points_in, st.after_range, st.after_voxel, st.leaf_size, st.voxel_passes,
        st.degenerate_normals);
    EXPECT_EQ(st.points_in, ref.size());
    EXPECT_NEAR(double(st.after_voxel), 3000.0, 300.0);
    EXPECT_EQ(body.size(), st.after_voxel);
    EXPECT_TRUE(body.hasNormals());
}

TEST(ObservationProcessor, MissingExternalFileIsAOneLineError)
{
    auto obs = mrpt::obs::CObservationPointCloud::Create();
    obs->sensorLabel = "lidar_top";
    mrpt::io::setLazyLoadPathBase(locus::test::scratchDir("pre_missing_ext"));
    obs->setAsExternalStorage(
        "no_such_scan.bin", mrpt::obs::CObservationPointCloud::ExternalStorageFormat::KittiBinFile);
    obs->pointcloud.reset();
    locus::PointCloud s;
    s.push_back(1, 2, 3);
    try
    {
        locus::ObservationProcessor::extractSensorPoints(*obs, s);
        FAIL() << "expected locus::Error";
    }
    catch (const locus::Error& e)
    {
        const std::string msg = e.what();
        std::printf("error: %s\n", msg.c_str());
        EXPECT_NE(msg.find("CObservationPointCloud"), std::string::npos);
        EXPECT_NE(msg.find("lidar_top"), std::string::npos);
        EXPECT_EQ(msg.find('\n'), std::string::npos);
        EXPECT_NE(msg.find("no_such_scan.bin"), std::string::npos);
    }
    EXPECT_TRUE(s.empty());
}

TEST(ObservationProcessor, Laser2dApertureOverrideRespreadsTheRays)
{
    // 181 rays recorded over 90 deg (what carmen2rawlog writes for a 180 deg SICK without the
    // resolution PARAM), all at 4 m.
    mrpt::obs::CObservation2DRangeScan s;
    s.aperture = float(M_PI / 2);
    s.rightToLeft = true;
    s.maxRange = 80;
    s.resizeScan(181);
    for (std::size_t k = 0; k < 181; k++)
    {
        s.setScanRange(k, 4.0f);
        s.setScanRangeValidity(k, true);
    }
    locus::ObservationProcessorParams p;
    p.range.min_range = 0.1;
    locus::PointCloud asRecorded, respread;
    Eigen::Vector3f origin;
    ASSERT_TRUE(locus::ObservationProcessor(p).toBody(s, asRecorded, origin));
    p.laser_2d_aperture_deg = 90;  // the same aperture: the same points as getScanAngle()
    locus::PointCloud same;
    ASSERT_TRUE(locus::ObservationProcessor(p).toBody(s, same, origin));
    ASSERT_EQ(same.size(), 181u);
    for (std::size_t k = 0; k < 181; k++)
    {
        EXPECT_NEAR(same.x[k], asRecorded.x[k], 1e-5);
        EXPECT_NEAR(same.y[k], asRecorded.y[k], 1e-5);
    }
    p.laser_2d_aperture_deg = 180;
    ASSERT_TRUE(locus::ObservationProcessor(p).toBody(s, respread, origin));
    ASSERT_EQ(respread.size(), 181u);
    EXPECT_NEAR(respread.y[0], -4.0f, 1e-5);  // first ray at -90 deg, last at +90 deg
    EXPECT_NEAR(respread.y[180], 4.0f, 1e-5);
    EXPECT_NEAR(respread.x[90], 4.0f, 1e-5);
    EXPECT_NEAR(std::atan2(respread.y[1], respread.x[1]), -M_PI / 2 + M_PI / 180, 1e-5);
}
