// Ground-truth trajectory, IMU and odometry: exact kinematics plus the configured noise.
#include <gtest/gtest.h>
#include <locus/common/Trajectory.h>
#include <locus/simulation/ImuSimulator.h>
#include <locus/simulation/OdometrySimulator.h>
#include <locus/simulation/RobotMotion.h>
#include <locus/simulation/TubeWorld.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRobotPose.h>

#include <Eigen/Geometry>
#include <cmath>

using namespace locus::simulation;

namespace
{
constexpr double kDeg = M_PI / 180;

std::unique_ptr<TubeWorld> tunnel(double length, bool straight, std::uint64_t seed = 2)
{
    WorldParams p;
    p.length = length;
    p.straight = straight;
    p.seed = seed;
    return TubeWorld::tunnel(p);
}

Eigen::Vector3d rotationLog(const Eigen::Matrix3d& R)
{
    const Eigen::AngleAxisd aa(R);
    return aa.angle() * aa.axis();
}
}  // namespace

TEST(RobotMotion, DrivesTheRequestedLengthSmoothlyFromTheOrigin)
{
    const auto w = tunnel(60, false);
    const RobotMotion m(*w, MotionParams{});
    // 1 s still, 2 s ramp (1 m), 58 m at 1 m/s, 2 s ramp (1 m), 1 s still.
    EXPECT_NEAR(m.duration(), 64.0, 1e-9);
    EXPECT_NEAR(m.distance(m.duration()), 60.0, 1e-9);
    EXPECT_LT((m.pose(0).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
    EXPECT_LT((m.pose(0.99).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(m.state(m.duration()).s, w->robotEnd(), 1e-9);
    const double h = 1e-4;
    double maxAcc = 0;
    Eigen::Vector3d prev = m.pose(0).translation();
    for (double t = 0.01; t < m.duration(); t += 0.01)
    {
        const BodyState st = m.state(t);
        EXPECT_LE(st.speed, 1.0 + 1e-12);
        EXPECT_GE(st.speed, -1e-12);
        const Eigen::Vector3d v =
            (m.pose(t + h).translation() - m.pose(t - h).translation()) / (2 * h);
        EXPECT_LT((v - st.velocity).norm(), 1e-6) << t;
        const Eigen::Vector3d a = (m.state(t + h).velocity - m.state(t - h).velocity) / (2 * h);
        EXPECT_LT((a - st.acceleration).norm(), 1e-5) << t;
        const Eigen::Vector3d wb =
            rotationLog(m.pose(t - h).linear().transpose() * m.pose(t + h).linear()) / (2 * h);
        EXPECT_LT((wb - st.angularVelocity).norm(), 1e-7) << t;
        // The body x axis points along the motion; no jumps between 10 ms samples.
        if (st.speed > 0.01)
        {
            EXPECT_GT(st.pose.linear().col(0).dot(st.velocity.normalized()), 1 - 1e-12);
        }
        EXPECT_LE((st.pose.translation() - prev).norm(), 0.01 + 1e-9);
        prev = st.pose.translation();
        maxAcc = std::max(maxAcc, st.acceleration.norm());
    }
    // The smooth-step ramps peak at 2 dv / T = 1 m/s^2; the bends add little.
    EXPECT_GT(maxAcc, 0.999);
    EXPECT_LT(maxAcc, 1.01);
}

TEST(RobotMotion, ShortRunsPeakBelowTheCruiseSpeed)
{
    const auto w = tunnel(1, true);
    const RobotMotion m(*w, MotionParams{});
    EXPECT_NEAR(m.distance(m.duration()), 1.0, 1e-9);
    const double peak = m.state(0.5 * m.duration()).speed;
    EXPECT_NEAR(peak, std::sqrt(0.5), 1e-6);  // v * (2 s * v) = 1 m
    EXPECT_NEAR(m.duration(), 2 + 2 * 2 * std::sqrt(0.5), 1e-6);
}

TEST(RobotMotion, SpinsReachTheRequestedYawRateAndTurnAFullCircle)
{
    const auto w = tunnel(60, true);
    MotionParams mp;
    mp.spinYawRateDeg = 60;
    mp.spinEvery = 20;
    const RobotMotion m(*w, mp);
    ASSERT_EQ(m.spins().size(), 2u);
    EXPECT_NEAR(m.spins()[0] - w->robotStart(), 20, 1e-9);
    double maxRate = 0, fastTime = 0;
    for (double t = 0; t < m.duration(); t += 0.001)
    {
        const BodyState st = m.state(t);
        const double rate = std::abs(st.angularVelocity.z());
        maxRate = std::max(maxRate, rate);
        if (rate >= 59.9 * kDeg)
        {
            fastTime += 0.001;
            EXPECT_LT(st.speed, 1e-12);  // spins are on the spot
        }
    }
    EXPECT_NEAR(maxRate, 60 * kDeg, 1e-9);
    // 2 spins of 6.5 s each, 5.5 s of which at the peak rate (plus the tops of the ramps).
    EXPECT_GT(fastTime, 2 * 5.5);
    EXPECT_LT(fastTime, 2 * 5.7);
    // Each spin is a full turn: the pose after it has the orientation of the pose before it.
    // Two spins add 6.2 s (+0.2 s settle) and the slow-down/speed-up around each costs 2 s.
    EXPECT_NEAR(m.duration(), 64.0 + 2 * (6.0 + 0.5 + 0.2) + 2 * 2.0, 1e-9);
    const double tBefore = 1 + 2 + 18, tAfter = tBefore + 2 + 6.7 + 2;
    EXPECT_NEAR(m.state(tBefore).s - w->robotStart(), 19, 1e-9);
    EXPECT_LT((m.pose(tAfter).linear() - Eigen::Matrix3d::Identity()).norm(), 1e-9);
}

TEST(ImuSimulator, NoiseFreeSamplesAreTheExactKinematics)
{
    WorldParams p;
    p.length = 150;
    p.seed = 3;
    const auto cave = TubeWorld::cave(p);
    const RobotMotion m(*cave, MotionParams{});
    ImuParams ip;
    ip.gyroNoise = ip.gyroBias = ip.gyroBiasWalk = 0;
    ip.accelNoise = ip.accelBias = ip.accelBiasWalk = ip.orientationNoise = 0;
    ImuSimulator imu("imu", ip, 1);
    using namespace mrpt::obs;
    const auto still = imu.sample(m.state(0.5), mrpt::Clock::fromDouble(0.5));
    EXPECT_NEAR(still->get(IMU_X_ACC), 0.0, 1e-12);
    EXPECT_NEAR(still->get(IMU_Z_ACC), 9.80665, 1e-12);
    EXPECT_NEAR(still->get(IMU_ORI_QUAT_W), 1.0, 1e-12);
    double maxPitch = 0;
    for (double t = 1.0; t < m.duration(); t += 0.37)
    {
        const BodyState st = m.state(t);
        const auto o = imu.sample(st, mrpt::Clock::fromDouble(t));
        EXPECT_NEAR(o->get(IMU_WX), st.angularVelocity.x(), 1e-15);
        EXPECT_NEAR(o->get(IMU_WZ), st.angularVelocity.z(), 1e-15);
        const double h = 1e-4;
        const Eigen::Vector3d a = (m.pose(t + h).translation() - 2 * st.pose.translation() +
                                   m.pose(t - h).translation()) /
                                  (h * h);
        const Eigen::Vector3d f =
            st.pose.linear().transpose() * (a + Eigen::Vector3d(0, 0, 9.80665));
        EXPECT_NEAR(o->get(IMU_X_ACC), f.x(), 2e-3) << t;
        EXPECT_NEAR(o->get(IMU_Y_ACC), f.y(), 2e-3) << t;
        EXPECT_NEAR(o->get(IMU_Z_ACC), f.z(), 2e-3) << t;
        const Eigen::Quaterniond q(o->get(IMU_ORI_QUAT_W), o->get(IMU_ORI_QUAT_X),
                                   o->get(IMU_ORI_QUAT_Y), o->get(IMU_ORI_QUAT_Z));
        EXPECT_LT(q.angularDistance(Eigen::Quaterniond(st.pose.linear())), 1e-9);
        maxPitch = std::max(maxPitch, std::abs(o->get(IMU_PITCH)));
    }
    EXPECT_GT(maxPitch, 3 * kDeg);  // the cave climbs

    // With the default noise: a turn-on bias the gyro shows at rest.
    ImuSimulator noisy("imu", ImuParams{}, 7);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int k = 0; k < 100; k++)
    {
        const auto o = noisy.sample(m.state(k * 0.01), mrpt::Clock::fromDouble(k * 0.01));
        mean += Eigen::Vector3d(o->get(IMU_WX), o->get(IMU_WY), o->get(IMU_WZ)) / 100;
    }
    EXPECT_GT(noisy.gyroBias().norm(), 1e-5);
    EXPECT_LT((mean - noisy.gyroBias()).norm(), 5e-4);
}

TEST(OdometrySimulator, NoiseFreeOdometryIsTheTruthAndSlipScalesTheDistance)
{
    const auto w = tunnel(40, false);
    const RobotMotion m(*w, MotionParams{});
    OdometryParams exact;
    exact.slipBias = exact.slipSigma = exact.lateralNoise = exact.verticalNoise = 0;
    exact.yawNoiseDistance = exact.yawNoiseTurn = exact.tiltNoise = 0;
    OdometryParams slip = exact;
    slip.slipBias = 0.02;
    OdometrySimulator a("wheel_odom", "wheel_odom_2d", exact, 1), b("wheel_odom", "", slip, 1);
    std::vector<mrpt::obs::CObservation::Ptr> out, outB;
    double lastVar = 0;
    for (double t = 0; t <= m.duration(); t += 0.02)
    {
        out.clear();
        outB.clear();
        const BodyState st = m.state(t);
        a.sample(st, mrpt::Clock::fromDouble(t), out);
        b.sample(st, mrpt::Clock::fromDouble(t), outB);
        ASSERT_EQ(out.size(), 2u);
        ASSERT_EQ(outB.size(), 1u);
        const auto* rp = dynamic_cast<mrpt::obs::CObservationRobotPose*>(out[0].get());
        const auto* od = dynamic_cast<mrpt::obs::CObservationOdometry*>(out[1].get());
        ASSERT_TRUE(rp && od);
        EXPECT_LT((locus::toIsometry(rp->pose.mean).matrix() - st.pose.matrix()).norm(), 1e-9) << t;
        EXPECT_NEAR(od->odometry.x(), st.pose.translation().x(), 1e-9);
        EXPECT_NEAR(od->odometry.y(), st.pose.translation().y(), 1e-9);
        EXPECT_GE(rp->pose.cov(0, 0), lastVar);
        lastVar = rp->pose.cov(0, 0);
    }
    // 2 % slip: the odometry's path is 2 % longer than the true one, in the same shape.
    const Eigen::Vector3d truth = m.pose(m.duration()).translation();
    EXPECT_NEAR(b.pose().translation().norm(), 1.02 * truth.norm(), 1e-6 * truth.norm());
}
