// Bad sensor priors (issue 14): a jumping, frozen, burst-stamped or biased wheel-odometry stream
// and an IMU that stops, on real urban driving (udacity HDL-64E data_1, 22 scans at 10 Hz, ~7.6
// m/s). The odometry is made from the pure-lidar run itself (interpolated at 50 Hz: a perfect
// stream) and then corrupted. Each corruption must be rejected by the innovation test and counted
// (ScanStats::priorRejected), the lidar result kept (the run ends where the clean one ends) and
// no step of the trajectory may jump.
#include <gtest/gtest.h>
#include <locus/common/Trajectory.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/ScanReaders.h>
#include <locus/io/SequenceFiles.h>
#include <locus/odometry/LidarOdometry.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRobotPose.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include "locus_test_data.h"
#include "sequence_runner.h"

namespace
{
using locus::test::dataPath;
constexpr const char* kSeq = "udacity_kitti_raw_hdl64/data_1";

/// The pose of a trajectory at time t (linear in translation, slerp in rotation), clamped.
Eigen::Isometry3d poseAt(const locus::Trajectory& traj, double t)
{
    if (t <= traj.front().t) return traj.front().T;
    if (t >= traj.back().t) return traj.back().T;
    std::size_t k = 1;
    while (traj[k].t < t) k++;
    const auto &a = traj[k - 1], &b = traj[k];
    const double s = (t - a.t) / (b.t - a.t);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(a.T.linear())
                     .slerp(s, Eigen::Quaterniond(b.T.linear()))
                     .toRotationMatrix();
    T.translation() = (1 - s) * a.T.translation() + s * b.T.translation();
    return T;
}

/// One odometry sample: nullopt = none at this time (a dropped message).
using OdometryStream = std::function<std::optional<Eigen::Isometry3d>(double t)>;

struct PriorRun
{
    locus::Trajectory traj;
    std::vector<locus::ScanStats> stats;
    std::size_t rejected = 0;
};

/// The sequence with odometry samples every `period` s (the stream's value at each time; extra
/// (stamp, pose) samples from `extra` right after them), and a gyro from `imuUntil` (s) on none.
PriorRun runWith(
    const OdometryStream& odometry, double period = 0.02,
    const std::function<void(double, std::vector<std::pair<double, Eigen::Isometry3d>>&)>& extra =
        {},
    const locus::Trajectory* imuFrom = nullptr, double imuUntil = 1e9)
{
    locus::OdometryParams p = locus::OdometryParams::defaults();
    locus::LidarOdometry odom(p);
    const auto files = locus::listScanFiles(dataPath(kSeq), "pcd");
    PriorRun out;
    double tNext = 0;
    for (std::size_t i = 0; i < files.size(); i++)
    {
        const double stamp = 0.1 * double(i);
        // Sensor messages up to the scan stamp arrive first, as in a rawlog sorted by time.
        for (; tNext <= stamp + 1e-9; tNext += period)
        {
            std::vector<std::pair<double, Eigen::Isometry3d>> samples;
            if (const auto T = odometry(tNext)) samples.emplace_back(tNext, *T);
            if (extra) extra(tNext, samples);
            for (const auto& [t, T] : samples)
            {
                auto o = mrpt::obs::CObservationRobotPose::Create();
                o->timestamp = mrpt::Clock::fromDouble(100 + t);
                o->pose.mean = locus::toCPose3D(T);
                odom.process(o);
            }
            if (imuFrom && tNext < imuUntil)
            {
                // body angular rate from the reference rotation over the next period
                const Eigen::AngleAxisd d(poseAt(*imuFrom, tNext).linear().transpose() *
                                          poseAt(*imuFrom, tNext + period).linear());
                const Eigen::Vector3d w = d.axis() * d.angle() / period;
                auto imu = mrpt::obs::CObservationIMU::Create();
                imu->timestamp = mrpt::Clock::fromDouble(100 + tNext);
                imu->set(mrpt::obs::IMU_WX, w.x());
                imu->set(mrpt::obs::IMU_WY, w.y());
                imu->set(mrpt::obs::IMU_WZ, w.z());
                odom.process(imu);
            }
        }
        locus::PointCloud c;
        locus::readCloud(files[i], "pcd", c);
        auto obs = mrpt::obs::CObservationPointCloud::Create();
        obs->pointcloud = locus::toPointsMap(c);
        obs->sensorLabel = "lidar";
        obs->timestamp = mrpt::Clock::fromDouble(100 + stamp);
        EXPECT_TRUE(odom.process(obs)) << i;
        auto pose = odom.currentPose();
        pose.t -= 100;
        out.traj.push_back(pose);
        out.stats.push_back(odom.lastStats());
        out.rejected += out.stats.back().priorRejected;
    }
    return out;
}

/// The pure-lidar run: the reference every corrupted run must end near.
const locus::Trajectory& clean()
{
    static const locus::Trajectory t = []
    {
        const auto traj =
            locus::test::runSequence(dataPath(kSeq), "pcd", locus::OdometryParams::defaults());
        return traj;
    }();
    return t;
}

/// The largest change of the step between consecutive scans (m): a pose jump shows up here.
double maxStepChange(const locus::Trajectory& t)
{
    double m = 0;
    for (std::size_t i = 2; i < t.size(); i++)
    {
        const Eigen::Vector3d a = t[i - 1].T.translation() - t[i - 2].T.translation();
        const Eigen::Vector3d b = t[i].T.translation() - t[i - 1].T.translation();
        m = std::max(m, (b - a).norm());
    }
    return m;
}

double endGap(const PriorRun& r)
{
    return (r.traj.back().T.translation() - clean().back().T.translation()).norm();
}

void expectLidarKept(const PriorRun& r, const char* what)
{
    ASSERT_EQ(r.traj.size(), clean().size());
    std::printf(
        "%s: %zu priors rejected, end %.3f m from the pure-lidar run, max step change %.3f m\n",
        what, r.rejected, endGap(r), maxStepChange(r.traj));
    EXPECT_LT(endGap(r), 0.10) << what;
    EXPECT_LT(maxStepChange(r.traj), 0.25) << what;  // clean run: ~0.05 m (smooth driving)
}
}  // namespace

TEST(BadPriors, PerfectOdometryIsUsedAndNeverRejected)
{
    LOCUS_REQUIRE_DATA(kSeq);
    ASSERT_EQ(clean().size(), 22u);
    EXPECT_LT(maxStepChange(clean()), 0.25);
    const PriorRun r = runWith([](double t) { return poseAt(clean(), t); });
    EXPECT_EQ(r.rejected, 0u);
    for (std::size_t i = 1; i < r.stats.size(); i++) EXPECT_EQ(r.stats[i].prior, "odometry") << i;
    expectLidarKept(r, "perfect odometry");
}

TEST(BadPriors, JumpingOdometryIsRejectedWhereItJumps)
{
    LOCUS_REQUIRE_DATA(kSeq);
    // From t = 0.75 s on the odometry frame is offset by 9 m (a relocalisation, a counter wrap).
    const PriorRun r = runWith(
        [](double t)
        {
            Eigen::Isometry3d T = poseAt(clean(), t);
            if (t >= 0.75) T.translation().x() += 9.0;
            return std::optional<Eigen::Isometry3d>(T);
        });
    EXPECT_GE(r.rejected, 1u);
    EXPECT_TRUE(r.stats[8].priorRejected);  // the scan at 0.8 s: its prior spans the jump
    expectLidarKept(r, "jumping odometry");
}

TEST(BadPriors, FrozenOdometryIsRejectedOnEveryScanItIsFrozen)
{
    LOCUS_REQUIRE_DATA(kSeq);
    // The odometry keeps publishing its pose of t = 0.5 s from then on (a stuck encoder driver).
    const PriorRun r =
        runWith([](double t)
                { return std::optional<Eigen::Isometry3d>(poseAt(clean(), std::min(t, 0.5))); });
    for (std::size_t i = 6; i < r.stats.size(); i++) EXPECT_TRUE(r.stats[i].priorRejected) << i;
    expectLidarKept(r, "frozen odometry");
}

TEST(BadPriors, BurstStampsAreNotExtrapolated)
{
    LOCUS_REQUIRE_DATA(kSeq);
    // Odometry at 10 Hz, 33 ms before each scan, each message followed 0.19 ms later by a second
    // one 1 cm off (a driver that publishes twice): extrapolating over those two samples would
    // predict a 1.7 m jump. Duplicated stamps are sent too (ignored).
    const PriorRun r = runWith(
        [](double t)
        {
            const double phase = std::fmod(t + 1e-9, 0.1);
            if (std::abs(phase - 0.067) > 1e-6) return std::optional<Eigen::Isometry3d>();
            return std::optional<Eigen::Isometry3d>(poseAt(clean(), t));
        },
        0.001,
        [](double t, std::vector<std::pair<double, Eigen::Isometry3d>>& s)
        {
            if (s.empty()) return;
            s.push_back(s.front());  // duplicated stamp
            Eigen::Isometry3d T = poseAt(clean(), t);
            T.translation().y() += 0.01;
            s.emplace_back(t + 0.00019, T);
        });
    // The burst never makes a bad prior (extrapolating over it did, on 19 scans, each then
    // rejected by the innovation test).
    EXPECT_EQ(r.rejected, 0u);
    // (scan 1 has no odometry before its predecessor's stamp: no odometry prior)
    for (std::size_t i = 2; i < r.stats.size(); i++) EXPECT_EQ(r.stats[i].prior, "odometry") << i;
    expectLidarKept(r, "burst-stamped odometry");
}

TEST(BadPriors, BiasedOdometryIsRejectedAndTheLidarKept)
{
    LOCUS_REQUIRE_DATA(kSeq);
    // Wheel slip: the odometry reports 30 % more forward motion than was driven.
    const Eigen::Isometry3d T0 = clean().front().T;
    const PriorRun r = runWith(
        [&](double t)
        {
            Eigen::Isometry3d T = poseAt(clean(), t);
            T.translation() = T0.translation() + 1.3 * (T.translation() - T0.translation());
            return std::optional<Eigen::Isometry3d>(T);
        });
    EXPECT_GE(r.rejected, clean().size() / 2);
    expectLidarKept(r, "biased odometry");
}

TEST(BadPriors, DroppedImuFallsBackToConstantVelocityWithoutAJump)
{
    LOCUS_REQUIRE_DATA(kSeq);
    // No odometry; the IMU (gyro from the reference rotation, 200 Hz) stops at t = 1.0 s.
    const PriorRun r = runWith([](double) { return std::optional<Eigen::Isometry3d>(); }, 0.005, {},
                               &clean(), 1.0);
    EXPECT_EQ(r.stats[5].prior, "imu");
    for (std::size_t i = 15; i < r.stats.size(); i++)
        EXPECT_EQ(r.stats[i].prior, "constant_velocity") << i;  // stale after the freshness
    expectLidarKept(r, "dropped IMU");
}
