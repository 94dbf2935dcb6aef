// The command-line programs: locus-snapshot and locus-eval --plot, end to end.
#include <gtest/gtest.h>
#include <locus/common/Trajectory.h>
#include <mrpt/img/CImage.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "locus_test_data.h"
#include "viz_test_util.h"

namespace
{
struct RunResult
{
    int code;
    std::string out, err;
};

RunResult run(const std::string& exe, const std::string& args, const std::string& dir)
{
    const std::string o = dir + "/stdout.txt", e = dir + "/stderr.txt";
    const std::string cmd = locus::test::binPath(exe) + " " + args + " >" + o + " 2>" + e;
    const int rc = std::system(cmd.c_str());
    auto slurp = [](const std::string& p)
    {
        std::ifstream f(p);
        return std::string(std::istreambuf_iterator<char>(f), {});
    };
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(o), slurp(e)};
}

/// A binary little-endian PLY as locus-odometry --out-map writes it (x y z nx ny nz float32).
void writePly(const std::string& path, int n)
{
    std::ofstream f(path, std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex " << n * n
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty "
         "float ny\nproperty float nz\nend_header\n";
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
        {
            const float v[6] = {0.2f * i, 0.2f * j, 0.05f * i, 0, 0, 1};
            f.write(reinterpret_cast<const char*>(v), sizeof(v));
        }
}

locus::Trajectory line(double t0, double dx)
{
    locus::Trajectory t;
    for (int i = 0; i < 20; i++)
    {
        locus::StampedPose p;
        p.t = t0 + 0.1 * i;
        p.T.translation() = Eigen::Vector3d(1 + 0.4 * i + dx * i, 5 + 0.2 * i, 0.5);
        t.push_back(p);
    }
    return t;
}

bool exists(const std::string& exe)
{
    return std::filesystem::exists(locus::test::binPath(exe));
}
}  // namespace

TEST(VizApps, SnapshotFromPlyWithTrajectories)
{
    if (!exists("locus-snapshot")) GTEST_SKIP() << "locus-snapshot not built";
    const std::string dir = locus::test::scratchDir("viz_app_snapshot");
    writePly(dir + "/map.ply", 100);
    locus::writeTum(dir + "/a.tum", line(0, 0));
    locus::writeTum(dir + "/b.tum", line(0, 0.02));
    for (const char* view : {"top", "side", "perspective"})
    {
        const std::string png = dir + "/snap_" + view + ".png";
        const RunResult r =
            run("locus-snapshot",
                "--map " + dir + "/map.ply --traj " + dir + "/a.tum:estimate --traj " + dir +
                    "/b.tum:'ground truth' --view " + view +
                    " --size 640x400 --point-size 3 --out " + png,
                dir);
        ASSERT_EQ(r.code, 0) << r.err;
        EXPECT_NE(r.out.find("10000 points, 2 trajectories"), std::string::npos) << r.out;
        mrpt::img::CImage img;
        ASSERT_TRUE(img.loadFromFile(png));
        EXPECT_EQ(img.getWidth(), 640u);
        EXPECT_EQ(img.getHeight(), 400u);
        EXPECT_GT(locus::test::pixelStats(img, {20, 22, 28}).fractionNotBackground, 0.1) << view;
    }
}

TEST(VizApps, SnapshotFromSampleRawlogAlongTrajectory)
{
    if (!exists("locus-snapshot")) GTEST_SKIP() << "locus-snapshot not built";
    const std::string rawlog = locus::test::sourcePath("sample/balm_os0_indoor_30.rawlog");
    const std::string gt = locus::test::sourcePath("sample/balm_os0_indoor_30_gt.tum");
    if (!std::filesystem::exists(rawlog)) GTEST_SKIP() << "sample not found";
    const std::string dir = locus::test::scratchDir("viz_app_rawlog");
    const RunResult r = run("locus-snapshot",
                            "--rawlog " + rawlog + " --tum " + gt + ":reference --voxel 0.1" +
                                " --color intensity --view perspective --size 800x600 --out " +
                                dir + "/sample.png --title 'sample, 30 scans'",
                            dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("assembled 30 of 30 scans"), std::string::npos) << r.out;
    mrpt::img::CImage img;
    ASSERT_TRUE(img.loadFromFile(dir + "/sample.png"));
    EXPECT_EQ(img.getWidth(), 800u);
    const auto st = locus::test::pixelStats(img, {20, 22, 28});
    EXPECT_GT(st.fractionNotBackground, 0.1);
    EXPECT_GT(st.distinctColours, 50u);
}

TEST(VizApps, SnapshotBadInputIsOneErrorLine)
{
    if (!exists("locus-snapshot")) GTEST_SKIP() << "locus-snapshot not built";
    const std::string dir = locus::test::scratchDir("viz_app_errors");
    writePly(dir + "/map.ply", 10);
    struct Case
    {
        std::string args, want;
    };
    for (const Case& c :
         {Case{"--out x.png", "exactly one of --map or --rawlog"},
          Case{"--map " + dir + "/none.ply --out " + dir + "/x.png", "none.ply"},
          Case{"--map " + dir + "/map.ply --size 12x9000 --out " + dir + "/x.png", "--size"},
          Case{"--map " + dir + "/map.ply --color intensity --out " + dir + "/x.png",
               "no intensity"},
          Case{"--map " + dir + "/map.ply --view front --out " + dir + "/x.png", "view"},
          Case{"--map " + dir + "/map.ply --traj " + dir + "/none.tum --out " + dir + "/x.png",
               "none.tum"},
          Case{"--rawlog " + dir + "/r.rawlog --out " + dir + "/x.png", "needs --tum"},
          Case{"--map " + dir + "/map.ply --out /proc/none/x.png", "/proc/none/x.png"},
          Case{"--map " + dir + "/map.ply", "--out"}})
    {
        const RunResult r = run("locus-snapshot", c.args, dir);
        EXPECT_EQ(r.code, 1) << c.args;
        EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << c.args << " -> " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << " -> " << r.err;
        EXPECT_NE(r.err.find(c.want), std::string::npos) << c.args << " -> " << r.err;
    }
}

TEST(VizApps, EvalWritesTrajectoryAndApePlots)
{
    if (!exists("locus-eval")) GTEST_SKIP() << "locus-eval not built";
    const std::string dir = locus::test::scratchDir("viz_app_eval");
    locus::writeTum(dir + "/gt.tum", line(100, 0));
    locus::writeTum(dir + "/est.tum", line(100, 0.03));
    const RunResult r =
        run("locus-eval",
            "--gt " + dir + "/gt.tum --est " + dir + "/est.tum --plot " + dir + "/plots", dir);
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* f : {"trajectory_topdown.png", "ape_over_time.png"})
    {
        mrpt::img::CImage img;
        ASSERT_TRUE(img.loadFromFile(dir + "/plots/" + f)) << f;
        EXPECT_GT(locus::test::pixelStats(img, {255, 255, 255}).fractionNotBackground, 0.02);
        EXPECT_NE(r.out.find(f), std::string::npos) << r.out;
    }
    const RunResult bad = run(
        "locus-eval", "--gt " + dir + "/gt.tum --est " + dir + "/est.tum --plot /proc/none/p", dir);
    EXPECT_EQ(bad.code, 1);
    EXPECT_NE(bad.err.find("error: /proc/none/p"), std::string::npos) << bad.err;
}
