// End-to-end runs of the locus-odometry app: outputs, summary, bad input, interruption.
#include <gtest/gtest.h>
#include <locus/common/Trajectory.h>
#include <locus/io/RawlogWriter.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/system/datetime.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

#include "app_runner.h"
#include "locus_test_data.h"
#include "sequence_runner.h"

namespace
{
using Run = locus::test::AppRun;
Run runCmd(const std::string& cmd)
{
    return locus::test::runApp(cmd);
}

/// A small rawlog from real udacity HDL-64E scans (first n), written with the io module.
std::string makeRawlog(const std::string& dir, std::size_t n)
{
    const auto files =
        locus::listScanFiles(locus::test::dataPath("udacity_kitti_raw_hdl64/data_1"), "pcd");
    const std::string path = dir + "/udacity.rawlog";
    locus::RawlogWriter w(path);
    for (std::size_t i = 0; i < n && i < files.size(); i++)
    {
        locus::PointCloud c;
        locus::readCloud(files[i], "pcd", c);
        auto obs = mrpt::obs::CObservationPointCloud::Create();
        obs->pointcloud = locus::toPointsMap(c);
        obs->sensorLabel = "lidar";
        obs->timestamp = mrpt::Clock::fromDouble(1000.0 + 0.1 * i);
        w.write(obs);
    }
    w.close();
    return path;
}
}  // namespace

TEST(OdometryApp, WritesTrajectoryStatsMapAndSummary)
{
    LOCUS_REQUIRE_DATA("udacity_kitti_raw_hdl64/data_1");
    const auto dir = locus::test::scratchDir("app_run");
    const auto rawlog = makeRawlog(dir, 8);
    const auto r =
        runCmd(locus::test::binPath("locus-odometry") + " --rawlog " + rawlog + " --params " +
               locus::test::sourcePath("params/default.yaml") + " --out-tum " + dir +
               "/o.tum --out-stats " + dir + "/o.csv --out-map " + dir + "/m.ply --quiet");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("scans: 8 processed, 0 skipped"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("peak RSS"), std::string::npos);
    const auto traj = locus::readTum(dir + "/o.tum");
    ASSERT_EQ(traj.size(), 8u);
    EXPECT_NEAR(traj[3].t, 1000.3, 1e-6);
    EXPECT_GT(traj.back().T.translation().norm(), 4.0);  // ~7.6 m/s for 0.7 s
    std::ifstream csv(dir + "/o.csv");
    std::string line;
    int rows = 0;
    std::getline(csv, line);
    EXPECT_EQ(line.rfind("index,stamp,points_in,points_filtered,leaf_size,ms_total", 0), 0u);
    while (std::getline(csv, line)) rows++;
    EXPECT_EQ(rows, 8);
    std::ifstream ply(dir + "/m.ply");
    std::getline(ply, line);
    EXPECT_EQ(line, "ply");
}

TEST(OdometryApp, BadInputGivesOneLineErrorNamingIt)
{
    const auto dir = locus::test::scratchDir("app_bad");
    std::ofstream(dir + "/bad.yaml") << "preprocess:\n  voxel:\n    n_desired: 0\n";
    const std::string exe = locus::test::binPath("locus-odometry");
    auto r =
        runCmd(exe + " --rawlog /nonexistent.rawlog --params " +
               locus::test::sourcePath("params/default.yaml") + " --out-tum " + dir + "/o.tum");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.out.find("error: /nonexistent.rawlog"), std::string::npos) << r.out;
    r = runCmd(exe + " --rawlog x.rawlog --params " + dir + "/bad.yaml --out-tum " + dir +
               "/o.tum");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.out.find("bad.yaml: key 'preprocess.voxel.n_desired'"), std::string::npos) << r.out;
    r = runCmd(exe + " --params " + dir + "/bad.yaml");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.out.find("error: command line"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("(missing: --rawlog, --out-tum)"), std::string::npos) << r.out;
    r = runCmd(exe + " --help");
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.out.find("Example:\n   locus-odometry --rawlog "), std::string::npos) << r.out;
}

TEST(OdometryApp, InterruptedRunKeepsEveryProcessedScan)
{
    LOCUS_REQUIRE_DATA("udacity_kitti_raw_hdl64/data_1");
    const auto dir = locus::test::scratchDir("app_kill");
    const auto rawlog = makeRawlog(dir, 22);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0)
    {
        const std::string exe = locus::test::binPath("locus-odometry");
        const std::string params = locus::test::sourcePath("params/default.yaml");
        const std::string tum = dir + "/o.tum", csv = dir + "/o.csv";
        execl(exe.c_str(), exe.c_str(), "--rawlog", rawlog.c_str(), "--params", params.c_str(),
              "--out-tum", tum.c_str(), "--out-stats", csv.c_str(), "--quiet",
              static_cast<char*>(nullptr));
        _exit(127);
    }
    // Kill it hard (SIGKILL: no handler runs) as soon as a few poses are on disk.
    std::size_t seen = 0;
    for (int i = 0; i < 400 && seen < 3; i++)
    {
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
        std::ifstream f(dir + "/o.tum");
        std::string l;
        seen = 0;
        while (std::getline(f, l)) seen += !l.empty() && l[0] != '#';
    }
    kill(pid, SIGKILL);
    int st = 0;
    waitpid(pid, &st, 0);
    const auto traj = locus::readTum(dir + "/o.tum");  // parseable: every line complete
    EXPECT_GE(traj.size(), 3u);
    for (std::size_t i = 1; i < traj.size(); i++) EXPECT_GT(traj[i].t, traj[i - 1].t);
}
