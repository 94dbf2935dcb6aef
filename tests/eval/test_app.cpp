// Runs the built locus-eval binary on one good and a few bad inputs.
#include <gtest/gtest.h>
#include <locus/common/Trajectory.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "eval_test_util.h"
#include "locus_test_data.h"

namespace
{
struct RunResult
{
    int code = -1;
    std::string out, err;
};

std::string slurp(const std::string& path)
{
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

RunResult run(const std::string& dir, const std::string& args)
{
    const std::string cmd = locus::test::binPath("locus-eval") + " " + args + " > " + dir +
                            "/stdout.txt 2> " + dir + "/stderr.txt";
    const int st = std::system(cmd.c_str());
    RunResult r;
    r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.out = slurp(dir + "/stdout.txt");
    r.err = slurp(dir + "/stderr.txt");
    return r;
}

/// One line "error: <something>\n" mentioning `needle`.
void expectOneErrorLine(const RunResult& r, const std::string& needle)
{
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}
}  // namespace

TEST(EvalApp, GoodInputPrintsAndWritesJson)
{
    const char* rel = "balm_os0_indoor/poses_tum.txt";
    LOCUS_REQUIRE_DATA(rel);
    const auto dir = locus::test::scratchDir("eval_app_good");
    const std::string gtPath = locus::test::dataPath(rel);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = locus::test::rotZ(locus::test::deg2rad(-40));
    X.translation() = Eigen::Vector3d(3, 4, -1);
    locus::writeTum(dir + "/est.tum", locus::test::transformed(locus::readTum(gtPath), X));

    const auto r = run(dir, "--gt " + gtPath + " --est " + dir +
                                "/est.tum --align se3 --segments 1,5 --json " + dir + "/out.json");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("matched poses     : 80"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("alignment         : se3"), std::string::npos) << r.out;
    const std::string js = slurp(dir + "/out.json");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(js, m, std::regex("\"rmse\": ([-0-9.eE+]+)"))) << js;
    EXPECT_LT(std::stod(m[1].str()), 1e-8);  // TUM file keeps 9 decimals
    EXPECT_TRUE(std::regex_search(js, std::regex("\"matched\": 80,")));
    EXPECT_TRUE(std::regex_search(js, std::regex("\"length_m\": 5,")));
    EXPECT_FALSE(std::regex_search(js, std::regex("\"length_m\": 10,")));

    // Without alignment the rigid shift shows up.
    const auto n = run(dir, "--gt " + gtPath + " --est " + dir + "/est.tum --align none");
    ASSERT_EQ(n.code, 0) << n.err;
    EXPECT_EQ(n.out.find("rmse 0.000000"), std::string::npos) << n.out;
}

TEST(EvalApp, BadInputsGiveOneErrorLine)
{
    const auto dir = locus::test::scratchDir("eval_app_bad");
    locus::writeTum(dir + "/gt.tum", locus::test::straightLine(30, 0.5, 1000.0));
    locus::writeTum(dir + "/late.tum", locus::test::straightLine(30, 0.5, 2000.0));
    std::ofstream(dir + "/bad.tum")
        << "# t tx ty tz qx qy qz qw\n1000.0 0 0 0 0 0 0 1\n1000.1 0 0 zero 0 0 0 1\n";

    expectOneErrorLine(run(dir, "--gt " + dir + "/missing.tum --est " + dir + "/gt.tum"),
                       dir + "/missing.tum");
    expectOneErrorLine(run(dir, "--gt " + dir + "/gt.tum --est " + dir + "/bad.tum"),
                       dir + "/bad.tum:3");
    const auto late = run(dir, "--gt " + dir + "/gt.tum --est " + dir + "/late.tum");
    expectOneErrorLine(late, dir + "/late.tum: only 0 pose(s) matched");
    expectOneErrorLine(run(dir, "--gt " + dir + "/gt.tum --est " + dir + "/gt.tum --segments 1,x"),
                       "--segments");
    EXPECT_EQ(run(dir, "--gt " + dir + "/gt.tum --est " + dir + "/gt.tum --align se2").code, 1);
    // Sanity: the same files evaluate fine.
    EXPECT_EQ(run(dir, "--gt " + dir + "/gt.tum --est " + dir + "/gt.tum").code, 0);
}
