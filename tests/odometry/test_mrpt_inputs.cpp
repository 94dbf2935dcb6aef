// MRPT inputs of locus-odometry: odometry stored as sensory-frame actions, the input selection
// options (--sensor-label, --skip-first-n, --only-first-n), and 2D lasers (planar mode).
#include <gtest/gtest.h>
#include <locus/common/Trajectory.h>
#include <locus/io/RawlogReader.h>
#include <locus/io/RawlogWriter.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement3D.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/serialization/CArchive.h>
#include <mrpt/system/datetime.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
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

Run odometry(const std::string& rawlog, const std::string& args)
{
    return runCmd(locus::test::binPath("locus-odometry") + " --rawlog " + rawlog + " --params " +
                  locus::test::sourcePath("params/default.yaml") + " --quiet " + args);
}

mrpt::poses::CPose3D toCPose3D(const Eigen::Isometry3d& T)
{
    mrpt::math::CMatrixDouble44 m;
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) m(r, c) = T.matrix()(r, c);
    return mrpt::poses::CPose3D(m);
}

/// The prior column of a stats CSV, row by row.
std::vector<std::string> priorColumn(const std::string& csv)
{
    std::ifstream in(csv);
    std::string header, line;
    std::getline(in, header);
    std::size_t col = 0;
    {
        std::istringstream h(header);
        std::string name;
        while (std::getline(h, name, ',') && name != "prior") col++;
    }
    std::vector<std::string> out;
    while (std::getline(in, line))
    {
        std::istringstream row(line);
        std::string cell;
        for (std::size_t k = 0; k <= col && std::getline(row, cell, ','); k++)
        {
        }
        out.push_back(cell);
    }
    return out;
}
}  // namespace

TEST(MrptInputs, OdometryStoredAsSensoryFrameActionsIsThePrior)
{
    // The sample's 30 real OS0 scans rewritten in the action / sensory-frame layout, each frame
    // preceded by a CActionRobotMovement3D with the ground-truth motion since the last frame.
    const auto dir = locus::test::scratchDir("mrpt_actions");
    const auto gt = locus::readTum(locus::test::sourcePath("sample/balm_os0_indoor_30_gt.tum"));
    locus::RawlogReader reader(locus::test::sourcePath("sample/balm_os0_indoor_30.rawlog"));
    {
        mrpt::io::CFileGZOutputStream f(dir + "/sf.rawlog");
        auto arch = mrpt::serialization::archiveFrom(f);
        mrpt::obs::CObservation::Ptr obs;
        for (std::size_t i = 0; reader.next(obs); i++)
        {
            ASSERT_LT(i, gt.size());
            ASSERT_NEAR(mrpt::Clock::toDouble(obs->timestamp), gt[i].t, 1e-5);
            mrpt::obs::CActionRobotMovement3D move;
            move.poseChange.mean =
                toCPose3D(i == 0 ? Eigen::Isometry3d::Identity() : gt[i - 1].T.inverse() * gt[i].T);
            move.timestamp = obs->timestamp;
            mrpt::obs::CActionCollection acts;
            acts.insert(move);
            mrpt::obs::CSensoryFrame sf;
            sf.insert(obs);
            arch << acts << sf;
        }
    }
    const auto r =
        odometry(dir + "/sf.rawlog", "--out-tum " + dir + "/o.tum --out-stats " + dir + "/o.csv");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("odometry: 30 increments from the rawlog's actions"), std::string::npos)
        << r.out;
    const auto prior = priorColumn(dir + "/o.csv");
    ASSERT_EQ(prior.size(), 30u);
    for (std::size_t i = 2; i < prior.size(); i++) EXPECT_EQ(prior[i], "odometry") << i;
    // Without the actions (the observation-only sample) the prior is constant velocity.
    const auto plain = odometry(locus::test::sourcePath("sample/balm_os0_indoor_30.rawlog"),
                                "--out-tum " + dir + "/p.tum --out-stats " + dir + "/p.csv");
    ASSERT_EQ(plain.status, 0) << plain.out;
    EXPECT_EQ(plain.out.find("odometry:"), std::string::npos) << plain.out;
    EXPECT_EQ(priorColumn(dir + "/p.csv")[5], "constant_velocity");
    // Both track the ground truth (0.8 m, 48 deg in 15 s) to a few centimetres at the end.
    const auto est = locus::readTum(dir + "/o.tum");
    ASSERT_EQ(est.size(), 30u);
    const Eigen::Isometry3d gtEnd = gt.front().T.inverse() * gt.back().T;
    EXPECT_LT((est.back().T.translation() - gtEnd.translation()).norm(), 0.05);
}

TEST(MrptInputs, SensorLabelAndFirstNSelectTheScans)
{
    const auto dir = locus::test::scratchDir("mrpt_select");
    const std::string sample = locus::test::sourcePath("sample/balm_os0_indoor_30.rawlog");
    auto r = odometry(sample, "--out-tum " + dir + "/a.tum --skip-first-n 5 --only-first-n 10");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("scans: 10 processed, 0 skipped"), std::string::npos) << r.out;
    const auto all = locus::readTum(sample.substr(0, sample.size() - 7) + "_gt.tum");
    const auto a = locus::readTum(dir + "/a.tum");
    ASSERT_EQ(a.size(), 10u);
    EXPECT_NEAR(a.front().t, all[5].t, 1e-5);  // starts at the 6th scan
    EXPECT_NEAR(a.back().t, all[14].t, 1e-5);

    r = odometry(sample, "--out-tum " + dir + "/b.tum --sensor-label 'li.*r'");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("scans: 30 processed"), std::string::npos) << r.out;
    // No scan of that label: a named error, not an empty trajectory with exit 0.
    r = odometry(sample, "--out-tum " + dir + "/c.tum --sensor-label velodyne");
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("no point-cloud observation labelled like --sensor-label 'velodyne'"),
              std::string::npos)
        << r.out;
    r = odometry(sample, "--out-tum " + dir + "/c.tum --sensor-label '('");
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("error: --sensor-label: '(' is not a regular expression"),
              std::string::npos)
        << r.out;
    r = odometry(sample, "--out-tum " + dir + "/c.tum --skip-first-n -1");
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("error: --skip-first-n"), std::string::npos) << r.out;
}

TEST(MrptInputs, TwoDimensionalLaserWithoutOdometryTracksARealCorridor)
{
    // ACES (Radish, MRPT's carmen2rawlog): the first 600 scans (2 min) drive ~18 m down a
    // corridor. Without its odometry the planar mode (2D normals, SE(2)) must track it by scan
    // matching alone, with the shipped params/radish_2d.yaml (default.yaml with the recorded 90 deg
    // aperture corrected to the sensor's 180 deg). Session 17's file lost ~13 m of it in scans
    // 370-570: the estimate stuck to the corridor walls (issue-16 note, session 18).
    LOCUS_REQUIRE_DATA("mrpt_radish_2d/aces.rawlog");
    const auto dir = locus::test::scratchDir("mrpt_planar");
    locus::RawlogReader in(locus::test::dataPath("mrpt_radish_2d/aces.rawlog"));
    Eigen::Vector2d odoFirst, odoLast;
    std::size_t scans = 0;
    {
        locus::RawlogWriter out(dir + "/noodo.rawlog");
        mrpt::obs::CObservation::Ptr obs;
        while (scans < 600 && in.next(obs))
        {
            if (const auto od = std::dynamic_pointer_cast<mrpt::obs::CObservationOdometry>(obs))
            {
                (scans == 0 ? odoFirst : odoLast) =
                    Eigen::Vector2d(od->odometry.x(), od->odometry.y());
                continue;  // dropped: what `rawlog-edit --remove-label ODOMETRY` does
            }
            out.write(obs);
            scans++;
        }
        out.close();
    }
    const auto r = runCmd(
        locus::test::binPath("locus-odometry") + " --rawlog " + dir + "/noodo.rawlog --params " +
        locus::test::sourcePath("params/radish_2d.yaml") + " --out-tum " + dir + "/o.tum --quiet");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("scans: 600 processed, 0 skipped"), std::string::npos) << r.out;
    const auto est = locus::readTum(dir + "/o.tum");
    ASSERT_EQ(est.size(), 600u);
    const double odoRun = (odoLast - odoFirst).norm();  // the wheels' displacement
    const double run = (est.back().T.translation() - est.front().T.translation()).norm();
    EXPECT_GT(odoRun, 15.0);
    EXPECT_NEAR(run, odoRun, 0.1 * odoRun) << "estimate " << run << " m, wheels " << odoRun << " m";
    double zmax = 0;
    for (const auto& p : est) zmax = std::max(zmax, std::abs(p.T.translation().z()));
    EXPECT_EQ(zmax, 0.0);  // planar: the height never moves
}

TEST(MrptInputs, TwoDimensionalLaserWithoutOdometryDoesNotSpinAfterARecoveredTurn)
{
    // ACES without its odometry, started at scan 3687: at scan 6301 a fast turn (the wheels:
    // -11 and -15 deg in two scans) is caught up by a recovered -23 deg step, and the constant-
    // velocity prediction then extrapolates it. In the round central hall (walls alike every few
    // degrees) the registration from that prediction agreed with it, and when the true pose was
    // offered again by the recovery it was vetoed as inconsistent with a prior that was never
    // tracked motion: the estimate spun at -22 ... -43 deg per scan for 22 scans while the robot
    // stood (issue-16 note, session 22). Over scans 6300-6330 the estimated heading must follow
    // the wheels' scan by scan.
    LOCUS_REQUIRE_DATA("mrpt_radish_2d/aces.rawlog");
    const auto dir = locus::test::scratchDir("mrpt_planar_hall");
    const std::size_t first = 3687, last = 6335;
    std::vector<std::pair<double, double>> odoYaw;  // (stamp, yaw) of each odometry sample
    {
        locus::RawlogReader in(locus::test::dataPath("mrpt_radish_2d/aces.rawlog"));
        locus::RawlogWriter out(dir + "/noodo.rawlog");
        mrpt::obs::CObservation::Ptr obs;
        std::size_t scans = 0;
        while (scans < last && in.next(obs))
        {
            if (const auto od = std::dynamic_pointer_cast<mrpt::obs::CObservationOdometry>(obs))
            {
                odoYaw.emplace_back(mrpt::Clock::toDouble(od->timestamp), od->odometry.phi());
                continue;  // dropped: what `rawlog-edit --remove-label ODOMETRY` does
            }
            out.write(obs);
            scans++;
        }
        out.close();
    }
    const auto r =
        runCmd(locus::test::binPath("locus-odometry") + " --rawlog " + dir +
               "/noodo.rawlog --params " + locus::test::sourcePath("params/radish_2d.yaml") +
               " --skip-first-n " + std::to_string(first) + " --out-tum " + dir + "/o.tum --quiet");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto est = locus::readTum(dir + "/o.tum");
    ASSERT_EQ(est.size(), last - first);
    const auto yawOf = [](const Eigen::Isometry3d& T)
    { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); };
    const auto wrapped = [](double a) { return std::atan2(std::sin(a), std::cos(a)); };
    const auto odoAt = [&](double t)
    {
        const auto it = std::lower_bound(odoYaw.begin(), odoYaw.end(), std::make_pair(t, -1e9));
        const auto& o = (it == odoYaw.end()) ? odoYaw.back() : *it;
        EXPECT_NEAR(o.first, t, 0.05);  // an odometry sample next to every scan
        return o.second;
    };
    double worst = 0, total = 0;
    for (std::size_t i = 6300 - first; i + 1 <= 6330 - first; i++)
    {
        const double dEst = wrapped(yawOf(est[i + 1].T) - yawOf(est[i].T));
        const double dOdo = wrapped(odoAt(est[i + 1].t) - odoAt(est[i].t));
        const double e = std::abs(wrapped(dEst - dOdo)) * 180 / M_PI;
        worst = std::max(worst, e);
        total += e;
    }
    const std::size_t a = 6300 - first, b = 6330 - first;
    const double net = std::abs(wrapped((yawOf(est[b].T) - yawOf(est[a].T)) -
                                        (odoAt(est[b].t) - odoAt(est[a].t)))) *
                       180 / M_PI;
    std::printf(
        "aces hall, scans 6300-6330: |est - wheels| per scan worst %.1f deg, sum %.1f deg; "
        "heading change off by %.1f deg\n",
        worst, total, net);
    EXPECT_LT(total, 100.0);  // with the spin: ~600 deg
    EXPECT_LT(net, 30.0);     // with the spin: ~120 deg
}

TEST(MrptInputs, TwoDimensionalLaserEnteringUnmappedRoomsKeepsItsHeading)
{
    // Radish intel with its wheel odometry (params/radish_2d.yaml): around scan 1250 the robot
    // enters space the map has not seen, the inlier ratio falls 0.82 -> 0.49 over 8 scans and
    // starts the recovery, and in a building of right angles the map also matches the scan
    // turned by 90 deg. Without the prior's veto (a recovered pose must pass the innovation test
    // that the result in hand passed, ScanMatcher::recover) a 92 deg turn in 0.2 s was accepted
    // against the wheels' 0.7 deg, and the rest of the run was mapped turned (issue-16 note,
    // session 18). The wheels' own heading drifts ~10 deg over these 8 s.
    LOCUS_REQUIRE_DATA("mrpt_radish_2d/intel.rawlog");
    const auto dir = locus::test::scratchDir("mrpt_planar_intel");
    const std::size_t n = 1300;
    std::vector<std::pair<double, double>> odoYaw;  // (stamp, yaw) of each odometry sample
    {
        locus::RawlogReader in(locus::test::dataPath("mrpt_radish_2d/intel.rawlog"));
        mrpt::obs::CObservation::Ptr obs;
        while (odoYaw.size() < n && in.next(obs))
            if (const auto od = std::dynamic_pointer_cast<mrpt::obs::CObservationOdometry>(obs))
                odoYaw.emplace_back(mrpt::Clock::toDouble(od->timestamp), od->odometry.phi());
    }
    ASSERT_EQ(odoYaw.size(), n);
    const auto r = runCmd(locus::test::binPath("locus-odometry") + " --rawlog " +
                          locus::test::dataPath("mrpt_radish_2d/intel.rawlog") + " --params " +
                          locus::test::sourcePath("params/radish_2d.yaml") + " --only-first-n " +
                          std::to_string(n) + " --out-tum " + dir + "/o.tum --quiet");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto est = locus::readTum(dir + "/o.tum");
    ASSERT_EQ(est.size(), n);
    const auto yawOf = [](const Eigen::Isometry3d& T)
    { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); };
    const auto wrapped = [](double a) { return std::atan2(std::sin(a), std::cos(a)); };
    const std::size_t a = 1240, b = 1280;
    ASSERT_NEAR(est[a].t, odoYaw[a].first, 1e-3);  // one odometry sample per scan, same stamp
    ASSERT_NEAR(est[b].t, odoYaw[b].first, 1e-3);
    const double turnEst = wrapped(yawOf(est[b].T) - yawOf(est[a].T));
    const double turnOdo = wrapped(odoYaw[b].second - odoYaw[a].second);
    EXPECT_LT(std::abs(wrapped(turnEst - turnOdo)), 30.0 * M_PI / 180)
        << "estimated " << turnEst * 180 / M_PI << " deg, wheels " << turnOdo * 180 / M_PI;
}
