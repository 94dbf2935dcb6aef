// The MRPT-side outputs of locus-odometry, read back by MRPT's own tools: the keyframe simplemap
// (observations2map builds its map), the pose-annotated rawlog (rawlog-edit --export-txt lists the
// poses) and the whole-run map (.ply / .mm).
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/common/KdTree.h>
#include <locus/common/Trajectory.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/RawlogReader.h>
#include <locus/io/ScanReaders.h>
#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/obs/CObservation3DRangeScan.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>
#include <mrpt/system/datetime.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app_runner.h"
#include "locus_test_data.h"

namespace
{
using Run = locus::test::AppRun;
Run runCmd(const std::string& cmd)
{
    return locus::test::runApp(cmd);
}

const std::string kSample = "sample/balm_os0_indoor_30.rawlog";  // 30 real OS0-128 scans

Run odometry(const std::string& args, const std::string& rawlog = "")
{
    return runCmd(locus::test::binPath("locus-odometry") + " --rawlog " +
                  (rawlog.empty() ? locus::test::sourcePath(kSample) : rawlog) + " --params " +
                  locus::test::sourcePath("params/default.yaml") + " --quiet " + args);
}

/// The TUM pose with this stamp (to 1 us).
const locus::StampedPose* poseAt(const locus::Trajectory& traj, double t)
{
    for (const auto& p : traj)
        if (std::abs(p.t - t) < 1e-6) return &p;
    return nullptr;
}

double translationGap(const mrpt::poses::CPose3D& a, const Eigen::Isometry3d& b)
{
    return (Eigen::Vector3d(a.x(), a.y(), a.z()) - b.translation()).norm();
}
}  // namespace

TEST(MrptOutputs, SimplemapHoldsEveryKeyframeAndObservations2mapBuildsTheRunsMap)
{
    const auto dir = locus::test::scratchDir("mrpt_simplemap");
    const auto r = odometry("--out-tum " + dir + "/o.tum --out-simplemap " + dir +
                            "/k.simplemap --out-global-map " + dir + "/g.ply");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto traj = locus::readTum(dir + "/o.tum");
    ASSERT_EQ(traj.size(), 30u);

    mrpt::maps::CSimpleMap sm;
    ASSERT_TRUE(sm.loadFromFile(dir + "/k.simplemap"));
    ASSERT_GE(sm.size(), 2u);  // the first scan and at least one more keyframe (0.8 m, 48 deg)
    EXPECT_NE(r.out.find("simplemap: " + dir + "/k.simplemap (" + std::to_string(sm.size()) +
                         " keyframes)"),
              std::string::npos)
        << r.out;
    locus::PointCloud expected;  // each keyframe's points placed at its pose
    for (std::size_t i = 0; i < sm.size(); i++)
    {
        const auto& [pdf, sf] = sm.get(i);
        ASSERT_EQ(sf->size(), 1u);
        const auto obs = sf->getObservationByClass<mrpt::obs::CObservation3DRangeScan>();
        ASSERT_TRUE(obs);
        EXPECT_EQ(obs->sensorLabel, "LOCUS_KEYFRAME");
        ASSERT_TRUE(obs->hasPoints3D);
        EXPECT_GT(obs->points3D_x.size(), 1000u);
        // The keyframe's pose is the trajectory's pose at its stamp, with a covariance.
        const auto* p = poseAt(traj, mrpt::Clock::toDouble(obs->timestamp));
        ASSERT_TRUE(p) << i;
        const auto g = std::dynamic_pointer_cast<const mrpt::poses::CPose3DPDFGaussian>(pdf);
        ASSERT_TRUE(g);
        EXPECT_LT(translationGap(g->mean, p->T), 1e-5);
        for (int k = 0; k < 6; k++) EXPECT_GT(g->cov(k, k), 0.0) << k;
        for (std::size_t j = 0; j < obs->points3D_x.size(); j++)
        {
            const auto w = g->mean.composePoint(
                mrpt::math::TPoint3D(obs->points3D_x[j], obs->points3D_y[j], obs->points3D_z[j]));
            expected.push_back(float(w.x), float(w.y), float(w.z));
        }
    }
    EXPECT_EQ(mrpt::Clock::toDouble(std::get<1>(sm.get(0))->getObservationByIndex(0)->timestamp),
              traj.front().t);

    // MRPT's own observations2map: every keyframe point at its keyframe's pose (MRPT 2.5.8 would
    // stack CObservationPointCloud keyframes at the origin), and on the whole-run map.
    if (!std::filesystem::exists("/usr/bin/observations2map")) GTEST_SKIP() << "no mrpt-apps";
    std::ofstream(dir + "/o2m.ini") << "[MappingApplication]\npointsMap_count=1\n"
                                       "[MappingApplication_pointsMap_00_insertOpts]\n"
                                       "minDistBetweenLaserPoints=0\n";
    const auto o2m =
        runCmd("cd " + dir + " && observations2map o2m.ini k.simplemap " + dir + "/o2m");
    ASSERT_EQ(o2m.status, 0) << o2m.out;
    ASSERT_NE(o2m.out.find("done: " + std::to_string(sm.size()) + " observations"),
              std::string::npos)
        << o2m.out;
    std::ifstream txt(dir + "/o2m_mrpt__maps__CSimplePointsMap_00.txt");
    ASSERT_TRUE(txt) << o2m.out;
    locus::PointCloud built;
    double x, y, z;
    for (std::string line; std::getline(txt, line);)
        if (std::istringstream(line) >> x >> y >> z) built.push_back(float(x), float(y), float(z));
    ASSERT_EQ(built.size(), expected.size());
    double worst = 0;
    for (std::size_t i = 0; i < built.size(); i++)
        worst = std::max(worst, double((built.point(i) - expected.point(i)).norm()));
    EXPECT_LT(worst, 1e-3);  // the text file's precision
    const locus::PointCloud global = locus::readCloud(dir + "/g.ply", "ply");
    ASSERT_GT(global.size(), 1000u);
    const locus::KdTree tree(&global);
    std::size_t near = 0;
    for (std::size_t i = 0; i < built.size(); i++)
    {
        const float q[3] = {built.x[i], built.y[i], built.z[i]};
        std::uint32_t idx;
        float d2;
        near += tree.nearest(q, 0.4f * 0.4f, idx, d2);  // within 2 voxels
    }
    EXPECT_GT(double(near) / double(built.size()), 0.99) << near << " of " << built.size();
}

TEST(MrptOutputs, PoseAnnotatedRawlogIsListedByRawlogEditAndIgnoredOnARerun)
{
    const auto dir = locus::test::scratchDir("mrpt_rawlog");
    const auto r = odometry("--out-tum " + dir + "/o.tum --out-rawlog " + dir + "/p.rawlog");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("(60 observations, poses labelled LOCUS_POSE)"), std::string::npos)
        << r.out;
    const auto traj = locus::readTum(dir + "/o.tum");
    ASSERT_EQ(traj.size(), 30u);

    // The stream: each scan, then its pose (same stamp).
    locus::RawlogReader reader(dir + "/p.rawlog");
    mrpt::obs::CObservation::Ptr obs;
    std::size_t i = 0, poses = 0;
    double lastScan = -1;
    while (reader.next(obs))
    {
        if (const auto rp = std::dynamic_pointer_cast<mrpt::obs::CObservationRobotPose>(obs))
        {
            ASSERT_EQ(i % 2, 1u);
            EXPECT_EQ(rp->sensorLabel, "LOCUS_POSE");
            EXPECT_NEAR(mrpt::Clock::toDouble(rp->timestamp), lastScan, 1e-6);
            EXPECT_LT(translationGap(rp->pose.mean, traj[poses].T), 1e-6);
            poses++;
        }
        else
        {
            ASSERT_EQ(i % 2, 0u);
            lastScan = mrpt::Clock::toDouble(obs->timestamp);
        }
        i++;
    }
    EXPECT_EQ(poses, 30u);

    // rawlog-edit --export-txt: one line per pose, x y z as in the TUM file.
    if (!std::filesystem::exists("/usr/bin/rawlog-edit")) GTEST_SKIP() << "no mrpt-apps";
    const auto ex = runCmd("cd " + dir + " && rawlog-edit --export-txt -i p.rawlog");
    ASSERT_EQ(ex.status, 0) << ex.out;
    std::ifstream txt(dir + "/p_LOCUS_POSE.txt");
    ASSERT_TRUE(txt) << ex.out;
    std::size_t rows = 0;
    for (std::string line; std::getline(txt, line);)
    {
        if (line.empty() || line[0] == '%') continue;
        std::istringstream in(line);
        double t, x, y, z;
        ASSERT_TRUE(in >> t >> x >> y >> z) << line;
        ASSERT_LT(rows, traj.size());
        EXPECT_NEAR(t, traj[rows].t, 1e-5);
        EXPECT_NEAR(x, traj[rows].T.translation().x(), 1e-4);  // printed with 5 decimals
        EXPECT_NEAR(y, traj[rows].T.translation().y(), 1e-4);
        EXPECT_NEAR(z, traj[rows].T.translation().z(), 1e-4);
        rows++;
    }
    EXPECT_EQ(rows, 30u);

    // Re-running on the annotated rawlog: its poses are not odometry, the result is the same.
    const auto again = odometry("--out-tum " + dir + "/o2.tum", dir + "/p.rawlog");
    ASSERT_EQ(again.status, 0) << again.out;
    EXPECT_NE(again.out.find("30 'LOCUS_POSE' poses of an earlier run ignored"), std::string::npos)
        << again.out;
    const auto traj2 = locus::readTum(dir + "/o2.tum");
    ASSERT_EQ(traj2.size(), traj.size());
    EXPECT_LT((traj2.back().T.translation() - traj.back().T.translation()).norm(), 1e-9);
}

TEST(MrptOutputs, GlobalMapAsMrptPointsMapStaysWithinItsBound)
{
    const auto dir = locus::test::scratchDir("mrpt_global");
    auto r = odometry("--out-tum " + dir + "/o.tum --out-global-map " + dir + "/g.mm");
    ASSERT_EQ(r.status, 0) << r.out;
    const locus::PointCloud fine = locus::loadPointsMapFile(dir + "/g.mm");
    EXPECT_GT(fine.size(), 5000u);
    EXPECT_EQ(locus::readCloud(dir + "/g.mm").size(), fine.size());  // what locus-snapshot reads
    EXPECT_NE(r.out.find("global map: " + dir + "/g.mm (" + std::to_string(fine.size()) +
                         " points, voxel 0.2 m)"),
              std::string::npos)
        << r.out;
    // A bound of 2000 points: the grid coarsens (0.4, 0.8, ... m) instead of growing.
    r = odometry("--out-tum " + dir + "/o.tum --out-global-map " + dir +
                 "/b.mm --global-map-max-points 2000");
    ASSERT_EQ(r.status, 0) << r.out;
    const locus::PointCloud bounded = locus::loadPointsMapFile(dir + "/b.mm");
    EXPECT_LE(bounded.size(), 2000u);
    EXPECT_GT(bounded.size(), 200u);
    EXPECT_EQ(r.out.find("voxel 0.2 m"), std::string::npos) << r.out;

    // Bad options are named before anything runs.
    for (const auto& [args, expected] : std::vector<std::pair<std::string, std::string>>{
             {"--out-global-map " + dir + "/g.xyz", "--out-global-map: " + dir + "/g.xyz"},
             {"--out-global-map " + dir + "/g.ply --global-map-resolution 0",
              "--global-map-resolution"},
             {"--out-simplemap " + dir + "/k.simplemap --simplemap-obs laser", "--simplemap-obs"},
             {"--out-rawlog /nonexistent/dir/p.rawlog", "/nonexistent/dir/p.rawlog"}})
    {
        r = odometry("--out-tum " + dir + "/x.tum " + args);
        EXPECT_EQ(r.status, 1) << args << "\n" << r.out;
        EXPECT_NE(r.out.find("error: " + expected), std::string::npos) << args << "\n" << r.out;
    }
    EXPECT_THROW(locus::loadPointsMapFile(dir + "/o.tum"), locus::Error);
    // A map that cannot be written (its folder is gone) is named; the others are still written.
    r = odometry("--out-tum " + dir + "/y.tum --out-simplemap " + dir +
                 "/y.simplemap --out-global-map " + dir + "/gone/g.ply");
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("error: " + dir + "/gone/g.ply"), std::string::npos) << r.out;
    mrpt::maps::CSimpleMap sm;
    EXPECT_TRUE(sm.loadFromFile(dir + "/y.simplemap"));
    EXPECT_GE(sm.size(), 2u);
    EXPECT_EQ(locus::readTum(dir + "/y.tum").size(), 30u);
}

TEST(MrptOutputs, PointCloudKeyframesForMolaStyleConsumers)
{
    const auto dir = locus::test::scratchDir("mrpt_simplemap_pc");
    const auto r = odometry("--out-tum " + dir + "/o.tum --out-simplemap " + dir +
                            "/k.simplemap --simplemap-obs pointcloud");
    ASSERT_EQ(r.status, 0) << r.out;
    mrpt::maps::CSimpleMap sm;
    ASSERT_TRUE(sm.loadFromFile(dir + "/k.simplemap"));
    ASSERT_GE(sm.size(), 2u);
    const auto obs =
        std::get<1>(sm.get(1))->getObservationByClass<mrpt::obs::CObservationPointCloud>();
    ASSERT_TRUE(obs);
    ASSERT_TRUE(obs->pointcloud);
    EXPECT_GT(obs->pointcloud->size(), 1000u);
    EXPECT_EQ(obs->sensorPose, mrpt::poses::CPose3D());  // the points are in the body frame
}
