// nebula_gt2tum on the synthetic ground-truth bag: TUM poses exact (to the 9 decimals of TUM),
// re-expressed relative to the fiducial start pose or the first pose; bad input is one line.
#include <gtest/gtest.h>
#include <locus/common/Trajectory.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "bag_scenario.h"

namespace tb = locus::test::bag;

namespace
{
double maxDiff(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b)
{
    return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

/// The fiducial yaml of the synthetic run (FID = (10, 20, 1, yaw 0.5)), optionally under a
/// robot-name key.
std::string fiducialYaml(bool underRobotKey, double qw = std::cos(0.25))
{
    char buf[400];
    std::snprintf(buf, sizeof(buf),
                  "%sfiducial_calibration:\n%s  position: {x: 10, y: 20, z: 1}\n%s  orientation: "
                  "{x: 0, y: 0, z: %.17g, w: %.17g}\n",
                  underRobotKey ? "husky4:\n  " : "", underRobotKey ? "  " : "",
                  underRobotKey ? "  " : "", std::sin(0.25), qw);
    return buf;
}
}  // namespace

TEST(BagGroundTruth, TumInTheMapFrameAndRelativeToTheStart)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const std::string dir = locus::test::scratchDir("bag_gt");
    tb::writeText(dir + "/fid.yaml", fiducialYaml(false));
    tb::writeText(dir + "/fid_ns.yaml", fiducialYaml(true));
    const std::string gt = bags + "/gt.bag";

    auto r = tb::runTool("nebula_gt2tum", "--out " + dir + "/map.tum " + gt, dir);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("/husky4/ground_truth/odom: 20 poses"), std::string::npos) << r.out;
    const locus::Trajectory map = locus::readTum(dir + "/map.tum");
    ASSERT_EQ(map.size(), 20u);
    for (int k = 0; k < 20; k++)
    {
        EXPECT_NEAR(map[k].t, 1600000000.0 + 0.1 * k, 1e-6) << k;
        EXPECT_LT(maxDiff(map[k].T, tb::gtFiducial() * tb::gtMotion(k)), 5e-9) << k;
    }

    for (const std::string& mode :
         {"--fiducial " + dir + "/fid.yaml", "--fiducial " + dir + "/fid_ns.yaml",
          std::string("--relative-to-first")})
    {
        r = tb::runTool(
            "nebula_gt2tum",
            "--topic husky4/ground_truth/odom " + mode + " --out " + dir + "/rel.tum " + gt, dir);
        ASSERT_EQ(r.exitCode, 0) << mode << ": " << r.err;
        const locus::Trajectory rel = locus::readTum(dir + "/rel.tum");
        ASSERT_EQ(rel.size(), 20u);
        for (int k = 0; k < 20; k++)
            EXPECT_LT(maxDiff(rel[k].T, tb::gtMotion(k)), 5e-9) << mode << " " << k;
    }
}

TEST(BagGroundTruth, BadInputIsOneLine)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const std::string dir = locus::test::scratchDir("bag_gt_bad");
    auto expectError = [](const tb::RunResult& r, const std::string& needle)
    {
        EXPECT_EQ(r.exitCode, 1) << r.out << r.err;
        EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find(needle), std::string::npos) << needle << " in " << r.err;
    };
    const std::string gt = bags + "/gt.bag";
    // Two odometry topics (ground truth + wheel-inertial): the topic must be chosen.
    expectError(tb::runTool("nebula_gt2tum",
                            "--out " + dir + "/o.tum " + gt + " " + bags + "/imu_odom.bag", dir),
                "several pose topics");
    expectError(tb::runTool("nebula_gt2tum", "--topic /nope --out " + dir + "/o.tum " + gt, dir),
                "--topic: '/nope' is not in the bags");
    expectError(tb::runTool("nebula_gt2tum",
                            "--topic /husky4/vn100/imu_wori_wcov --out " + dir + "/o.tum " + bags +
                                "/imu_odom.bag",
                            dir),
                "sensor_msgs/Imu, not a pose message");
    tb::writeText(dir + "/fid.yaml", fiducialYaml(false, 0.5));  // |q| != 1
    expectError(tb::runTool("nebula_gt2tum",
                            "--fiducial " + dir + "/fid.yaml --out " + dir + "/o.tum " + gt, dir),
                dir + "/fid.yaml: key 'fiducial_calibration.orientation'");
    tb::writeText(dir + "/nofid.yaml", "something: 1\n");
    expectError(tb::runTool("nebula_gt2tum",
                            "--fiducial " + dir + "/nofid.yaml --out " + dir + "/o.tum " + gt, dir),
                dir + "/nofid.yaml: key 'fiducial_calibration': missing");
    expectError(tb::runTool("nebula_gt2tum", "--out " + dir + "/o.tum " + dir + "/none.bag", dir),
                dir + "/none.bag: no such bag file");
}
