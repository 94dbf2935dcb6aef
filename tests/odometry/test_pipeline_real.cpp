// Integration tests on real lidar data from ../shared/data (see each folder's SOURCE.md).
#include <gtest/gtest.h>
#include <locus/eval/Evaluate.h>
#include <locus/preprocess/AdaptiveVoxelFilter.h>
#include <locus/preprocess/NormalEstimator.h>
#include <locus/preprocess/RangeFilter.h>
#include <locus/registration/Registration.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>

#include "locus_test_data.h"
#include "sequence_runner.h"

using locus::test::dataPath;

TEST(RealSequence, BalmIndoorMeetsTheAccuracyTarget)
{
    // 80 scans at 2 Hz, up to 43 deg between consecutive scans. Target: APE RMSE <= 0.15 m and
    // max <= 0.30 m with --align origin, no scan skipped (KISS-ICP: 0.59 m here).
    LOCUS_REQUIRE_DATA("balm_os0_indoor/scans");
    const auto times = locus::readTimesFile(dataPath("balm_os0_indoor/times.txt"));
    std::vector<locus::ScanStats> stats;
    const auto est = locus::test::runSequence(
        dataPath("balm_os0_indoor/scans"), "bin",
        locus::loadOdometryParams(locus::test::sourcePath("params/default.yaml")), times, &stats);
    ASSERT_EQ(est.size(), 80u);
    for (const auto& s : stats) EXPECT_FALSE(s.skipped) << s.index;
    const auto gt = locus::readTum(dataPath("balm_os0_indoor/poses_tum.txt"));
    locus::EvalOptions opt;
    opt.alignment = locus::Alignment::Origin;
    const auto r = locus::evaluate(gt, est, opt);
    EXPECT_EQ(r.matched, 80u);
    EXPECT_LE(r.ape.transRmse, 0.15);
    EXPECT_LE(r.ape.transMax, 0.30);
    RecordProperty("ape_rmse_m", std::to_string(r.ape.transRmse));
    std::printf("balm: APE rmse %.4f m, max %.4f m, rot mean %.3f deg\n", r.ape.transRmse,
                r.ape.transMax, r.ape.rotMeanDeg);
}

TEST(RealSequence, StaticSensorsDoNotDrift)
{
    // nebula_static_vlp16_hesai: 4 sensors x 5 scans, sensor static: final pose within 0.02 m / 0.2
    // deg.
    for (const char* sensor :
         {"velodyne_vlp16", "hesai_pandarqt64", "hesai_pandarxt32m", "hesai_pandar40p"})
    {
        const std::string dir = std::string("nebula_static_vlp16_hesai/") + sensor;
        LOCUS_REQUIRE_DATA(dir);
        const auto est =
            locus::test::runSequence(dataPath(dir), "pcd", locus::OdometryParams::defaults());
        ASSERT_EQ(est.size(), 5u) << sensor;
        const auto& T = est.back().T;
        EXPECT_LT(T.translation().norm(), 0.02) << sensor;
        EXPECT_LT(Eigen::AngleAxisd(T.linear()).angle() * 180 / M_PI, 0.2) << sensor;
    }
}

TEST(RealSequence, UrbanDrivingHdl64EveryScanRegisteredAtPlausibleSpeed)
{
    // udacity_kitti_raw_hdl64/data_1: 22 scans at 10 Hz, ~7.6 m/s (ICP-checked in SOURCE.md).
    LOCUS_REQUIRE_DATA("udacity_kitti_raw_hdl64/data_1");
    std::vector<locus::ScanStats> stats;
    const auto est = locus::test::runSequence(dataPath("udacity_kitti_raw_hdl64/data_1"), "pcd",
                                              locus::OdometryParams::defaults(), {}, &stats);
    ASSERT_EQ(est.size(), 22u);
    for (std::size_t i = 1; i < est.size(); i++)
    {
        const double v = (est[i].T.translation() - est[i - 1].T.translation()).norm() / 0.1;
        EXPECT_GT(v, 6.0) << i;
        EXPECT_LT(v, 9.5) << i;
        EXPECT_FALSE(stats[i].s2mRejected) << i;
        EXPECT_GT(stats[i].s2mInlierRatio, 0.6) << i;
    }
}

TEST(RealSequence, FailedRegistrationFallsBackToThePriorAndReacquires)
{
    // udacity HDL-64E at ~7.6 m/s; scan 11 is replaced by garbage (5000 random points in a 200 m
    // cube: a blinded / corrupted sweep that still has enough points). Its registration must fail
    // and be marked, its pose must be the constant-velocity prior, it must not enter the map, and
    // the next scans must register again and end where the clean run ends.
    LOCUS_REQUIRE_DATA("udacity_kitti_raw_hdl64/data_1");
    const auto params = locus::OdometryParams::defaults();
    const auto clean =
        locus::test::runSequence(dataPath("udacity_kitti_raw_hdl64/data_1"), "pcd", params);
    ASSERT_EQ(clean.size(), 22u);

    locus::LidarOdometry odom(params);
    const auto files = locus::listScanFiles(dataPath("udacity_kitti_raw_hdl64/data_1"), "pcd");
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-100.0f, 100.0f);
    std::vector<locus::ScanStats> stats;
    locus::Trajectory est;
    for (std::size_t i = 0; i < files.size(); i++)
    {
        locus::PointCloud c;
        if (i == 11)
            for (int k = 0; k < 5000; k++) c.push_back(u(rng), u(rng), u(rng));
        else
            locus::readCloud(files[i], "pcd", c);
        auto obs = mrpt::obs::CObservationPointCloud::Create();
        obs->pointcloud = locus::toPointsMap(c);
        obs->sensorLabel = "lidar";
        obs->timestamp = mrpt::Clock::fromDouble(0.1 * double(i));
        ASSERT_TRUE(odom.process(obs)) << i;  // never skipped: the scan itself is well formed
        est.push_back(odom.currentPose());
        stats.push_back(odom.lastStats());
    }
    ASSERT_EQ(est.size(), 22u);
    EXPECT_TRUE(stats[11].s2mRejected);
    EXPECT_FALSE(stats[11].keyframe);
    const Eigen::Vector3d v10 = est[10].T.translation() - est[9].T.translation();
    const Eigen::Vector3d v11 = est[11].T.translation() - est[10].T.translation();
    EXPECT_LT((v11 - v10).norm(), 0.05);  // the constant-velocity prior
    for (std::size_t i = 13; i < 22; i++)
    {
        EXPECT_FALSE(stats[i].s2mRejected) << i;
        EXPECT_GT(stats[i].s2mInlierRatio, 0.6) << i;
    }
    const double endGap = (est.back().T.translation() - clean.back().T.translation()).norm();
    std::printf("garbage scan 11: rejected %d, end %.3f m from the clean run\n",
                int(stats[11].s2mRejected), endGap);
    EXPECT_LT(endGap, 0.10);
}

TEST(RealSequence, BitIdenticalForOneAndTwoThreads)
{
    LOCUS_REQUIRE_DATA("udacity_kitti_raw_hdl64/data_1");
    auto p = locus::OdometryParams::defaults();
    p.threads = 1;
    const auto a = locus::test::runSequence(dataPath("udacity_kitti_raw_hdl64/data_1"), "pcd", p,
                                            {}, nullptr, 10);
    p.threads = 2;
    const auto b = locus::test::runSequence(dataPath("udacity_kitti_raw_hdl64/data_1"), "pcd", p,
                                            {}, nullptr, 10);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); i++)
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 4; c++)
                ASSERT_EQ(a[i].T.matrix()(r, c), b[i].T.matrix()(r, c)) << i;
}

TEST(RealSequence, IkdTreeRebuildsOnTheWorkerGiveTheSameTrajectory)
{
    // map.ikd_background_rebuild_size: rebuilds handed to the worker thread and settled at the
    // next map modification change the tree's shape, never an answer: the trajectory is
    // bit-identical to the one with every rebuild on the odometry's thread.
    LOCUS_REQUIRE_DATA("balm_os0_indoor/scans");
    const auto times = locus::readTimesFile(dataPath("balm_os0_indoor/times.txt"));
    auto p = locus::loadOdometryParams(locus::test::sourcePath("params/default.yaml"));
    p.map.type = "ikd_tree";
    p.map.refineNormalsK = 0;
    p.map.ikdBackgroundRebuildSize = 0;
    const auto a =
        locus::test::runSequence(dataPath("balm_os0_indoor/scans"), "bin", p, times, nullptr, 40);
    p.map.ikdBackgroundRebuildSize = 500;
    const auto b =
        locus::test::runSequence(dataPath("balm_os0_indoor/scans"), "bin", p, times, nullptr, 40);
    ASSERT_EQ(a.size(), 40u);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); i++)
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 4; c++)
                ASSERT_EQ(a[i].T.matrix()(r, c), b[i].T.matrix()(r, c)) << i;
}

namespace
{
Eigen::Isometry3d readMatrix4(const std::string& path)
{
    std::ifstream f(path);
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) f >> M(r, c);
    EXPECT_TRUE(bool(f)) << path;
    return Eigen::Isometry3d(M);
}

locus::PointCloud prepared(const std::string& path, const std::string& fmt, int nDesired)
{
    locus::PointCloud raw, out;
    locus::readCloud(path, fmt, raw);
    locus::AdaptiveVoxelFilterParams vp;
    vp.n_desired = nDesired;
    vp.max_passes = 4;
    locus::AdaptiveVoxelFilter vf(vp);
    vf.filter(raw, out);
    locus::NormalEstimator ne;
    ne.compute(out, Eigen::Vector3f::Zero());
    return out;
}
}  // namespace

TEST(RealPairs, Hdl32PairMatchesTheReferenceTransform)
{
    // small_gicp / fast_gicp pair (HDL-32E), reference T_target_source; fast_gicp's own test
    // accepts 0.05 m / 1.0 deg against it, the reference itself being an estimate good to ~2-3 cm.
    LOCUS_REQUIRE_DATA("registration_pairs/small_gicp/source.ply");
    const auto src = prepared(dataPath("registration_pairs/small_gicp/source.ply"), "ply", 5000);
    const auto tgt = prepared(dataPath("registration_pairs/small_gicp/target.ply"), "ply", 5000);
    const Eigen::Isometry3d ref =
        readMatrix4(dataPath("registration_pairs/small_gicp/T_target_source.txt"));
    locus::CloudTarget target(tgt);
    for (auto residual : {locus::ResidualType::NormalGicp, locus::ResidualType::PointToPlane})
    {
        locus::RegistrationParams rp;
        rp.residual = residual;
        rp.maxCorrespondenceDistance = 1.0;
        rp.maxIterations = 50;
        rp.transformationEpsilon = 1e-5;
        locus::Registration reg(2);
        const auto r = reg.align(src, target, Eigen::Isometry3d::Identity(), rp);
        ASSERT_TRUE(r.valid);
        const double dt = (r.T.translation() - ref.translation()).norm();
        const double dr =
            Eigen::AngleAxisd(r.T.linear().transpose() * ref.linear()).angle() * 180 / M_PI;
        EXPECT_LT(dt, 0.05) << locus::toString(residual);
        EXPECT_LT(dr, 1.0) << locus::toString(residual);
        std::printf("small_gicp pair %s: |dt| %.4f m, rot %.3f deg, %d iterations\n",
                    locus::toString(residual), dt, dr, r.iterations);
    }
}

namespace
{
struct PairCase
{
    const char* name;
    const char* source;  // registered INTO target: T_target_source
    const char* target;
    const char* format;
};

locus::RegistrationResult alignPair(const PairCase& c, locus::ResidualType residual)
{
    const auto src = prepared(dataPath(c.source), c.format, 5000);
    const auto tgt = prepared(dataPath(c.target), c.format, 5000);
    locus::CloudTarget target(tgt);
    locus::RegistrationParams rp;
    rp.residual = residual;
    rp.maxCorrespondenceDistance = 1.0;
    rp.maxIterations = 50;
    rp.transformationEpsilon = 1e-5;
    locus::Registration reg(1);
    return reg.align(src, target, Eigen::Isometry3d::Identity(), rp);
}
}  // namespace

TEST(RealPairs, FastGicpPcdPairWithinItsOwnTolerance)
{
    // Same HDL-32E pair as PCD; fast_gicp accepts 0.05 m / 1.0 deg against relative.txt.
    LOCUS_REQUIRE_DATA("registration_pairs/fast_gicp/relative.txt");
    const PairCase c{"fast_gicp", "registration_pairs/fast_gicp/251371071.pcd",
                     "registration_pairs/fast_gicp/251370668.pcd", "pcd"};
    const Eigen::Isometry3d ref =
        readMatrix4(dataPath("registration_pairs/fast_gicp/relative.txt"));
    const auto r = alignPair(c, locus::ResidualType::NormalGicp);
    ASSERT_TRUE(r.valid);
    EXPECT_LT((r.T.translation() - ref.translation()).norm(), 0.05);
    EXPECT_LT(Eigen::AngleAxisd(r.T.linear().transpose() * ref.linear()).angle() * 180 / M_PI, 1.0);
}

TEST(RealPairs, Argoverse2SweepsMatchEgoGroundTruth)
{
    // Two 10 Hz sweeps in the ego frame; GT 6.6 cm forward, 0.36 deg yaw. float16 coordinates (~3
    // cm).
    LOCUS_REQUIRE_DATA("argoverse2_sweep_pair/decoded/gt_relative_T_ego0_ego1.txt");
    std::ifstream f(dataPath("argoverse2_sweep_pair/decoded/gt_relative_T_ego0_ego1.txt"));
    std::string header;
    std::getline(f, header);
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; i++) f >> M(i / 4, i % 4);
    const Eigen::Isometry3d gt(M);  // maps sweep 1 into ego frame at t0: T_0_1
    const PairCase c{"av2", "argoverse2_sweep_pair/decoded/315966265360032000.pcd",
                     "argoverse2_sweep_pair/decoded/315966265259836000.pcd", "pcd"};
    const auto r = alignPair(c, locus::ResidualType::NormalGicp);
    ASSERT_TRUE(r.valid);
    EXPECT_LT((r.T.translation() - gt.translation()).norm(), 0.03);
    EXPECT_LT(Eigen::AngleAxisd(r.T.linear().transpose() * gt.linear()).angle() * 180 / M_PI, 0.3);
}

TEST(RealPairs, KittiFrames0And1AgreeWithIcpConsistentReference)
{
    // SOURCE.md: the official GT (0.859 m) is disputed; ICP on these files gives 0.683 m and MOLA's
    // fragment 0.691 m. Accept 0.66..0.71 m forward, small lateral motion.
    LOCUS_REQUIRE_DATA("gtsam_points_kitti_newer/kitti_00_pair/000000.bin");
    const PairCase c{"kitti00", "gtsam_points_kitti_newer/kitti_00_pair/000001.bin",
                     "gtsam_points_kitti_newer/kitti_00_pair/000000.bin", "bin3"};
    const auto r = alignPair(c, locus::ResidualType::NormalGicp);
    ASSERT_TRUE(r.valid);
    EXPECT_GT(r.T.translation().x(), 0.66);
    EXPECT_LT(r.T.translation().x(), 0.71);
    EXPECT_LT(std::abs(r.T.translation().y()), 0.05);
}

TEST(RealSequence, OusterOs1FramesMatchTheSdkPoses)
{
    // 3 frames at 10 Hz; SDK poses 0.245 m and 0.498 m forward (ICP-checked to <= 1.5 cm). The
    // sensor moves 2.5 m/s, so each sweep is smeared by 25 cm (per-point time is lost in the
    // CObservationPointCloud rawlog path), and the first step has no motion prior: 4 cm tolerance.
    LOCUS_REQUIRE_DATA("ouster_os1_128_3frames/decoded_pcd");
    const auto est = locus::test::runSequence(dataPath("ouster_os1_128_3frames/decoded_pcd"), "pcd",
                                              locus::OdometryParams::defaults());
    ASSERT_EQ(est.size(), 3u);
    EXPECT_NEAR(est[1].T.translation().norm(), 0.245, 0.04);
    EXPECT_NEAR(est[2].T.translation().norm(), 0.498, 0.03);
}

TEST(RealScans, AdaptiveVoxelFilterHoldsPartialHesaiSweepsWithinTenPercent)
{
    // Hesai PandarXT32M frames of the NeBula static set are partial sweeps of 13k-37k points, so
    // the leaf that gives N_desired changes by a factor of ~2 from one frame to the next: the
    // in-scan refinement passes (default max_passes) must absorb that. The 5 frames are fed
    // cyclically (range filter, then the filter with its defaults) and every count from frame 10
    // on must be within +-10 % of N_desired, also at N_desired 10000 (2 frames have < 15k points).
    const std::string dir = "nebula_static_vlp16_hesai/hesai_pandarxt32m";
    LOCUS_REQUIRE_DATA(dir);
    std::vector<locus::PointCloud> frames;
    for (const auto& f : locus::listScanFiles(dataPath(dir), "pcd"))
    {
        frames.push_back(locus::readCloud(f, "pcd"));
        locus::RangeFilter().filter(frames.back());
    }
    ASSERT_EQ(frames.size(), 5u);
    std::size_t fewest = SIZE_MAX, most = 0;
    for (const auto& c : frames)
    {
        fewest = std::min(fewest, c.size());
        most = std::max(most, c.size());
    }
    EXPECT_GT(double(most) / double(fewest), 2.0) << "the frames are no longer partial sweeps";
    for (const int nd : {3000, 10000})
    {
        locus::AdaptiveVoxelFilterParams p;
        p.n_desired = nd;
        locus::AdaptiveVoxelFilter vf(p);
        locus::PointCloud out;
        for (int t = 0; t < 20; t++)
        {
            const std::size_t n = vf.filter(frames[std::size_t(t) % frames.size()], out);
            if (t < 10) continue;
            EXPECT_NEAR(double(n), double(nd), 0.1 * nd)
                << "N_desired " << nd << ", frame " << t << " (" << vf.lastPasses() << " passes)";
        }
    }
}
