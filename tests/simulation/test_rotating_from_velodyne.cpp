// MRPT's own CObservationRotatingScan::fromVelodyne() on simulated VLP-16 sweeps, read by the
// ObservationProcessor: the same points as the Velodyne packets decoded directly, and the same
// odometry.
#include <gtest/gtest.h>
#include <locus/common/KdTree.h>
#include <locus/common/Trajectory.h>
#include <locus/eval/Evaluate.h>
#include <locus/preprocess/ObservationProcessor.h>
#include <locus/simulation/LidarSimulator.h>
#include <locus/simulation/TubeWorld.h>
#include <mrpt/obs/CObservationRotatingScan.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <sys/wait.h>

#include <cstdlib>

#include "locus_test_data.h"

using namespace locus::simulation;

TEST(RotatingScanFromVelodyne, SamePointsAsTheDecodedPackets)
{
    WorldParams wp;
    wp.length = 60;
    wp.seed = 8;
    const auto world = TubeWorld::cave(wp);
    const RobotMotion motion(*world, MotionParams{});
    LidarParams lp;
    lp.rangeNoise = 0.0;
    const LidarSimulator lidar(*world, motion, "lidar", mrpt::poses::CPose3D(), lp, 3);
    const auto obs = lidar.sweep(500000, 0, mrpt::Clock::fromDouble(1700000000.0));
    const auto* velo = dynamic_cast<const mrpt::obs::CObservationVelodyneScan*>(obs.get());
    ASSERT_TRUE(velo);
    mrpt::obs::CObservationRotatingScan rot;
    rot.fromVelodyne(*velo);
    EXPECT_EQ(rot.lidarModel, "VLP-16");
    locus::PointCloud a, b;
    ASSERT_TRUE(locus::ObservationProcessor::extractSensorPoints(*velo, a));
    ASSERT_TRUE(locus::ObservationProcessor::extractSensorPoints(rot, b));
    ASSERT_GT(a.size(), 15000u);
    ASSERT_EQ(b.size(), a.size());
    ASSERT_TRUE(b.hasTime());
    // Nearest decoded point of every point from the range image: the same cloud, up to MRPT's
    // per-laser azimuth interpolation inside a firing (< 0.2 deg) and the 2 mm range units.
    const locus::KdTree tree(&a);
    double worst = 0, mean = 0, worstDt = 0;
    for (std::size_t i = 0; i < b.size(); i++)
    {
        const float q[3] = {b.x[i], b.y[i], b.z[i]};
        std::uint32_t k[1];
        float d2[1];
        ASSERT_EQ(tree.knn(q, 1, k, d2), 1u);
        worst = std::max(worst, double(std::sqrt(d2[0])));
        mean += std::sqrt(d2[0]);
        if (a.hasTime()) worstDt = std::max(worstDt, double(std::abs(a.time[k[0]] - b.time[i])));
    }
    mean /= double(b.size());
    EXPECT_LT(worst, 0.05);
    EXPECT_LT(mean, 0.01);
    EXPECT_LT(worstDt, 0.001);  // a packet lasts 0.67 ms
}

namespace
{
int runQuiet(const std::string& cmd)
{
    const int rc = std::system((cmd + " >/dev/null 2>&1").c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST(RotatingScanFromVelodyne, OdometryOnRotatingScansTracksLikeOnVelodynePackets)
{
    // A 10 m simulated cave driven twice: as Velodyne packets and as MRPT's rotating scans.
    const auto dir = locus::test::scratchDir("sim_rotating");
    const std::string sim = locus::test::binPath("locus-simulate") +
                            " --world cave --robot husky --length 10 --seed 5 --out-gt " + dir +
                            "/gt.tum --out " + dir;
    double apeMax[2] = {0, 0};
    int k = 0;
    for (const std::string format : {"velodyne", "rotating"})
    {
        ASSERT_EQ(runQuiet(sim + "/" + format + ".rawlog --lidar-format " + format), 0);
        ASSERT_EQ(
            runQuiet(locus::test::binPath("locus-odometry") + " --rawlog " + dir + "/" + format +
                     ".rawlog --params " + locus::test::sourcePath("params/default.yaml") +
                     " --out-tum " + dir + "/" + format + ".tum --quiet"),
            0);
        const auto r = locus::evaluate(locus::readTum(dir + "/gt.tum"),
                                       locus::readTum(dir + "/" + format + ".tum"));
        EXPECT_GT(r.matched, 70u) << format;
        EXPECT_GT(r.gtPathLength, 8.0) << format;
        apeMax[k++] = r.ape.transMax;
    }
    EXPECT_LT(apeMax[0], 0.03);  // 0.3 % of the path
    EXPECT_LT(apeMax[1], 0.03);
}
