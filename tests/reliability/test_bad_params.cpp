// Bad parameter files: unknown keys, wrong types, negative or zero sizes, n_desired = 0, malformed
// YAML. Expected: locus::Error with one line "<file>: key '<a.b>': <problem>"; the app prints it as
// "error: ..." and exits 1 before creating any output.
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/odometry/OdometryParams.h>

#include <filesystem>

#include "reliability_util.h"

namespace
{
/// The one-line error of parsing `yaml` (fails the test if it parses or the error is not one line
/// starting with the origin).
std::string errorOf(const std::string& yaml)
{
    try
    {
        locus::parseOdometryParams(yaml, "bad.yaml");
    }
    catch (const locus::Error& e)
    {
        const std::string m = e.what();
        EXPECT_EQ(m.rfind("bad.yaml", 0), 0u) << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
        return m;
    }
    catch (const std::exception& e)
    {
        ADD_FAILURE() << "not a locus::Error for '" << yaml << "': " << e.what();
        return "";
    }
    ADD_FAILURE() << "accepted: '" << yaml << "'";
    return "";
}

struct BadCase
{
    std::string yaml, key, problem;
};

void expectAll(const std::vector<BadCase>& cases)
{
    for (const auto& c : cases)
    {
        const std::string e = errorOf(c.yaml);
        if (!c.key.empty())
        {
            EXPECT_NE(e.find("key '" + c.key + "'"), std::string::npos) << c.yaml << " -> " << e;
        }
        EXPECT_NE(e.find(c.problem), std::string::npos) << c.yaml << " -> " << e;
    }
}
}  // namespace

TEST(ReliabilityParams, UnknownKeysAreNamedAtEveryLevel)
{
    expectAll({
        {"thread: 2\n", "thread", "unknown key"},
        {"scan_to_map: {max_iteratons: 5}\n", "scan_to_map.max_iteratons", "unknown key"},
        {"preprocess:\n  voxel:\n    ndesired: 3000\n", "preprocess.voxel.ndesired", "unknown key"},
        {"recovery: {enabled: true, yaw_step: 10}\n", "recovery.yaw_step", "unknown key"},
        {"scan_to_sacn: {enabled: false}\n", "scan_to_sacn", "unknown key"},
    });
}

TEST(ReliabilityParams, WrongTypesAreNamed)
{
    expectAll({
        {"threads: two\n", "threads", "expected an integer, got 'two'"},
        {"threads: 1.5\n", "threads", "expected an integer"},
        {"threads: 0x10\n", "threads", "expected an integer"},
        {"threads: [1, 2]\n", "threads", "expected a scalar"},
        {"min_points: {a: 1}\n", "min_points", "expected a scalar"},
        {"preprocess: 5\n", "preprocess", "expected a map"},
        {"preprocess: {voxel: [1, 2]}\n", "preprocess.voxel", "expected a map"},
        {"preprocess: {voxel: {adaptive: maybe}}\n", "preprocess.voxel.adaptive",
         "expected true or false"},
        {"scan_to_map: {enabled: 1}\n", "scan_to_map.enabled", "expected true or false"},
        {"preprocess: {max_range: far}\n", "preprocess.max_range", "expected a number"},
        {"preprocess: {max_range: .nan}\n", "preprocess.max_range", "expected a number"},
        {"preprocess: {max_range: .inf}\n", "preprocess.max_range", "expected a number"},
        {"preprocess: {max_range: 1e999}\n", "preprocess.max_range", "expected a number"},
        {"motion_model: imu\n", "motion_model", "not one of {constant_velocity, none}"},
        {"map: {type: octree}\n", "map.type", "is not one of {double_buffered"},
    });
}

TEST(ReliabilityParams, NegativeAndZeroSizesAreOutOfRange)
{
    expectAll({
        {"preprocess: {voxel: {n_desired: 0}}\n", "preprocess.voxel.n_desired",
         "value 0 is out of range [10, 10000000]"},
        {"preprocess: {voxel: {n_desired: -3000}}\n", "preprocess.voxel.n_desired", "out of range"},
        {"preprocess: {voxel: {initial_leaf: 0}}\n", "preprocess.voxel.initial_leaf",
         "out of range"},
        {"preprocess: {voxel: {min_leaf: -0.1}}\n", "preprocess.voxel.min_leaf", "out of range"},
        {"preprocess: {min_range: -1}\n", "preprocess.min_range", "out of range"},
        {"preprocess: {max_range: 0}\n", "preprocess.max_range", "out of range"},
        {"preprocess: {normals: {k: 0}}\n", "preprocess.normals.k", "out of range"},
        {"preprocess: {normals: {radius: -1}}\n", "preprocess.normals.radius", "out of range"},
        {"threads: 0\n", "threads", "out of range [1, 64]"},
        {"threads: 99999999999\n", "threads", "out of range"},
        {"min_points: 0\n", "min_points", "out of range"},
        {"scan_to_scan: {max_iterations: 0}\n", "scan_to_scan.max_iterations", "out of range"},
        {"scan_to_map: {max_correspondence_distance: -0.5}\n",
         "scan_to_map.max_correspondence_distance", "out of range"},
        {"scan_to_map: {max_speed: 0}\n", "scan_to_map.max_speed", "out of range"},
        {"map: {window_half_size: -50}\n", "map.window_half_size", "out of range"},
        {"map: {window_half_size: 0}\n", "map.window_half_size", "out of range"},
        {"map: {voxel_leaf: -0.1}\n", "map.voxel_leaf", "out of range"},
        {"map: {window_half_size: 10, recenter_distance: 20}\n", "map.recenter_distance",
         "must be <= window_half_size"},
        {"keyframes: {translation: -1}\n", "keyframes.translation", "out of range"},
        {"preprocess: {voxel: {min_leaf: 1.0, max_leaf: 0.5}}\n", "preprocess.voxel.max_leaf",
         "must be >= min_leaf"},
    });
}

TEST(ReliabilityParams, MalformedYamlIsNamed)
{
    for (const std::string& y : std::vector<std::string>{
             "threads: 1\n  bad indent: [\n", "a: [1, 2\n", "{{{{\n", "- 1\n- 2\n",
             "just a string\n", std::string("\x01\x02\xff\xfe", 4)})
    {
        const std::string e = errorOf(y);
        EXPECT_FALSE(e.empty()) << y;
    }
}

TEST(ReliabilityParams, EmptyFileMeansDefaultsOrANamedError)
{
    // Every key is optional: an empty or comment-only file is the defaults.
    for (const std::string y : {"", "# nothing here\n", "\n\n"})
    {
        try
        {
            const auto p = locus::parseOdometryParams(y, "empty.yaml");
            EXPECT_EQ(p.preprocess.voxel.n_desired,
                      locus::OdometryParams::defaults().preprocess.voxel.n_desired);
        }
        catch (const locus::Error& e)
        {
            EXPECT_EQ(std::string(e.what()).rfind("empty.yaml: ", 0), 0u) << e.what();
        }
    }
}

TEST(ReliabilityParams, DuplicateKeysAreNotSilentlyResolved)
{
    // "threads: 1 / threads: 8" is a typo-level mistake; it must be an error, not a guess (MRPT's
    // loader keeps one of them; modules/common YamlParams.cpp checks every mapping).
    expectAll({
        {"threads: 1\nthreads: 8\n", "threads", "duplicated key (line 1 and again line 2)"},
        {"preprocess:\n  voxel:\n    n_desired: 500\n    gain: 0.5\n    n_desired: 3000\n",
         "preprocess.voxel.n_desired", "duplicated key (line 3 and again line 5)"},
        {"scan_to_map: {max_iterations: 5, max_iterations: 6}\n", "scan_to_map.max_iterations",
         "duplicated key (line 1 and again line 1)"},
    });
    EXPECT_EQ(errorOf("threads: 1\nthreads: 8\n"),
              "bad.yaml:2:1: key 'threads': duplicated key (line 1 and again line 2)");
    // Not duplicates: the same key in two sections, and in a comment.
    const auto p = locus::parseOdometryParams(
        "scan_to_scan:\n  max_iterations: 7\nscan_to_map:\n  max_iterations: 9  # "
        "max_iterations: 1\n",
        "ok.yaml");
    EXPECT_EQ(p.scanToScan.registration.maxIterations, 7);
    EXPECT_EQ(p.scanToMap.registration.maxIterations, 9);
}

TEST(ReliabilityParams, AppRejectsBadParamsBeforeWritingAnything)
{
    const auto dir = locus::test::scratchDir("rel_params_app");
    const std::vector<std::pair<std::string, std::string>> files = {
        {"n0.yaml", "preprocess:\n  voxel:\n    n_desired: 0\n"},
        {"unknown.yaml", "scan_to_map:\n  max_iteratons: 5\n"},
        {"type.yaml", "threads: many\n"},
        {"malformed.yaml", "threads: [1\n"},
    };
    for (const auto& [name, text] : files)
    {
        const std::string path = dir + "/" + name;
        locus::test::writeText(path, text);
        const auto r = locus::test::runOdometryApp(
            "--rawlog " + dir + "/none.rawlog --params " + path + " --out-tum " + dir +
                "/o.tum --out-stats " + dir + "/o.csv --quiet",
            dir);
        EXPECT_EQ(r.status, 1) << name;
        EXPECT_TRUE(locus::test::isOneErrorLine(r.err)) << name << ": " << r.err;
        EXPECT_EQ(r.err.rfind("error: " + path, 0), 0u) << r.err;
        EXPECT_FALSE(std::filesystem::exists(dir + "/o.tum")) << name;
        EXPECT_FALSE(std::filesystem::exists(dir + "/o.csv")) << name;
    }
    const auto r = locus::test::runOdometryApp(
        "--rawlog x --params " + dir + "/absent.yaml --out-tum " + dir + "/o.tum", dir);
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(r.err, "error: " + dir + "/absent.yaml: cannot open parameter file (no such file)\n");
    const auto t = locus::test::runOdometryApp("--rawlog x --params " +
                                                   locus::test::sourcePath("params/default.yaml") +
                                                   " --out-tum " + dir + "/o.tum --threads 0",
                                               dir);
    EXPECT_EQ(t.status, 1);
    EXPECT_EQ(t.err, "error: --threads: must be in [1, 64]\n");
}
