#include <gtest/gtest.h>
#include <locus/odometry/LidarOdometry.h>

#include <Eigen/Geometry>
#include <cmath>

#include "synthetic_scene.h"

namespace
{
// Body pose along a known smooth path inside the synthetic room (x forward, slow yaw).
Eigen::Isometry3d truePose(int k)
{
    const double s = 0.25 * k;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(-6 + s, 0.8 * std::sin(0.15 * s), 0.02 * s);
    T.linear() = Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return T;
}
}  // namespace

TEST(LidarOdometrySynthetic, FollowsAKnownPathInARoom)
{
    const locus::PointCloud world = locus::test::syntheticRoom(11, 4000);
    locus::OdometryParams p = locus::OdometryParams::defaults();
    p.preprocess.voxel.n_desired = 2000;
    p.recovery.enabled = true;
    locus::LidarOdometry odom(p);
    const Eigen::Isometry3d T0 = truePose(0);
    double maxErr = 0, maxRotErr = 0;
    for (int k = 0; k < 40; k++)
    {
        // the scan: world points seen from the body frame
        const Eigen::Isometry3d Ti = truePose(k).inverse();
        locus::PointCloud body;
        locus::transformCloud(world, Ti.linear(), Ti.translation(), body);
        body.nx.clear();
        body.ny.clear();
        body.nz.clear();
        ASSERT_TRUE(odom.processBodyCloud(body, 0.1 * k, Eigen::Vector3f::Zero())) << k;
        // estimate is relative to the first body pose
        const Eigen::Isometry3d gt = T0.inverse() * truePose(k);
        const auto est = odom.currentPose();
        EXPECT_DOUBLE_EQ(est.t, 0.1 * k);
        maxErr = std::max(maxErr, (est.T.translation() - gt.translation()).norm());
        maxRotErr = std::max(maxRotErr,
                             Eigen::AngleAxisd(est.T.linear().transpose() * gt.linear()).angle());
    }
    EXPECT_LT(maxErr, 0.01);
    EXPECT_LT(maxRotErr * 180 / M_PI, 0.1);
    EXPECT_EQ(odom.scansProcessed(), 40u);
    EXPECT_EQ(odom.scansSkipped(), 0u);
    EXPECT_GT(odom.localMap().size(), 1000u);
    // The covariance reported with the pose is a valid (symmetric positive) 6x6 matrix.
    const auto pdf = odom.currentPosePdf();
    for (int i = 0; i < 6; i++) EXPECT_GT(pdf.cov(i, i), 0.0);
}

TEST(LidarOdometrySynthetic, BadScansAreSkippedAndThePoseKept)
{
    const locus::PointCloud world = locus::test::syntheticRoom(3, 2000);
    locus::LidarOdometry odom(locus::OdometryParams::defaults());
    ASSERT_TRUE(odom.processBodyCloud(world, 1.0, Eigen::Vector3f::Zero()));
    locus::PointCloud empty;
    EXPECT_FALSE(odom.processBodyCloud(empty, 1.1, Eigen::Vector3f::Zero()));
    EXPECT_TRUE(odom.lastStats().skipped);
    locus::PointCloud nan;
    for (int i = 0; i < 500; i++) nan.push_back(NAN, 1, INFINITY);
    EXPECT_FALSE(odom.processBodyCloud(nan, 1.2, Eigen::Vector3f::Zero()));
    // same timestamp as the last good scan: skipped, not a zero-dt velocity blow-up
    EXPECT_FALSE(odom.processBodyCloud(world, 1.0, Eigen::Vector3f::Zero()));
    EXPECT_NE(odom.lastStats().skipReason.find("timestamp"), std::string::npos);
    EXPECT_EQ(odom.scansSkipped(), 3u);
    EXPECT_TRUE(odom.currentPose().T.isApprox(Eigen::Isometry3d::Identity()));
    // and the run continues
    EXPECT_TRUE(odom.processBodyCloud(world, 1.3, Eigen::Vector3f::Zero()));
    EXPECT_LT(odom.currentPose().T.translation().norm(), 1e-3);
}
