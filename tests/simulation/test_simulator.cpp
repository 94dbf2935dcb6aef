// Whole runs: determinism, extrinsics, rates and order, drop-outs, the app and MRPT's tools.
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <locus/io/RawlogReader.h>
#include <locus/simulation/Simulator.h>
#include <locus/viz/StatsCsv.h>
#include <mrpt/maps/CColouredPointsMap.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/obs/CObservationVelodyneScan.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "locus_test_data.h"
#include "sim_test_util.h"

using namespace locus::simulation;

namespace
{
std::string readBytes(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::string simulateCmd(const std::string& dir, const std::string& name, const std::string& args)
{
    return locus::test::binPath("locus-simulate") + " --quiet --out " + dir + "/" + name +
           ".rawlog --out-gt " + dir + "/" + name + ".tum " + args;
}

SimulationConfig shortHusky(double length)
{
    SimulationConfig c;
    c.world = WorldKind::Tunnel;
    c.length = length;
    c.seed = 3;
    return c;
}
}  // namespace

TEST(LocusSimulate, SameSeedGivesIdenticalBytesAndOtherSeedsDiffer)
{
    const std::string dir = locus::test::scratchDir("sim_determinism");
    const std::string args = "--world urban --robot husky --length 0.5 --dropout lidar_rear:1:1";
    for (const char* name : {"a", "b"})
    {
        const auto r = locus::test::runCommand(simulateCmd(dir, name, args + " --seed 5"));
        ASSERT_EQ(r.exitCode, 0) << r.output;
    }
    const auto r = locus::test::runCommand(simulateCmd(dir, "c", args + " --seed 6"));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const std::string a = readBytes(dir + "/a.rawlog"), b = readBytes(dir + "/b.rawlog");
    EXPECT_GT(a.size(), 5000000u);
    EXPECT_TRUE(a == b) << "same seed, different rawlog bytes";
    EXPECT_EQ(readBytes(dir + "/a.tum"), readBytes(dir + "/b.tum"));
    EXPECT_TRUE(a != readBytes(dir + "/c.rawlog")) << "another seed, same rawlog";
}

TEST(Simulator, SensorPosesAreTheReferenceExtrinsics)
{
    // LOCUS_REFERENCE.md: Husky lidars on the arch (arch in base_link at (0.114, 0, 0.225)),
    // xyz + rpy in the arch frame; Spot lidar in base_link.
    struct Expected
    {
        const char* label;
        double x, y, z, roll, pitch, yaw;
    };
    const Expected husky[] = {
        {"lidar_top", 0.114 + 0.038, 0, 0.225 + 0.405, 0, -0.005, 0.783},
        {"lidar_front", 0.114 + 0.138, -0.01, 0.225 + 0.285, 0, 0.445, -0.005},
        {"lidar_rear", 0.114 - 0.47, 0, 0.225 + 0.21, 0, 0.428, 3.156},
    };
    const Expected spot[] = {{"lidar", 0.290, 0, 0.343, 0, 0, -0.037}};
    for (RobotKind kind : {RobotKind::Husky, RobotKind::Spot})
    {
        SimulationConfig c = shortHusky(0.3);
        c.robot = kind;
        Simulator sim(c);
        const auto run = locus::test::runInMemory(sim);
        std::map<std::string, mrpt::poses::CPose3D> poses;
        for (const auto& o : run.observations)
        {
            mrpt::poses::CPose3D p;
            o->getSensorPose(p);
            if (!poses.count(o->sensorLabel)) poses[o->sensorLabel] = p;
            EXPECT_EQ(p, poses[o->sensorLabel]) << o->sensorLabel;  // never changes
        }
        const auto& table = kind == RobotKind::Husky ? std::vector<Expected>(husky, husky + 3)
                                                     : std::vector<Expected>(spot, spot + 1);
        for (const auto& e : table)
        {
            ASSERT_TRUE(poses.count(e.label)) << e.label;
            const auto& p = poses[e.label];
            // ROS rpy (fixed-axis x, y, z) is MRPT's yaw-pitch-roll: R = Rz(yaw) Ry(pitch)
            // Rx(roll).
            const Eigen::Matrix3d R = (Eigen::AngleAxisd(e.yaw, Eigen::Vector3d::UnitZ()) *
                                       Eigen::AngleAxisd(e.pitch, Eigen::Vector3d::UnitY()) *
                                       Eigen::AngleAxisd(e.roll, Eigen::Vector3d::UnitX()))
                                          .toRotationMatrix();
            const Eigen::Isometry3d T = locus::toIsometry(p);
            EXPECT_LT((T.translation() - Eigen::Vector3d(e.x, e.y, e.z)).norm(), 1e-12) << e.label;
            EXPECT_LT((T.linear() - R).norm(), 1e-12) << e.label;
        }
        if (kind == RobotKind::Husky)
        {
            ASSERT_TRUE(poses.count("imu"));
            EXPECT_EQ(poses["imu"], mrpt::poses::CPose3D());
            EXPECT_TRUE(poses.count("wheel_odom") && poses.count("wheel_odom_2d"));
            EXPECT_EQ(poses.size(), 6u);
        }
        else
        {
            EXPECT_TRUE(poses.count("kinematic_odom"));
            EXPECT_EQ(poses.size(), 2u);
        }
    }
}

TEST(Simulator, ObservationsComeInTimestampOrderAtTheNominalRatesWithGroundTruthPerSweep)
{
    Simulator sim(shortHusky(2));
    const auto run = locus::test::runInMemory(sim);
    const double duration = sim.motion().duration();  // 1 + 2 + 0 + 2 + 1 s
    EXPECT_NEAR(duration, 6.0, 1e-9);
    std::map<std::string, int> count;
    std::set<double> sweepStamps;
    double last = 0;
    for (const auto& o : run.observations)
    {
        const double t = mrpt::Clock::toDouble(o->timestamp);
        EXPECT_GE(t, last);
        last = t;
        count[o->sensorLabel]++;
        if (dynamic_cast<const mrpt::obs::CObservationVelodyneScan*>(o.get()))
            sweepStamps.insert(t);
        if (const auto* imu = dynamic_cast<const mrpt::obs::CObservationIMU*>(o.get()))
        {
            EXPECT_TRUE(imu->has(mrpt::obs::IMU_WZ));
            EXPECT_TRUE(imu->has(mrpt::obs::IMU_Z_ACC));
            EXPECT_TRUE(imu->has(mrpt::obs::IMU_ORI_QUAT_W));
        }
    }
    // Sweeps must end within the run: 60 per lidar over 6 s (the phases shift the last one).
    EXPECT_EQ(count["lidar_top"], 60);
    EXPECT_EQ(count["lidar_front"], 59);
    EXPECT_EQ(count["lidar_rear"], 59);
    EXPECT_EQ(count["imu"], 601);
    EXPECT_EQ(count["wheel_odom"], 301);
    EXPECT_EQ(count["wheel_odom_2d"], 301);
    // Ground truth: the body pose at every sweep timestamp, starting at the origin.
    ASSERT_EQ(run.groundTruth.size(), sweepStamps.size());
    std::size_t i = 0;
    for (double t : sweepStamps)
    {
        EXPECT_EQ(run.groundTruth[i].t, t);
        const double rel = t - mrpt::Clock::toDouble(sim.runStart());
        EXPECT_LT((run.groundTruth[i].T.matrix() - sim.motion().pose(rel).matrix()).norm(), 1e-6);
        i++;
    }
    EXPECT_LT((run.groundTruth[0].T.matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(run.groundTruth.back().T.translation().x(), 2.0, 1e-6);
    EXPECT_EQ(run.stats.observations, run.observations.size());
}

TEST(Simulator, DropoutWindowsContainNoObservationsOfThatLabel)
{
    SimulationConfig c = shortHusky(2);
    c.dropouts = {parseDropout("lidar_front:2:1.5"), parseDropout("imu:1:0.5"),
                  parseDropout("lidar_front:4.95:0.01")};
    Simulator sim(c);
    const auto run = locus::test::runInMemory(sim);
    const double t0 = mrpt::Clock::toDouble(sim.runStart());
    std::map<std::string, int> count;
    for (const auto& o : run.observations)
    {
        const double t = mrpt::Clock::toDouble(o->timestamp) - t0;
        count[o->sensorLabel]++;
        if (o->sensorLabel == "lidar_front")
        {
            // A sweep covers [t, t + 0.1): none may overlap the windows.
            EXPECT_FALSE(t < 3.5 && t + 0.1 > 2.0) << t;
            EXPECT_FALSE(t < 4.96 && t + 0.1 > 4.95) << t;
        }
        if (o->sensorLabel == "imu")
        {
            EXPECT_FALSE(t >= 1.0 - 1e-9 && t < 1.5 - 1e-9) << t;
        }
    }
    // lidar_front sweeps start at 0.012 + 0.1 k: those at 1.912 .. 3.412 (16) and 4.912 (1) go.
    EXPECT_EQ(count["lidar_front"], 59 - 16 - 1);
    EXPECT_EQ(count["lidar_top"], 60);
    EXPECT_EQ(count["imu"], 601 - 50);
    EXPECT_EQ(run.stats.droppedSweeps, 17u);
    EXPECT_EQ(run.groundTruth.size(), 60u + 59 + 59);  // ground truth keeps every sweep stamp

    SimulationConfig bad = shortHusky(2);
    bad.dropouts = {parseDropout("lidar_x:1:2")};
    try
    {
        Simulator s(bad);
        FAIL() << "expected an error";
    }
    catch (const locus::Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("lidar_x"), std::string::npos) << e.what();
    }
    EXPECT_THROW(parseDropout("lidar_top:1"), locus::Error);
    EXPECT_THROW(parseDropout("lidar_top:a:1"), locus::Error);
    EXPECT_THROW(parseDropout("lidar_top:1:-2"), locus::Error);
    const Dropout d = parseDropout("lidar_top:12.5:30");
    EXPECT_EQ(d.label, "lidar_top");
    EXPECT_EQ(d.start, 12.5);
    EXPECT_EQ(d.duration, 30.0);
}

TEST(LocusSimulate, PointCloudFormatCarriesTimeAndRingThroughTheRawlog)
{
    const std::string dir = locus::test::scratchDir("sim_pointcloud");
    const auto r = locus::test::runCommand(simulateCmd(
        dir, "pc", "--world urban --robot spot --length 0.5 --lidar-format pointcloud"));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    locus::RawlogReader reader(dir + "/pc.rawlog");
    mrpt::obs::CObservation::Ptr obs;
    int clouds = 0, odom = 0;
    while (reader.next(obs))
    {
        if (obs->sensorLabel == "kinematic_odom")
        {
            EXPECT_TRUE(dynamic_cast<const mrpt::obs::CObservationRobotPose*>(obs.get()));
            odom++;
            continue;
        }
        const auto* pc = dynamic_cast<const mrpt::obs::CObservationPointCloud*>(obs.get());
        ASSERT_TRUE(pc) << obs->GetRuntimeClass()->className;
        EXPECT_EQ(pc->sensorLabel, "lidar");
        locus::PointCloud c;
        std::vector<int> rings;
        readSimulatedCloud(*pc, c, &rings);
        ASSERT_GT(c.size(), 20000u);
        std::set<int> ringSet(rings.begin(), rings.end());
        EXPECT_EQ(ringSet.size(), 16u);
        float tMax = 0;
        for (std::size_t i = 0; i < c.size(); i++)
        {
            EXPECT_GE(c.time[i], 0.0f);
            EXPECT_LT(c.time[i], 0.1f);
            EXPECT_GE(c.intensity[i], 1.0f);
            EXPECT_LE(c.intensity[i], 255.0f);
            tMax = std::max(tMax, c.time[i]);
        }
        EXPECT_NEAR(tMax, 0.099332f, 1e-7);
        clouds++;
    }
    EXPECT_EQ(clouds, 40);  // 4 s
    EXPECT_EQ(odom, 201);
}

TEST(LocusSimulate, WritesARawlogThatRawlogEditReads)
{
    const std::string dir = locus::test::scratchDir("sim_rawlog_edit");
    const auto r = locus::test::runCommand(
        simulateCmd(dir, "u", "--world urban --robot husky --length 0.5 --seed 2"));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const auto gt = locus::readTum(dir + "/u.tum");
    EXPECT_EQ(gt.size(), 40u + 39 + 39);  // 4 s run
    if (!std::filesystem::exists("/usr/bin/rawlog-edit"))
        GTEST_SKIP() << "rawlog-edit not installed";
    const auto info =
        locus::test::runCommand("/usr/bin/rawlog-edit --info -i " + dir + "/u.rawlog");
    ASSERT_EQ(info.exitCode, 0) << info.output;
    EXPECT_NE(info.output.find("Observations format               : Yes"), std::string::npos)
        << info.output;
    for (const char* label : {"lidar_top", "lidar_front", "lidar_rear", "imu", "wheel_odom"})
        EXPECT_NE(info.output.find(label), std::string::npos) << label;
    // 40 + 39 + 39 sweeps, 401 IMU, 2 x 201 odometry
    EXPECT_NE(info.output.find("Overall number of objects         : 921"), std::string::npos)
        << info.output;
}

TEST(LocusSimulate, BadArgumentsAreOneLineErrors)
{
    const std::string dir = locus::test::scratchDir("sim_bad_args");
    struct Case
    {
        std::string args, expect;
    };
    const Case cases[] = {
        {"--world mine --robot husky --length 5",
         "error: world 'mine': expected tunnel, cave or urban"},
        {"--world cave --robot car --length 5", "error: robot 'car'"},
        {"--world cave --robot spot --length 5 --dropout lidar_top:1:2", "no sensor 'lidar_top'"},
        {"--world cave --robot spot --length -3", "error: world length"},
        {"--world cave --robot spot --length 5 --lidar-format pcd", "error: lidar format 'pcd'"},
        {"--world cave --robot spot --length 5 --range-noise 2", "range noise"},
        {"--world cave --robot spot --length 5 --featureless-length 30",
         "error: --featureless-length / --feature-length: only for --world tunnel"},
        {"--world tunnel --robot spot --length 5 --featureless-length -1",
         "error: world featurelessLength"},
        {"--world tunnel --robot spot --length 5 --featureless-length 30 --feature-length 0",
         "error: world featureLength"},
    };
    for (const auto& c : cases)
    {
        const auto r = locus::test::runCommand(simulateCmd(dir, "bad", c.args));
        EXPECT_EQ(r.exitCode, 1) << c.args << "\n" << r.output;
        EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    }
}

TEST(LocusSimulate, ASingleLidarStampedAtItsSweepStartGetsItsOdometryPrior)
{
    // Spot: one VLP-16 at 10 Hz, each sweep stamped at its start, kinematic odometry at 50 Hz.
    // The stream is ordered by stamps, so when a sweep comes the odometry ends 20 ms before it,
    // while the de-skewed scan's reference is the sweep's middle, 50 ms after it: 70 ms past the
    // newest sample. Refused as an extrapolation, the run had fallen back to constant velocity on
    // every scan (300 m Spot tunnel, seed 7: APE max 1.85 % of distance, pure lidar 0.92 %).
    const std::string dir = locus::test::scratchDir("sim_spot_odometry");
    const auto r = locus::test::runCommand(
        simulateCmd(dir, "s", "--world cave --robot spot --length 8 --seed 7 --speed 1.0"));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const auto o = locus::test::runCommand(
        locus::test::binPath("locus-odometry") + " --quiet --params " +
        locus::test::sourcePath("params/default.yaml") + " --rawlog " + dir + "/s.rawlog" +
        " --out-tum " + dir + "/est.tum --out-stats " + dir + "/stats.csv");
    ASSERT_EQ(o.exitCode, 0) << o.output;
    const std::vector<locus::ScanStats> stats = locus::readStatsCsv(dir + "/stats.csv");
    std::map<std::string, int> priors;
    for (const auto& st : stats) priors[st.prior]++;
    const int rows = int(stats.size());
    ASSERT_GT(rows, 70);  // 8 m at 1 m/s
    // Every scan after the first (which has no previous one) predicts from the odometry.
    EXPECT_EQ(priors["odometry"], rows - 1) << "constant_velocity " << priors["constant_velocity"];
    // and tracks: the run ends within 5 cm of the ground truth's end
    const auto gt = locus::readTum(dir + "/s.tum");
    const auto est = locus::readTum(dir + "/est.tum");
    ASSERT_FALSE(est.empty());
    EXPECT_LT((est.back().T.translation() - gt.back().T.translation()).norm(), 0.05);
}
