// The VLP-16 model: MRPT decodes the simulated packets back to the simulated points, with the
// per-point time the points were generated at.
#include <gtest/gtest.h>
#include <locus/common/Trajectory.h>
#include <locus/io/RawlogReader.h>
#include <locus/io/RawlogWriter.h>
#include <locus/simulation/LidarSimulator.h>
#include <locus/simulation/Simulator.h>
#include <locus/simulation/TubeWorld.h>
#include <locus/simulation/Vlp16.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationVelodyneScan.h>

#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "locus_test_data.h"
#include "sim_test_util.h"

using namespace locus::simulation;

namespace
{
constexpr double kDeg = M_PI / 180;

/// Distance from p to the straight test tunnel (radius 2.6 m around a horizontal axis 1.6 m
/// above the floor, floor 0.15 m under the path, caps at both ends).
double tunnelSurfaceDistance(const Eigen::Vector3d& p, double xBegin, double xEnd)
{
    const double zc = 1.6 - 0.15, zFloor = -0.15;
    const double r = std::hypot(p.y(), p.z() - zc);
    return std::min({std::abs(r - 2.6), std::abs(p.z() - zFloor), std::abs(p.x() - xBegin),
                     std::abs(p.x() - xEnd)});
}

SimulationConfig straightTunnel(double length, double noise)
{
    SimulationConfig c;
    c.world = WorldKind::Tunnel;
    c.straight = true;
    c.featuresPer100m = 0;
    c.length = length;
    c.lidar.rangeNoise = noise;
    return c;
}
}  // namespace

TEST(Vlp16, RayTableIsTheVlp16FiringPattern)
{
    const Vlp16& g = Vlp16::instance();
    EXPECT_TRUE(g.raysShareOrigin());
    EXPECT_EQ(Vlp16::nominalPacketOffsetUs(1), 667);
    EXPECT_EQ(Vlp16::nominalPacketOffsetUs(149), 99333);
    EXPECT_EQ(Vlp16::nominalPacketOffsetUs(150), 100000);
    // What MRPT 2.5.8 decodes (microseconds truncated after a trip through double seconds).
    EXPECT_EQ(Vlp16::packetOffsetUs(1), 667);
    EXPECT_EQ(Vlp16::packetOffsetUs(4), 2666);
    EXPECT_EQ(Vlp16::packetOffsetUs(149), 99332);
    for (int p = 0; p < Vlp16::kPacketsPerSweep; p++)
        EXPECT_LE(Vlp16::nominalPacketOffsetUs(p) - Vlp16::packetOffsetUs(p), 1);
    const double vertical[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
    for (int l = 0; l < 16; l++)
    {
        EXPECT_NEAR(std::asin(g.direction(0, l).z()) / kDeg, vertical[l], 1e-4) << l;
        EXPECT_EQ(g.ring(l), static_cast<int>(std::lround((vertical[l] + 15) / 2))) << l;
    }
    // Firing f points at azimuth -0.2 f deg (clockwise from +x seen from above), within MRPT's
    // per-laser interpolation (0.06 deg) and sine-table granularity.
    for (int f = 0; f < Vlp16::kFiringsPerSweep; f += 7)
        for (int l = 0; l < 16; l++)
        {
            const Eigen::Vector3d d = g.direction(f, l);
            const double az = -std::atan2(d.y(), d.x()) / kDeg;
            const double diff = std::remainder(az - (0.2 * f + 0.2 * l / 48.0), 360.0);
            EXPECT_NEAR(diff, 0.0, 0.02) << f << " " << l;
            EXPECT_NEAR(d.norm(), 1.0, 1e-12);
        }
}

TEST(LidarSimulator, VelodynePacketsDecodeBackToTheSimulatedPoints)
{
    WorldParams wp;
    wp.length = 60;
    wp.seed = 8;
    const auto world = TubeWorld::cave(wp);
    const RobotMotion motion(*world, MotionParams{});
    const mrpt::poses::CPose3D mount(0.25, -0.01, 0.51, -0.005, 0.445, 0);
    LidarParams velo, cloud;
    velo.rangeNoise = cloud.rangeNoise = 0.02;
    cloud.format = LidarFormat::PointCloud;
    const LidarSimulator a(*world, motion, "lidar_front", mount, velo, 3);
    const LidarSimulator b(*world, motion, "lidar_front", mount, cloud, 3);
    const auto t0 = mrpt::Clock::fromDouble(1700000000.0);
    double maxErr = 0;
    std::size_t points = 0;
    for (std::int64_t startUs : {500000LL, 20000000LL})  // standing still, then driving
    {
        const auto oa = a.sweep(startUs, 7, t0), ob = b.sweep(startUs, 7, t0);
        const auto* va = dynamic_cast<const mrpt::obs::CObservationVelodyneScan*>(oa.get());
        const auto* pb = dynamic_cast<const mrpt::obs::CObservationPointCloud*>(ob.get());
        ASSERT_TRUE(va && pb);
        EXPECT_EQ(va->scan_packets.size(), 150u);
        EXPECT_EQ(va->timestamp, t0 + std::chrono::microseconds(startUs));
        EXPECT_EQ(pb->timestamp, va->timestamp);
        const locus::PointCloud decoded = locus::test::decodeVelodyne(*va);
        locus::PointCloud direct;
        std::vector<int> rings;
        readSimulatedCloud(*pb, direct, &rings);
        ASSERT_EQ(decoded.size(), direct.size());
        EXPECT_GT(decoded.size(), 25000u);
        for (std::size_t i = 0; i < decoded.size(); i++)
        {
            const double err = (decoded.pointd(i) - direct.pointd(i)).norm();
            maxErr = std::max(maxErr, err);
            EXPECT_LE(err, 1.0e-3 + 2e-5) << i;  // 2 mm range quantisation
            EXPECT_NEAR(decoded.time[i], direct.time[i], 1e-6) << i;
            EXPECT_EQ(decoded.intensity[i], direct.intensity[i]) << i;
            EXPECT_GE(rings[i], 0);
            EXPECT_LE(rings[i], 15);
        }
        points += decoded.size();
    }
    std::printf(
        "velodyne packets vs simulated points: %zu points, max |decoded - simulated| = %.3f mm\n",
        points, 1e3 * maxErr);
}

TEST(LidarSimulator, StaticSensorPointsFromTheRawlogLieOnTheSurfaceWithinTheNoise)
{
    const std::string dir = locus::test::scratchDir("sim_static");
    for (double noise : {0.0, 0.02})
    {
        Simulator sim(straightTunnel(0.1, noise));
        const double xBegin = -sim.world().robotStart();
        const double xEnd = sim.world().robotEnd() + 30 - sim.world().robotStart();
        const std::string path = dir + "/static.rawlog";
        {
            locus::RawlogWriter w(path);
            sim.run([&](const mrpt::obs::CObservation::Ptr& o) { w.write(o); },
                    [](const locus::StampedPose&) {});
            w.close();
        }
        locus::RawlogReader reader(path);
        mrpt::obs::CObservation::Ptr obs;
        std::set<std::string> seen;
        double maxDist = 0, sumSq = 0, maxRangeErr = 0;
        std::size_t n = 0, total = 0;
        const double tStill = mrpt::Clock::toDouble(sim.runStart()) + 0.9;  // 1 s standstill
        while (reader.next(obs))
        {
            const auto* v = dynamic_cast<const mrpt::obs::CObservationVelodyneScan*>(obs.get());
            if (!v || mrpt::Clock::toDouble(v->timestamp) > tStill) continue;  // sweep ends by 1 s
            seen.insert(v->sensorLabel);
            const locus::PointCloud pc = locus::test::decodeVelodyne(*v);
            const Eigen::Isometry3d T = locus::toIsometry(v->sensorPose);  // body = world origin
            for (std::size_t i = 0; i < pc.size(); i++)
            {
                const Eigen::Vector3d q = T * pc.pointd(i);
                maxDist = std::max(maxDist, tunnelSurfaceDistance(q, xBegin, xEnd));
                total++;
                // Along the ray (every 3rd point): the range error is the noise (+ quantisation).
                if (i % 3) continue;
                RayHit hit;
                const Eigen::Vector3d d = (q - T.translation()).normalized();
                ASSERT_TRUE(
                    sim.world().castRay(T.translation(), d, 130, hit, sim.world().robotStart()));
                const double e = (q - T.translation()).norm() - hit.range;
                sumSq += e * e;
                maxRangeErr = std::max(maxRangeErr, std::abs(e));
                n++;
            }
        }
        EXPECT_EQ(seen.size(), 3u);
        ASSERT_GT(total, 700000u);  // 9 sweeps of each lidar
        const double rms = std::sqrt(sumSq / n);
        std::printf(
            "static sensor, noise %.3f m: %zu points, max distance to surface %.4f m, range "
            "error rms %.4f m max %.4f m\n",
            noise, n, maxDist, rms, maxRangeErr);
        if (noise == 0)
        {
            EXPECT_LE(maxDist, 1.0e-3 + 5e-5);  // 2 mm quantisation, float decoding
            EXPECT_LE(maxRangeErr, 1.0e-3 + 5e-5);
        }
        else
        {
            EXPECT_NEAR(rms, noise, 0.05 * noise);
            EXPECT_LE(maxRangeErr, 6 * noise);
            EXPECT_LE(maxDist, 6 * noise);
        }
    }
}

TEST(LidarSimulator, PerPointTimeSpansTheSweepAndDeskewingWithItIsExact)
{
    SimulationConfig c = straightTunnel(14, 0.0);
    c.motion.spinYawRateDeg = 90;
    c.motion.spinEvery = 10;
    Simulator sim(c);
    ASSERT_EQ(sim.motion().spins().size(), 1u);
    // The time of the peak yaw rate.
    double tPeak = 0, best = 0;
    for (double t = 0; t < sim.motion().duration(); t += 0.01)
        if (std::abs(sim.motion().state(t).angularVelocity.z()) > best)
        {
            best = std::abs(sim.motion().state(t).angularVelocity.z());
            tPeak = t;
        }
    EXPECT_NEAR(best, 90 * kDeg, 1e-3);
    const RobotModel husky = RobotModel::husky();
    const LidarSimulator lidar(sim.world(), sim.motion(), "lidar_top", husky.lidars[0].pose,
                               c.lidar, 1);
    const std::int64_t startUs = std::llround(tPeak * 1e6);
    const auto obs = lidar.sweep(startUs, 0, sim.runStart());
    const auto* v = dynamic_cast<const mrpt::obs::CObservationVelodyneScan*>(obs.get());
    ASSERT_TRUE(v);
    const locus::PointCloud pc = locus::test::decodeVelodyne(*v);
    std::set<float> distinct;
    float tMin = 1, tMax = -1;
    for (std::size_t i = 0; i < pc.size(); i++)
    {
        tMin = std::min(tMin, pc.time[i]);
        tMax = std::max(tMax, pc.time[i]);
        distinct.insert(pc.time[i]);
        if (i > 0)
        {
            EXPECT_GE(pc.time[i], pc.time[i - 1]);
        }
    }
    EXPECT_NEAR(tMin, 0.0, 1e-7);
    EXPECT_NEAR(tMax, 0.099332, 1e-7);  // the last of 150 packets, 1/150 s apart
    EXPECT_EQ(distinct.size(), 150u);
    // De-skewed with the ground truth at each point's time, the points are on the surface;
    // with the sweep-start pose for all of them they are not (90 deg/s -> 9 deg per sweep).
    const double xBegin = -sim.world().robotStart();
    const double xEnd = sim.world().robotEnd() + 30 - sim.world().robotStart();
    const Eigen::Isometry3d bodySensor = locus::toIsometry(v->sensorPose);
    const Eigen::Isometry3d start = sim.motion().pose(startUs * 1e-6) * bodySensor;
    double maxDeskewed = 0, maxRaw = 0;
    for (std::size_t i = 0; i < pc.size(); i++)
    {
        const Eigen::Isometry3d at = sim.motion().pose(startUs * 1e-6 + pc.time[i]) * bodySensor;
        maxDeskewed = std::max(maxDeskewed, tunnelSurfaceDistance(at * pc.pointd(i), xBegin, xEnd));
        maxRaw = std::max(maxRaw, tunnelSurfaceDistance(start * pc.pointd(i), xBegin, xEnd));
    }
    std::printf("spinning at 90 deg/s: max distance to the surface %.4f m de-skewed, %.3f m raw\n",
                maxDeskewed, maxRaw);
    EXPECT_LE(maxDeskewed, 1.0e-3 + 5e-5);
    EXPECT_GT(maxRaw, 0.3);
}
