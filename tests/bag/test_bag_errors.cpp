// Bad input to bag2rawlog: one line "error: <file or key>: <problem>" on stderr, exit code 1.
#include <gtest/gtest.h>

#include <algorithm>

#include "bag_scenario.h"

namespace tb = locus::test::bag;

namespace
{
/// Expects exit 1 and exactly one stderr line "error: ..." that contains every `needle`.
void expectOneLineError(const tb::RunResult& r, std::initializer_list<std::string> needles)
{
    EXPECT_EQ(r.exitCode, 1) << r.out << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    for (const auto& n : needles)
        EXPECT_NE(r.err.find(n), std::string::npos) << n << " in " << r.err;
}

const char* kMinimalConfig = "namespace: husky4\nsensors:\n  lidar: {topic: velodyne_points}\n";

struct Fixture
{
    std::string dir, cfg;
};
Fixture makeDir(const std::string& name, const std::string& config = kMinimalConfig)
{
    Fixture f;
    f.dir = locus::test::scratchDir("bag_err_" + name);
    f.cfg = f.dir + "/cfg.yaml";
    tb::writeText(f.cfg, config);
    return f;
}
}  // namespace

TEST(BagBadInput, MissingBagIsNamed)
{
    const Fixture f = makeDir("missing");
    const auto r = tb::runTool(
        "bag2rawlog", "--config " + f.cfg + " --out " + f.dir + "/o.rawlog " + f.dir + "/nope.bag",
        f.dir);
    expectOneLineError(r, {f.dir + "/nope.bag", "no such bag file"});
    EXPECT_FALSE(std::filesystem::exists(f.dir + "/o.rawlog"));
}

TEST(BagBadInput, GarbageFileIsNotABag)
{
    const Fixture f = makeDir("garbage");
    tb::writeText(f.dir + "/garbage.bag", "this is not a rosbag\n");
    const auto r = tb::runTool(
        "bag2rawlog",
        "--config " + f.cfg + " --out " + f.dir + "/o.rawlog " + f.dir + "/garbage.bag", f.dir);
    expectOneLineError(r, {f.dir + "/garbage.bag", "not a readable ROS1 bag"});
}

TEST(BagBadInput, TruncatedBagIsNamed)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Fixture f = makeDir("truncated");
    const std::string whole = tb::readText(bags + "/lidar_top.bag");
    ASSERT_GT(whole.size(), 10000u);
    for (std::size_t cut : {std::size_t(13), whole.size() / 2, whole.size() - 100})
    {
        tb::writeText(f.dir + "/cut.bag", whole.substr(0, cut));
        const auto r = tb::runTool(
            "bag2rawlog",
            "--config " + f.cfg + " --out " + f.dir + "/o.rawlog " + f.dir + "/cut.bag", f.dir);
        SCOPED_TRACE("cut at " + std::to_string(cut));
        expectOneLineError(r, {f.dir + "/cut.bag"});
    }
}

TEST(BagBadInput, UnknownTopicNamesTheConfigKey)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Fixture f = makeDir("topic",
                              "namespace: husky4\nsensors:\n  lidar: {topic: velodyne_points}\n"
                              "  ghost: {topic: no_such_topic}\n");
    const auto r = tb::runTool(
        "bag2rawlog",
        "--config " + f.cfg + " --out " + f.dir + "/o.rawlog " + bags + "/lidar_top.bag", f.dir);
    expectOneLineError(r, {f.cfg + ": key 'sensors.ghost.topic'", "'/husky4/no_such_topic'",
                           "not in the input bags", "/husky4/velodyne_points"});
}

TEST(BagBadInput, TypeMismatchNamesTheConfigKey)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Fixture f = makeDir(
        "type", "namespace: husky4\nsensors:\n  lidar: {topic: velodyne_points, type: imu}\n");
    const auto r = tb::runTool(
        "bag2rawlog",
        "--config " + f.cfg + " --out " + f.dir + "/o.rawlog " + bags + "/lidar_top.bag", f.dir);
    expectOneLineError(
        r, {f.cfg + ": key 'sensors.lidar.type'", "sensor_msgs/Imu", "sensor_msgs/PointCloud2"});
}

TEST(BagBadInput, UnsupportedTopicTypeNamesTheConfigKey)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Fixture f =
        makeDir("unsupported", "namespace: husky4\nsensors:\n  talk: {topic: chatter}\n");
    const auto r = tb::runTool(
        "bag2rawlog",
        "--config " + f.cfg + " --out " + f.dir + "/o.rawlog " + bags + "/imu_odom.bag", f.dir);
    expectOneLineError(r, {f.cfg + ": key 'sensors.talk.topic'", "std_msgs/String"});
}

TEST(BagBadInput, UnknownConfigKeyIsATypo)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Fixture f = makeDir(
        "typo", "namespace: husky4\nsensors:\n  lidar: {topic: velodyne_points, frmae: x}\n");
    const auto r = tb::runTool(
        "bag2rawlog",
        "--config " + f.cfg + " --out " + f.dir + "/o.rawlog " + bags + "/lidar_top.bag", f.dir);
    expectOneLineError(r, {f.cfg + ": key 'sensors.lidar.frmae'", "unknown key"});
}

TEST(BagBadInput, FrameNotConnectedToTheBody)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Fixture f = makeDir("frame",
                              "namespace: husky4\nuse_tf_static: false\nsensors:\n"
                              "  lidar: {topic: velodyne_points}\n");
    const auto r = tb::runTool(
        "bag2rawlog",
        "--config " + f.cfg + " --out " + f.dir + "/o.rawlog " + bags + "/lidar_top.bag", f.dir);
    expectOneLineError(r, {f.cfg + ": key 'sensors.lidar'", "'husky4/velodyne'",
                           "not connected to the body frame 'husky4/base_link'"});
}

TEST(BagBadInput, ConfigFileProblems)
{
    const Fixture f = makeDir("cfg");
    const std::string bag = f.dir + "/x.bag";  // never opened: the config fails first
    auto r =
        tb::runTool("bag2rawlog",
                    "--config " + f.dir + "/none.yaml --out " + f.dir + "/o.rawlog " + bag, f.dir);
    expectOneLineError(r, {f.dir + "/none.yaml", "cannot open"});

    tb::writeText(f.dir + "/bad.yaml", "sensors: {lidar: [topic\n");
    r = tb::runTool("bag2rawlog",
                    "--config " + f.dir + "/bad.yaml --out " + f.dir + "/o.rawlog " + bag, f.dir);
    expectOneLineError(r, {f.dir + "/bad.yaml", "malformed YAML"});

    tb::writeText(f.dir + "/angle.yaml",
                  "frames:\n  arch: {parent: base_link, yaw: 90}\nsensors:\n  l: {topic: p}\n");
    r = tb::runTool("bag2rawlog",
                    "--config " + f.dir + "/angle.yaml --out " + f.dir + "/o.rawlog " + bag, f.dir);
    expectOneLineError(r, {f.dir + "/angle.yaml: key 'frames.arch.yaw'", "out of range"});

    r = tb::runTool("bag2rawlog", "--config " + f.cfg + " " + bag, f.dir);
    expectOneLineError(r, {"--out"});
}

TEST(BagBadInput, UnwritableOutputIsNamed)
{
    LOCUS_REQUIRE_TEST_BAGS(bags);
    const Fixture f = makeDir("unwritable");
    const std::string out = f.dir + "/no/such/dir/o.rawlog";
    const auto r = tb::runTool(
        "bag2rawlog", "--config " + f.cfg + " --out " + out + " " + bags + "/lidar_top.bag", f.dir);
    expectOneLineError(r, {out});
}
