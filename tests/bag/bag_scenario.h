#pragma once
// The synthetic NeBula-like bags of write_test_bags.py: the same closed formulas, so tests can
// check every converted value exactly, and helpers to write the bags once and run the tools.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "locus_test_data.h"

namespace locus::test::bag
{
constexpr int64_t kT0 = 1600000000;                    // s
constexpr int64_t kEpochTicks = 116444736000000000LL;  // mrpt::Clock ticks at UNIX 0

/// mrpt::Clock ticks (100 ns since 1601) of T0 + tenths * 0.1 s + extraNs.
inline int64_t ticksAt(int tenths, int64_t extraNs = 0)
{
    return kEpochTicks + kT0 * 10000000LL + tenths * 1000000LL + extraNs / 100;
}

struct Extrinsic
{
    const char *parent, *child;
    double xyz[3], rpy[3];
};
/// The Husky tf_static of the bags (LOCUS reference extrinsics), frames without namespace.
inline const Extrinsic kHuskyTf[] = {
    {"base_link", "arch", {0.114, 0.0, 0.225}, {0.0, 0.0, 0.0}},
    {"arch", "velodyne", {0.038, 0.0, 0.405}, {0.0, -0.005, 0.783}},
    {"arch", "velodyne_front", {0.138, -0.01, 0.285}, {0.0, 0.445, -0.005}},
    {"arch", "velodyne_rear", {-0.47, 0.0, 0.21}, {0.0, 0.428, 3.156}},
    {"base_link", "vn100", {0.19, 0.0, 0.149}, {0.0, -1.5708, 3.1416}},
};

/// T = Rz(yaw) Ry(pitch) Rx(roll), translation xyz (URDF convention), computed independently of
/// the converter.
inline Eigen::Isometry3d xyzRpy(const double xyz[3], const double rpy[3])
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    return T;
}
inline const Extrinsic& tfOf(const std::string& child)
{
    for (const auto& e : kHuskyTf)
        if (child == e.child) return e;
    return kHuskyTf[0];
}
/// T_base_link_<frame> by the tf_static chain.
inline Eigen::Isometry3d bodyToFrame(const std::string& frame)
{
    const Extrinsic& e = tfOf(frame);
    const Eigen::Isometry3d T = xyzRpy(e.xyz, e.rpy);
    return std::string(e.parent) == "base_link" ? T : bodyToFrame(e.parent) * T;
}

// --- cloud formulas (cloud k, point j) ---
inline float topX(int k, int j)
{
    return float(k + 0.25 * j);
}
inline float topY(int, int j)
{
    return float(0.5 * j - 8.0);
}
inline float topZ(int, int j)
{
    return float(0.125 * (j % 8));
}
inline float topIntensity(int j)
{
    return float(j % 200);
}
inline int topRing(int j)
{
    return j % 16;
}
inline float topTime(int j)
{
    return float(j * 1.5e-3);
}  // float32 in the bag, s, relative
constexpr int kTopPoints = 64, kFrontPoints = 50, kFrontNaN = 7, kRearPoints = 40;
inline float frontX(int j)
{
    return float(2.0 + 0.125 * j);
}
inline float frontY(int k)
{
    return float(-1.0 - k);
}
inline float frontZ(int j)
{
    return float(0.25 * j);
}
inline float frontIntensity(int j)
{
    return float(0.5 + 0.25 * j);
}
inline double rearX(int k, int j)
{
    return -1.0 - k - 0.5 * j;
}
inline double rearY(int j)
{
    return 0.25 * j;
}
constexpr double kRearZ = -0.75;
inline int rearIntensity(int j)
{
    return 3 * j;
}
inline int rearRing(int j)
{
    return j % 16;
}
inline int64_t rearTimeNs(int j)
{
    return j * 25000LL;
}

// --- IMU (i = 0..99, 100 Hz) and odometry (i = 0..49, 50 Hz) ---
inline double rosCov(int r, int c)
{
    return 0.001 * (r + 1) * (c + 1) + (r == c ? 0.01 * (r + 1) : 0.0);
}
inline uint8_t packetByte(int k, int p, int i)
{
    return uint8_t((k * 7 + p * 3 + i) % 256);
}

/// Ground truth k = 0..19: T = FID * Motion_k, FID = (10, 20, 1, yaw 0.5),
/// Motion_k = (0.1 k, 0, 0, yaw 0.01 k).
inline Eigen::Isometry3d gtMotion(int k)
{
    const double xyz[3] = {0.1 * k, 0, 0}, rpy[3] = {0, 0, 0.01 * k};
    return xyzRpy(xyz, rpy);
}
inline Eigen::Isometry3d gtFiducial()
{
    const double xyz[3] = {10, 20, 1}, rpy[3] = {0, 0, 0.5};
    return xyzRpy(xyz, rpy);
}

// --- running things ---
struct RunResult
{
    int exitCode = -1;
    std::string out, err;
};

inline std::string readText(const std::string& path)
{
    std::ifstream f(path);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
inline void writeText(const std::string& path, const std::string& text)
{
    std::ofstream f(path);
    f << text;
}

/// Runs a shell command, capturing stdout and stderr separately.
inline RunResult runCommand(const std::string& cmd, const std::string& scratch)
{
    const std::string o = scratch + "/.stdout", e = scratch + "/.stderr";
    const int status = std::system((cmd + " >" + o + " 2>" + e).c_str());
    RunResult r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = readText(o);
    r.err = readText(e);
    return r;
}
inline RunResult runTool(const std::string& exe, const std::string& args,
                         const std::string& scratch)
{
    return runCommand(binPath(exe) + " " + args, scratch);
}

/// The Debian interpreter with python3-rosbag & co.
inline const char* kPython = "/usr/bin/python3";

/// True if /usr/bin/python3 can import rosbag and the message packages.
inline bool pythonRosbagAvailable()
{
    const std::string cmd = std::string(kPython) +
                            " -c 'import rosbag, genpy.dynamic, sensor_msgs.msg, nav_msgs.msg, "
                            "geometry_msgs.msg, tf2_msgs.msg, std_msgs.msg' >/dev/null 2>&1";
    return std::filesystem::exists(kPython) && std::system(cmd.c_str()) == 0;
}

/// Writes the test bags once into a temporary directory named after the script's content (so
/// parallel test processes share one copy: each writes to its own folder, then renames it into
/// place atomically); "" if Python/rosbag are not available or the script failed (`error` says
/// why).
inline const std::string& testBagsDir(std::string* error = nullptr)
{
    static std::string dir, err;
    static bool done = false;
    if (!done)
    {
        done = true;
        const std::string script = sourcePath("tests/bag/write_test_bags.py");
        const auto tmpRoot = std::filesystem::temp_directory_path();
        const std::string final =
            (tmpRoot /
             ("locus_test_bags_" + std::to_string(std::hash<std::string>()(readText(script)))))
                .string();
        if (std::filesystem::exists(final + "/gt.bag"))
            dir = final;
        else if (!pythonRosbagAvailable())
            err = std::string(kPython) +
                  " cannot import rosbag (apt-get install python3-rosbag python3-sensor-msgs "
                  "python3-nav-msgs python3-geometry-msgs python3-tf2-msgs)";
        else
        {
            const std::string tmp = final + ".tmp" + std::to_string(::getpid());
            std::filesystem::remove_all(tmp);
            std::filesystem::create_directories(tmp);
            const auto r = runCommand(std::string(kPython) + " " + script + " " + tmp, tmp);
            std::error_code ec;
            if (r.exitCode != 0)
                err = "write_test_bags.py failed: " + r.err;
            else
            {
                std::filesystem::rename(tmp, final, ec);  // fails if another process won
                dir = final;
            }
            std::filesystem::remove_all(tmp, ec);
        }
    }
    if (error) *error = err;
    return dir;
}

}  // namespace locus::test::bag

/// Skips the test when the bags cannot be written (no python3-rosbag), FAILS when CI=true.
#define LOCUS_REQUIRE_TEST_BAGS(dirVar)                                                   \
    std::string dirVar;                                                                   \
    do                                                                                    \
    {                                                                                     \
        std::string _why;                                                                 \
        dirVar = ::locus::test::bag::testBagsDir(&_why);                                  \
        if (dirVar.empty())                                                               \
        {                                                                                 \
            if (::locus::test::inCI()) FAIL() << "test bags unavailable in CI: " << _why; \
            GTEST_SKIP() << "test bags unavailable: " << _why;                            \
        }                                                                                 \
    } while (0)
