// Unit tests of the pipeline stages of LidarOdometry: MotionPrior, KeyframeMap, ScanMatcher.
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <locus/odometry/KeyframeMap.h>
#include <locus/odometry/MotionPrior.h>
#include <locus/odometry/ScanMatcher.h>
#include <locus/odometry/SensorPriors.h>
#include <locus/preprocess/NormalEstimator.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRobotPose.h>

#include <Eigen/Geometry>
#include <cmath>

#include "synthetic_scene.h"

namespace
{
Eigen::Isometry3d pose(double x, double y, double yaw)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(x, y, 0);
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return T;
}

mrpt::obs::CObservationRobotPose odometryAt(const Eigen::Isometry3d& T)
{
    mrpt::obs::CObservationRobotPose o;
    o.pose.mean = locus::toCPose3D(T);
    return o;
}

mrpt::obs::CObservationIMU gyroZ(double wz)
{
    mrpt::obs::CObservationIMU imu;
    imu.set(mrpt::obs::IMU_WX, 0.0);
    imu.set(mrpt::obs::IMU_WY, 0.0);
    imu.set(mrpt::obs::IMU_WZ, wz);
    return imu;
}
}  // namespace

TEST(MotionPrior, OdometryBeatsImuBeatsConstantVelocity)
{
    locus::MotionPrior prior(locus::SensorPriorParams{}, "constant_velocity");
    // Nothing known yet: no prediction.
    EXPECT_EQ(prior.predict(0.0, 0.1).source, locus::PriorSource::None);
    EXPECT_FALSE(prior.sweepMotion(0.0, 0.1).has_value());

    // Constant velocity: 1 m/s forward recorded, predicted over a 0.2 s step as 0.2 m.
    prior.recordMotion(pose(0.1, 0, 0), 0.1);
    auto p = prior.predict(0.0, 0.2);
    EXPECT_EQ(p.source, locus::PriorSource::ConstantVelocity);
    EXPECT_NEAR(p.delta.translation().x(), 0.2, 1e-12);

    // IMU (gyro only, 0.5 rad/s about z, 100 Hz): rotation from the IMU, translation from the
    // model.
    for (int k = 0; k <= 30; k++) EXPECT_TRUE(prior.add(gyroZ(0.5), 0.01 * k));
    p = prior.predict(0.0, 0.2);
    EXPECT_EQ(p.source, locus::PriorSource::Imu);
    EXPECT_NEAR(Eigen::AngleAxisd(p.delta.linear()).angle(), 0.1, 1e-6);
    EXPECT_NEAR(p.delta.translation().x(), 0.2, 1e-12);

    // Odometry wins whenever it covers both stamps.
    for (int k = 0; k <= 30; k++)
        EXPECT_TRUE(prior.add(odometryAt(pose(0.3 * 0.01 * k, 0, 0)), 0.01 * k));
    p = prior.predict(0.0, 0.2);
    EXPECT_EQ(p.source, locus::PriorSource::Odometry);
    EXPECT_NEAR(p.delta.translation().x(), 0.06, 1e-9);

    // The de-skew twist is the predicted motion per second with the IMU's rate.
    const auto sweep = prior.sweepMotion(0.1, 0.2);
    ASSERT_TRUE(sweep.has_value());
    EXPECT_NEAR(sweep->v.x(), 0.3, 1e-6);
    EXPECT_NEAR(sweep->w.z(), 0.5, 1e-12);

    // A point cloud is not a prior observation.
    mrpt::obs::CObservationPointCloud cloud;
    EXPECT_FALSE(prior.add(cloud, 0.2));
}

TEST(MotionPrior, TrackingVelocityMovesByTheBenedictBordnerGainOfTheLidarShare)
{
    locus::SensorPriorParams sp;
    sp.trackingVelocity = true;
    locus::MotionPrior prior(sp, "constant_velocity");
    // 1 m/s along x at 10 Hz: the constant-velocity prediction is 0.1 m with the floor sigmas.
    prior.recordMotion(pose(0.1, 0, 0), 0.1);
    const locus::MotionPrediction p = prior.predict(0.1, 0.2);
    ASSERT_EQ(p.source, locus::PriorSource::ConstantVelocity);
    ASSERT_TRUE(p.hasSigma());
    const double st = p.sigmaTranslation, sr = p.sigmaRotation;
    const Eigen::Isometry3d prev = pose(0.1, 0, 0);
    // The registration moved 3 mm forward and 2 mm sideways from the prediction.
    const Eigen::Isometry3d registered = pose(0.2 + 0.003, 0.002, 0);
    Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
    cov.diagonal() << st * st, st * st, st * st, sr * sr, sr * sr, sr * sr;
    // The posterior is the prior everywhere (alpha = 0): the velocity keeps the prediction.
    EXPECT_TRUE(prior.velocityStep(p, prev, registered, cov).isApprox(p.delta, 1e-12));
    // The lidar alone decided x (alpha = 1: the step as registered); along y alpha = 1/2 (the
    // lidar as informative as the prior, g = 1: the hold leaves it): beta / alpha = (1/2) / (3/2) =
    // 1/3.
    cov(0, 0) = 0;
    cov(1, 1) = 0.5 * st * st;
    const Eigen::Isometry3d v = prior.velocityStep(p, prev, registered, cov);
    EXPECT_NEAR(v.translation().x(), 0.103, 1e-12);
    EXPECT_NEAR(v.translation().y(), 0.002 / 3.0, 1e-12);
    EXPECT_NEAR(v.translation().z(), 0.0, 1e-12);
    // alpha = 1/5 along y (g = 1/4: the hold applied a quarter of the MAP offset): the
    // velocity takes beta z_l = alpha^2 / (2 - alpha) * (offset / (alpha g)) = offset / 2.25.
    cov(1, 1) = 0.8 * st * st;
    EXPECT_NEAR(prior.velocityStep(p, prev, registered, cov).translation().y(), 0.002 / 2.25,
                1e-12);
    // The model then predicts the remembered step.
    prior.recordMotion(prev.inverse() * registered, 0.1, v);
    EXPECT_TRUE(prior.predict(0.2, 0.3).delta.isApprox(v, 1e-9));
    // Off (the default) or an odometry prediction: the registered step itself.
    locus::MotionPrior off(locus::SensorPriorParams{}, "constant_velocity");
    EXPECT_TRUE(
        off.velocityStep(p, prev, registered, cov).isApprox(prev.inverse() * registered, 1e-12));
    locus::MotionPrediction odo = p;
    odo.source = locus::PriorSource::Odometry;
    EXPECT_TRUE(prior.velocityStep(odo, prev, registered, cov)
                    .isApprox(prev.inverse() * registered, 1e-12));
}

TEST(MotionPrior, OdometryScaleFollowsTheRegisteredTravelAndHoldsWhereItEchoesThePrior)
{
    locus::SensorPriorParams sp;
    sp.odometryScaleWindow = 10.0;
    locus::MotionPrior prior(sp, "constant_velocity");
    // Wheels that report 2 % too much: 0.102 m per 0.1 s step while the robot moves 0.1 m.
    double t = 0;
    int sample = 0;
    prior.add(odometryAt(pose(0, 0, 0)), 0.0);
    const auto nextOdometry = [&]
    {
        sample++;
        prior.add(odometryAt(pose(0.102 * sample, 0, 0)), 0.1 * sample);
    };
    for (int k = 0; k < 200; k++, t += 0.1)
    {
        nextOdometry();
        const locus::MotionPrediction p = prior.predict(t, t + 0.1);
        ASSERT_EQ(p.source, locus::PriorSource::Odometry);
        EXPECT_NEAR(p.rawOdometryTranslation.x(), 0.102, 1e-9);
        // the prediction is the odometry times the current estimate
        EXPECT_NEAR(p.delta.translation().x(), 0.102 * prior.odometryScale(), 1e-9);
        prior.recordOdometryStep(p, pose(0.1, 0, 0), 1.0);  // the lidar alone saw 0.1 m
        if (k == 48)
        {
            // 49 steps, 4.998 m of the 10 m window: the other 5.002 m count with k = 1
            EXPECT_NEAR(prior.odometryScale(), (49 * 0.1 + (10.0 - 49 * 0.102)) / 10.0, 1e-9);
        }
    }
    // 20.4 m of odometry: the window holds 0.1 m per 0.102 m.
    EXPECT_NEAR(prior.odometryScale(), 0.1 / 0.102, 1e-9);
    // A half-lidar step (share 0.5) counts half: 0.104 m seen along 0.102 m moves k less.
    {
        locus::MotionPrior a(sp, "constant_velocity"), b(sp, "constant_velocity");
        a.add(odometryAt(pose(0, 0, 0)), 0.0);
        b.add(odometryAt(pose(0, 0, 0)), 0.0);
        a.add(odometryAt(pose(0.102, 0, 0)), 0.1);
        b.add(odometryAt(pose(0.102, 0, 0)), 0.1);
        a.recordOdometryStep(a.predict(0, 0.1), pose(0.104, 0, 0), 1.0);
        b.recordOdometryStep(b.predict(0, 0.1), pose(0.104, 0, 0), 0.5);
        EXPECT_NEAR(a.odometryScale() - 1, 0.002 / 10.0, 1e-12);
        EXPECT_NEAR(b.odometryScale() - 1, 0.001 / 10.0, 1e-12);
    }
    // A featureless stretch: the registered step is the scaled prediction itself: k holds.
    const double k0 = prior.odometryScale();
    for (int k = 0; k < 150; k++, t += 0.1)
    {
        nextOdometry();
        const locus::MotionPrediction p = prior.predict(t, t + 0.1);
        ASSERT_EQ(p.source, locus::PriorSource::Odometry);
        prior.recordOdometryStep(p, p.delta, 0.0);  // the prediction alone
    }
    EXPECT_EQ(prior.odometryScale(), k0);
    // Off (the default): the prediction is the odometry as reported.
    locus::MotionPrior off(locus::SensorPriorParams{}, "constant_velocity");
    for (int k = 0; k <= 10; k++) off.add(odometryAt(pose(0.102 * k, 0, 0)), 0.1 * k);
    for (int k = 0; k < 5; k++) off.recordOdometryStep(off.predict(0, 0.1), pose(0.1, 0, 0), 1.0);
    EXPECT_EQ(off.odometryScale(), 1.0);
    EXPECT_NEAR(off.predict(0, 0.1).delta.translation().x(), 0.102, 1e-9);
}

TEST(MotionPrior, NoneModelGivesIdentityWithoutSensors)
{
    locus::MotionPrior prior(locus::SensorPriorParams{}, "none");
    prior.recordMotion(pose(1, 0, 0), 0.1);
    const auto p = prior.predict(0.0, 0.1);
    EXPECT_EQ(p.source, locus::PriorSource::None);
    EXPECT_TRUE(p.delta.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(MotionPrior, GravityPriorOnlyOnceAnchoredAndWithAnOrientation)
{
    locus::SensorPriorParams sp;
    sp.gravitySigma = 0.002;
    locus::MotionPrior prior(sp, "constant_velocity");
    // An IMU with an orientation: rolled by 0.1 rad.
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()));
    for (int k = 0; k <= 10; k++)
    {
        mrpt::obs::CObservationIMU imu = gyroZ(0);
        imu.set(mrpt::obs::IMU_ORI_QUAT_W, q.w());
        imu.set(mrpt::obs::IMU_ORI_QUAT_X, q.x());
        imu.set(mrpt::obs::IMU_ORI_QUAT_Y, q.y());
        imu.set(mrpt::obs::IMU_ORI_QUAT_Z, q.z());
        prior.add(imu, 0.01 * k);
    }
    EXPECT_FALSE(prior.gravityPrior(0.05).has_value());  // not anchored yet
    prior.anchorGravity(0.05, Eigen::Isometry3d::Identity());
    const auto g = prior.gravityPrior(0.05);
    ASSERT_TRUE(g.has_value());
    EXPECT_DOUBLE_EQ(g->sigma, 0.002);
    // up in the body = R_world_body^T z; anchored with the identity pose, world up = that vector.
    const Eigen::Vector3d upBody = q.toRotationMatrix().transpose() * Eigen::Vector3d::UnitZ();
    EXPECT_TRUE(g->upSource.isApprox(upBody, 1e-12));
    EXPECT_TRUE(g->upTarget.isApprox(upBody, 1e-12));
    // Anchoring again changes nothing.
    prior.anchorGravity(0.05, pose(0, 0, 1.0));
    EXPECT_TRUE(prior.gravityPrior(0.05)->upTarget.isApprox(upBody, 1e-12));

    locus::MotionPrior off(locus::SensorPriorParams{}, "constant_velocity");
    off.anchorGravity(0.0, Eigen::Isometry3d::Identity());
    EXPECT_FALSE(off.gravityPrior(0.0).has_value());
}

TEST(MotionPrior, SigmasFollowTheSourceAndTheModelsOwnDeviations)
{
    locus::SensorPriorParams sp;  // odometry 0.1 m/s, 0.05 rad/s; IMU 0.02 rad/s; a = w = 0.5
    locus::MotionPrior prior(sp, "constant_velocity");
    EXPECT_FALSE(prior.predict(0.0, 0.1).hasSigma());  // nothing known: the prediction seeds only

    // Constant velocity after one step: sigma = dt^2 * floor (no deviation recorded yet).
    prior.recordMotion(pose(0.1, 0, 0), 0.1);
    auto p = prior.predict(0.1, 0.3);
    EXPECT_EQ(p.source, locus::PriorSource::ConstantVelocity);
    EXPECT_NEAR(p.sigmaTranslation, 0.04 * 0.5, 1e-12);
    EXPECT_NEAR(p.sigmaRotation, 0.04 * 0.5, 1e-12);
    // A step 3 cm longer than predicted is a deviation of 0.03 / 0.1^2 = 3 m/s^2 (its rotation
    // matched): sigma = dt^2 sqrt(0.5^2 + 3^2).
    prior.recordMotion(pose(0.13, 0, 0), 0.1);
    p = prior.predict(0.3, 0.4);
    EXPECT_NEAR(p.sigmaTranslation, 0.01 * std::sqrt(0.25 + 9.0), 1e-9);
    EXPECT_NEAR(p.sigmaRotation, 0.01 * 0.5, 1e-12);
    // ... averaged over the window with later exact steps: the mean of 9 and 0 (squares).
    prior.recordMotion(pose(0.13, 0, 0), 0.1);
    p = prior.predict(0.4, 0.5);
    EXPECT_NEAR(p.sigmaTranslation, 0.01 * std::sqrt(0.25 + 4.5), 1e-9);

    // Odometry: sigma per second of prediction.
    for (int k = 0; k <= 60; k++) prior.add(odometryAt(pose(0.01 * k, 0, 0)), 0.01 * k);
    p = prior.predict(0.2, 0.4);
    EXPECT_EQ(p.source, locus::PriorSource::Odometry);
    EXPECT_NEAR(p.sigmaTranslation, 0.1 * 0.2, 1e-12);
    EXPECT_NEAR(p.sigmaRotation, sp.odometrySigmaRotation * 0.2, 1e-12);
    EXPECT_NEAR(p.sigmaRotation, 0.2 * 0.2, 1e-12);  // the default, 0.2 rad per s

    // Off: no sigma from any source.
    sp.motionPrior = false;
    locus::MotionPrior off(sp, "constant_velocity");
    off.recordMotion(pose(0.1, 0, 0), 0.1);
    EXPECT_FALSE(off.predict(0.1, 0.2).hasSigma());
}

TEST(SensorPriors, ExtrapolationNeedsABaselineAsLongAsTheHorizon)
{
    // 1 m/s along x at 10 Hz, then a second message 0.19 ms after the last one, 1 cm off in y.
    locus::SensorPriors s;
    for (int k = 0; k <= 5; k++) s.addOdometry(0.1 * k, pose(0.1 * k, 0, 0));
    s.addOdometry(0.5, pose(7, 7, 0));  // duplicated stamp: ignored
    s.addOdometry(0.50019, pose(0.50019, 0.01, 0));
    // 33 ms past the newest sample: extrapolated from the sample 0.1 s before, not over the
    // 0.19 ms pair (which would put y at 0.01 * (0.033 + 0.00019) / 0.00019 = 1.75 m).
    Eigen::Isometry3d d;
    ASSERT_TRUE(s.odometryDelta(0.4, 0.53319, d));
    // from (0.4, 0) over [0.4, 0.50019] to 0.53319: x = 0.4 + 0.10019 * (0.13319 / 0.10019)
    EXPECT_NEAR(d.translation().x(), 0.13319, 1e-9);
    EXPECT_NEAR(d.translation().y(), 0.01 * 0.13319 / 0.10019, 1e-9);
    // Beyond max_extrapolation (0.05 s): no answer.
    EXPECT_FALSE(s.odometryDelta(0.4, 0.56, d));
}

TEST(SensorPriors, AScanReferenceHalfASweepAheadMayExtrapolateThatHalfSweep)
{
    // A single 10 Hz lidar stamped at its sweep start (0.5 s), de-skewed to the sweep's middle
    // (0.55 s): in a stream ordered by stamps the 50 Hz odometry up to 0.48 s is all there is
    // when the scan comes. 70 ms past the newest sample is beyond max_extrapolation (0.05 s)...
    locus::SensorPriors s;
    for (int k = 0; k <= 24; k++) s.addOdometry(0.02 * k, pose(0.02 * k, 0, 0));  // 1 m/s
    Eigen::Isometry3d d;
    EXPECT_FALSE(s.odometryDelta(0.45, 0.55, d));
    // ... but within it plus the scan's own lead (its reference 50 ms after its stamp): the
    // constant-velocity extrapolation, from a baseline at least as long as the horizon.
    ASSERT_TRUE(s.odometryDelta(0.45, 0.55, d, 0.05));
    EXPECT_NEAR(d.translation().x(), 0.10, 1e-9);
    EXPECT_NEAR(d.translation().y(), 0.0, 1e-12);
    // The lead stretches the limit by itself only: 0.05 + 0.05 s past the newest sample.
    EXPECT_TRUE(s.odometryDelta(0.45, 0.575, d, 0.05));
    EXPECT_FALSE(s.odometryDelta(0.45, 0.59, d, 0.05));
    // Through MotionPrior: the odometry source instead of the constant-velocity fallback.
    locus::MotionPrior prior(locus::SensorPriorParams{}, "constant_velocity");
    for (int k = 0; k <= 24; k++)
    {
        auto o = mrpt::obs::CObservationRobotPose::Create();
        o->pose.mean = mrpt::poses::CPose3D(0.02 * k, 0, 0, 0, 0, 0);
        prior.add(*o, 0.02 * k);
    }
    EXPECT_EQ(prior.predict(0.45, 0.55).source, locus::PriorSource::None);
    const locus::MotionPrediction p = prior.predict(0.45, 0.55, 0.05);
    EXPECT_EQ(p.source, locus::PriorSource::Odometry);
    EXPECT_NEAR(p.delta.translation().x(), 0.10, 1e-9);
}

TEST(KeyframeMap, InsertsOnlyKeyframesThatAreAllowed)
{
    locus::LocalMapParams mp;
    mp.voxelLeaf = 0;          // keep every point: sizes are exact
    locus::KeyframeParams kp;  // 1 m / 0.3 rad
    locus::KeyframeMap map(mp, kp);
    locus::PointCloud scan = locus::test::syntheticRoom(3, 50);
    map.start(scan, Eigen::Isometry3d::Identity());
    map.map().sync();
    const std::size_t one = map.size();
    EXPECT_EQ(one, scan.size());
    EXPECT_FALSE(map.update(scan, pose(0.5, 0, 0.1), true));  // moved too little
    EXPECT_FALSE(map.update(scan, pose(1.2, 0, 0), false));   // far enough but not allowed
    EXPECT_TRUE(map.update(scan, pose(1.2, 0, 0), true));
    EXPECT_FALSE(map.update(scan, pose(1.3, 0, 0.2), true));  // measured from the new keyframe
    EXPECT_TRUE(map.update(scan, pose(1.3, 0, 0.35), true));  // turned enough
    map.map().sync();
    EXPECT_EQ(map.size(), 3 * one);
}

TEST(KeyframeMap, AKeyframeForATurnIsServedAtOnceOneForTheDistanceLate)
{
    locus::LocalMapParams mp;
    mp.voxelLeaf = 0;  // keep every point: sizes are exact
    mp.deterministicLag = 1;
    locus::KeyframeParams kp;  // 1 m / 0.3 rad
    locus::KeyframeMap map(mp, kp);
    const locus::PointCloud scan = locus::test::syntheticRoom(3, 50);
    map.start(scan, Eigen::Isometry3d::Identity());
    const std::size_t one = scan.size();
    EXPECT_EQ(map.target()->size(), one);
    EXPECT_TRUE(map.update(scan, pose(1.2, 0, 0), true));  // for the distance
    EXPECT_EQ(map.target()->size(), one);                  // one scan late
    EXPECT_EQ(map.target()->size(), 2 * one);
    EXPECT_TRUE(map.update(scan, pose(1.3, 0, 0.35), true));  // for a turn: at once
    EXPECT_EQ(map.target()->size(), 3 * one);
}

TEST(ScanMatcher, ScanToScanRecoversAKnownStepAndRejectsImplausibleOnes)
{
    const locus::PointCloud room = locus::test::syntheticRoom(7, 800);
    const Eigen::Isometry3d step = pose(0.3, -0.1, 0.05);  // T_prev_cur
    locus::PointCloud cur;
    const Eigen::Isometry3d Ti = step.inverse();
    locus::transformCloud(room, Ti.linear(), Ti.translation(), cur);

    locus::OdometryParams p = locus::OdometryParams::defaults();
    locus::ScanMatcher matcher(p);
    locus::PointCloud prev = room;
    locus::RegistrationSource prevSource(prev);
    matcher.keepAsPrevious(prev, prevSource);
    EXPECT_EQ(matcher.previousScan().size(), room.size());

    locus::MotionPrediction predicted;
    predicted.source = locus::PriorSource::ConstantVelocity;
    predicted.dt = 0.1;
    locus::ScanStats st;
    const Eigen::Isometry3d d = matcher.scanToScan(cur, 0.1, predicted, st);
    EXPECT_FALSE(st.s2sRejected);
    EXPECT_GT(st.s2sIterations, 0);
    EXPECT_LT((d.translation() - step.translation()).norm(), 2e-3);

    // The previous scan's own tree (the normals' one, Scan::tree) handed over instead of a build:
    // bit-identical steps; a tree over other points is refused.
    {
        locus::ScanMatcher reuse(p);
        locus::PointCloud prev2 = room;
        locus::KdTree tree(&prev2);
        locus::RegistrationSource src(prev2);
        reuse.keepAsPrevious(prev2, src, std::move(tree));
        locus::ScanStats st3;
        const Eigen::Isometry3d d3 = reuse.scanToScan(cur, 0.1, predicted, st3);
        EXPECT_TRUE(d3.matrix() == d.matrix());
        EXPECT_EQ(st3.s2sIterations, st.s2sIterations);
        locus::PointCloud few = locus::test::syntheticRoom(7, 10);
        locus::KdTree wrong(&few);
        locus::PointCloud prev3 = room;
        locus::RegistrationSource src3(prev3);
        EXPECT_THROW(reuse.keepAsPrevious(prev3, src3, std::move(wrong)), locus::Error);
    }

    // Over the step threshold: rejected, the prediction is kept.
    p.scanToScan.maxSpeed = 1.0;  // 0.1 m over the 0.1 s step
    locus::ScanMatcher strict(p);
    prev = room;
    locus::RegistrationSource again(prev);
    strict.keepAsPrevious(prev, again);
    locus::ScanStats st2;
    const Eigen::Isometry3d kept = strict.scanToScan(cur, 0.1, predicted, st2);
    EXPECT_TRUE(st2.s2sRejected);
    EXPECT_TRUE(kept.isApprox(predicted.delta));
}
