// End-to-end: run the built pointclouds2rawlog on small folders and read its output back.
#include <gtest/gtest.h>
#include <locus/common/Trajectory.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/RawlogReader.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/poses/CPose3D.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "io_test_util.h"
#include "locus_test_data.h"

using locus::test::put;
using locus::test::writeFile;

namespace
{
struct RunResult
{
    int exitCode = -1;
    std::string output;  // stdout + stderr
};

RunResult runTool(const std::string& args)
{
    const std::string cmd = locus::test::binPath("pointclouds2rawlog") + " " + args + " 2>&1";
    RunResult r;
    std::FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
    const int status = pclose(p);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

/// Three KITTI scans: scan k has 10 + k points (x = k*100 + i), one NaN point in scan 1.
std::string makeKittiFolder(const std::string& name)
{
    const auto dir = locus::test::scratchDir(name);
    std::filesystem::create_directories(dir + "/scans");
    for (int k = 0; k < 3; k++)
    {
        std::string s;
        for (int i = 0; i < 10 + k; i++)
        {
            const float x = (k == 1 && i == 4) ? std::numeric_limits<float>::quiet_NaN()
                                               : static_cast<float>(k * 100 + i);
            for (float v : {x, 1.0f * i, -0.5f * i, 10.0f + i}) put(s, v);
        }
        char fn[64];
        std::snprintf(fn, sizeof(fn), "/scans/%06d.bin", k);
        writeFile(dir + fn, s);
    }
    writeFile(dir + "/times.txt", "1630577758.5\n1630577759.0\n1630577759.5\n");
    // T_world_sensor: translation (k, 0, 0), no rotation.
    writeFile(dir + "/poses.txt",
              "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n1 0 0 2 0 1 0 0 0 0 1 0\n");
    return dir;
}
}  // namespace

TEST(IoPointclouds2Rawlog, KittiFolderWithTimesPosesDecimation)
{
    ASSERT_TRUE(std::filesystem::exists(locus::test::binPath("pointclouds2rawlog")));
    const auto dir = makeKittiFolder("io_e2e");
    const auto r =
        runTool("--input " + dir + "/scans --format bin --out " + dir + "/out.rawlog --times " +
                dir + "/times.txt --poses-kitti " + dir + "/poses.txt --out-gt " + dir +
                "/gt.tum --decimate 2 --label velo --sensor-pose \"0.5 0 1 90 0 0\"");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("3 scans"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("1 NaN/Inf dropped"), std::string::npos) << r.output;

    locus::RawlogReader rd(dir + "/out.rawlog");
    mrpt::obs::CObservation::Ptr o;
    const double times[3] = {1630577758.5, 1630577759.0, 1630577759.5};
    const mrpt::poses::CPose3D sensorPose(0.5, 0, 1, M_PI / 2, 0, 0);
    for (int k = 0; k < 3; k++)
    {
        ASSERT_TRUE(rd.next(o));
        auto pc = std::dynamic_pointer_cast<mrpt::obs::CObservationPointCloud>(o);
        ASSERT_TRUE(pc);
        EXPECT_EQ(pc->sensorLabel, "velo");
        EXPECT_NEAR(mrpt::Clock::toDouble(pc->timestamp), times[k], 1e-6);
        EXPECT_LT((pc->sensorPose.asVectorVal() - sensorPose.asVectorVal()).norm(), 1e-9);
        locus::PointCloud c;
        locus::fromPointsMap(*pc->pointcloud, c);
        // Points kept after NaN dropping, then every 2nd one.
        std::vector<float> xs;
        for (int i = 0; i < 10 + k; i++)
            if (!(k == 1 && i == 4)) xs.push_back(static_cast<float>(k * 100 + i));
        std::vector<float> want;
        for (std::size_t i = 0; i < xs.size(); i += 2) want.push_back(xs[i]);
        EXPECT_EQ(c.x, want) << "scan " << k;
        ASSERT_TRUE(c.hasIntensity());
        EXPECT_EQ(c.intensity[0], 10.0f);
    }
    EXPECT_FALSE(rd.next(o));

    const auto gt = locus::readTum(dir + "/gt.tum");
    ASSERT_EQ(gt.size(), 3u);
    for (int k = 0; k < 3; k++)
    {
        EXPECT_NEAR(gt[k].t, times[k], 1e-6);
        // T_world_vehicle = T_world_sensor * inv(T_vehicle_sensor)
        const Eigen::Isometry3d Tws = Eigen::Isometry3d(Eigen::Translation3d(k, 0, 0));
        const Eigen::Isometry3d want = Tws * locus::toIsometry(sensorPose).inverse();
        EXPECT_LT((gt[k].T.matrix() - want.matrix()).norm(), 1e-6) << k;
    }
}

TEST(IoPointclouds2Rawlog, NanosecondNamesFirstAndMaxScans)
{
    const auto dir = locus::test::scratchDir("io_e2e_ns");
    const char* names[3] = {"1673400472138016708", "1673400472238200562", "1673400472338327770"};
    for (const char* n : names)
        writeFile(dir + "/" + n + ".pcd",
                  "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nHEIGHT 0\nPOINTS 1\n"
                  "DATA ascii\n1 2 3\n");
    const auto r = runTool("--input " + dir + " --format pcd --out " + dir +
                           "/o.rawlog --first 1 --max-scans 1");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    locus::RawlogReader rd(dir + "/o.rawlog");
    mrpt::obs::CObservation::Ptr o;
    ASSERT_TRUE(rd.next(o));
    EXPECT_NEAR(mrpt::Clock::toDouble(o->timestamp), 1673400472.238200562, 1e-6);
    EXPECT_EQ(o->sensorLabel, "lidar");
    EXPECT_FALSE(rd.next(o));

    // Names that are not nanoseconds: t = i * period.
    const auto r2 =
        runTool("--input " + dir + " --format pcd --out " + dir + "/p.rawlog --period 0.25");
    ASSERT_EQ(r2.exitCode, 0) << r2.output;  // ns names still win over --period
    const auto dir2 = locus::test::scratchDir("io_e2e_period");
    for (const char* n : {"a", "b", "c"})
        writeFile(
            dir2 + "/" + n + ".pcd",
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n");
    const auto r3 = runTool("--input " + dir2 + " --format pcd --out " + dir2 +
                            "/o.rawlog --period 0.25 --start-time 1700000000.5");
    ASSERT_EQ(r3.exitCode, 0) << r3.output;
    locus::RawlogReader rp(dir2 + "/o.rawlog");
    for (int k = 0; k < 3; k++)
    {
        ASSERT_TRUE(rp.next(o));
        EXPECT_NEAR(mrpt::Clock::toDouble(o->timestamp), 1700000000.5 + 0.25 * k, 1e-6);
    }
    // Without --start-time the first file's modification time (not 1970, where rawlog-edit
    // --info would report 0.1 s).
    const auto r4 =
        runTool("--input " + dir2 + " --format pcd --out " + dir2 + "/m.rawlog --period 0.25");
    ASSERT_EQ(r4.exitCode, 0) << r4.output;
    EXPECT_NE(r4.output.find("(the first file's modification time)"), std::string::npos)
        << r4.output;
    locus::RawlogReader rm(dir2 + "/m.rawlog");
    ASSERT_TRUE(rm.next(o));
    const double now = mrpt::Clock::toDouble(mrpt::Clock::now());
    EXPECT_NEAR(mrpt::Clock::toDouble(o->timestamp), now, 600.0);  // written a moment ago
    EXPECT_EQ(std::fmod(mrpt::Clock::toDouble(o->timestamp), 1.0), 0.0);
    ASSERT_TRUE(rm.next(o));
    EXPECT_NEAR(std::fmod(mrpt::Clock::toDouble(o->timestamp), 1.0), 0.25, 1e-6);
    const auto bad =
        runTool("--input " + dir2 + " --format pcd --out " + dir2 + "/x.rawlog --start-time -5");
    EXPECT_NE(bad.exitCode, 0);
    EXPECT_NE(bad.output.find("--start-time"), std::string::npos) << bad.output;
}

TEST(IoPointclouds2Rawlog, BadInputsExitNonZeroNamingTheFile)
{
    const auto dir = makeKittiFolder("io_e2e_bad");
    const std::string base = "--input " + dir + "/scans --format bin --out " + dir + "/o.rawlog";
    auto expectFail = [&](const std::string& args, const std::string& needle)
    {
        const auto r = runTool(args);
        EXPECT_NE(r.exitCode, 0) << args << "\n" << r.output;
        EXPECT_EQ(r.output.rfind("error: ", 0), 0u) << r.output;
        EXPECT_NE(r.output.find(needle), std::string::npos)
            << "'" << needle << "' not in: " << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    };
    expectFail(base + " --times " + dir + "/missing_times.txt", "missing_times.txt");
    writeFile(dir + "/two.txt", "1\n2\n");
    expectFail(base + " --times " + dir + "/two.txt", "two.txt: has 2 times");
    writeFile(dir + "/badpose.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 x 0 1 0 0 0 0 1 0\n");
    expectFail(base + " --poses-kitti " + dir + "/badpose.txt --out-gt " + dir + "/g.tum",
               "badpose.txt:2");
    const auto empty = locus::test::scratchDir("io_e2e_empty");
    expectFail("--input " + empty + " --format pcd --out " + dir + "/o.rawlog", "empty");
    expectFail("--input " + dir + "/scans --format ply --out " + dir + "/o.rawlog", "no .ply file");
    expectFail(base + " --format las", "--format");
    expectFail("--input " + dir + "/scans --format bin", "out");  // missing required option
    expectFail(base + " --sensor-pose \"1 2 3\"", "--sensor-pose");
    writeFile(dir + "/scans/000003.bin", std::string(10, '\0'));
    expectFail(base, "000003.bin");
    EXPECT_FALSE(std::filesystem::exists(dir + "/o.rawlog"));  // no partial output left behind
}
