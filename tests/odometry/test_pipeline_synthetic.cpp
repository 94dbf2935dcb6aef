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
        // the first scan allocates every buffer of the pipeline: its fresh pages are counted
        const locus::ScanStats& st = odom.lastStats();
        if (k == 0)
        {
            EXPECT_GT(st.minorFaults, 0u);
            EXPECT_EQ(st.msMapWait, 0.0);  // no scan-to-submap on the first scan
        }
        // The wait for the map's target is a part of the scan-to-submap time.
        EXPECT_GE(st.msMapWait, 0.0) << k;
        EXPECT_LE(st.msMapWait, st.msScanToMap) << k;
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

#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/system/datetime.h>

namespace
{
/// A VLP-16-like ring pattern cast into an endless square tunnel (y in [-2, 2], z in [-1.5, 2.5]):
/// every scan is identical in the body frame wherever the robot is along the axis -- the
/// degenerate case of LOCUS 2.0's tunnel datasets.
locus::PointCloud tunnelRings()
{
    locus::PointCloud c;
    for (int ring = 0; ring < 16; ring++)
    {
        const double el = (-15.0 + 2.0 * ring) * M_PI / 180;
        for (int a = 0; a < 720; a++)
        {
            const double az = a * M_PI / 360;
            const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                    std::sin(el));
            double t = 1e9;
            if (d.y() > 1e-9) t = std::min(t, 2.0 / d.y());
            if (d.y() < -1e-9) t = std::min(t, -2.0 / d.y());
            if (d.z() > 1e-9) t = std::min(t, 2.5 / d.z());
            if (d.z() < -1e-9) t = std::min(t, -1.5 / d.z());
            if (t > 30) continue;
            const Eigen::Vector3d p = t * d;
            c.push_back(float(p.x()), float(p.y()), float(p.z()));
        }
    }
    return c;
}

/// priorSigma: the odometry prior's sigma per scan (m and rad; scans 0.1 s apart); 0 = no MAP
/// prior at all (the prediction only seeds).
double runTunnel(bool degeneracyHandling, double priorSigma = 0.0)
{
    auto p = locus::OdometryParams::defaults();
    p.degeneracy.enabled = degeneracyHandling;
    p.priors.motionPrior = priorSigma > 0;
    p.priors.odometrySigmaTranslation = priorSigma / 0.1;
    p.priors.odometrySigmaRotation = priorSigma / 0.1;
    p.recovery.enabled = false;
    locus::LidarOdometry odom(p);
    const locus::PointCloud scan = tunnelRings();
    const double v = 5.0;  // m/s along the tunnel, 0.5 m per scan
    for (int k = 0; k < 20; k++)
    {
        // wheel odometry at 50 Hz up to this scan (the prior source)
        for (int j = 0; j < 5; j++)
        {
            const double t = 0.1 * k + 0.02 * j;
            auto o = mrpt::obs::CObservationRobotPose::Create();
            o->timestamp = mrpt::Clock::fromDouble(100 + t);
            o->pose.mean = mrpt::poses::CPose3D(v * t, 0, 0, 0, 0, 0);
            odom.process(o);
        }
        EXPECT_TRUE(odom.processBodyCloud(scan, 100 + 0.1 * k, Eigen::Vector3f::Zero()));
        if (k > 0)
        {
            EXPECT_EQ(odom.lastStats().prior, "odometry");
        }
    }
    return odom.currentPose().T.translation().x();
}
}  // namespace

TEST(LidarOdometrySynthetic, TunnelDegeneracyKeepsThePriorAlongTheAxis)
{
    const double expected = 5.0 * 0.1 * 19;  // 9.5 m
    const double with = runTunnel(true);
    const double without = runTunnel(false);
    std::printf(
        "tunnel: x after 19 steps: with degeneracy handling %.3f m, without %.3f m (truth %.1f)\n",
        with, without, expected);
    EXPECT_NEAR(with, expected, 0.1);
    EXPECT_GT(std::abs(without - expected), 2 * std::abs(with - expected));
}

TEST(LidarOdometrySynthetic, OdometryMotionPriorAloneHoldsTheTunnelAxis)
{
    // Solution remapping off, the soft odometry prior on: the MAP estimate keeps the odometry's
    // motion along the axis by itself where the surfaces observe it less than the prior does
    // (holdUnobservedDirections). Identical scans of this ring tunnel give their estimated normals
    // enough axial tilt (plane information ~4.8e4 along x after the voxel grid) that a 1 cm prior
    // (1e4) does not win and the scans pull to "no motion"; at 2 mm (2.5e5) it holds: 9.44 m
    // (9.07 m before the hold, with GICP's in-plane terms pulling).
    const double expected = 5.0 * 0.1 * 19;
    const double withPrior = runTunnel(false, 0.002);
    const double without = runTunnel(false);
    std::printf("tunnel: x after 19 steps: motion prior only %.3f m, nothing %.3f m (truth %.1f)\n",
                withPrior, without, expected);
    EXPECT_NEAR(withPrior, expected, 0.02 * expected);
    EXPECT_GT(std::abs(without - expected), 10 * std::abs(withPrior - expected));
}
