#pragma once
// Helpers of the reliability tests: synthetic room scans along a periodic path, rawlogs built with
// locus::RawlogWriter, running the locus-odometry app, and strict parsers of what it wrote.
#include <gtest/gtest.h>
#include <locus/common/PointCloud.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/RawlogWriter.h>
#include <locus/viz/StatsCsv.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/system/datetime.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "locus_test_data.h"
#include "synthetic_scene.h"

namespace locus::test
{
/// Body pose k of a smooth periodic path inside the synthetic room (back and forth along x in the
/// free corridor y ~ 0, gentle sway and yaw): any number of scans, steps below 0.16 m / 0.6 deg.
inline Eigen::Isometry3d corridorPose(int k)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(-3 + 3 * std::sin(0.05 * k), 0.3 * std::sin(0.1 * k), 0);
    T.linear() = Eigen::AngleAxisd(0.2 * std::sin(0.03 * k), Eigen::Vector3d::UnitZ()).matrix();
    return T;
}

/// The room seen from corridorPose(k), body frame, without normals.
inline PointCloud roomScan(int k, int density = 300)
{
    static const PointCloud world300 = syntheticRoom(5, 300);
    const PointCloud world = density == 300 ? world300 : syntheticRoom(5, density);
    const Eigen::Isometry3d Ti = corridorPose(k).inverse();
    PointCloud body;
    transformCloud(world, Ti.linear(), Ti.translation(), body);
    body.nx.clear();
    body.ny.clear();
    body.nz.clear();
    return body;
}

/// A CObservationPointCloud holding `c` (null pointcloud when `nullCloud`).
inline mrpt::obs::CObservationPointCloud::Ptr cloudObs(const PointCloud& c, double stamp,
                                                       bool nullCloud = false)
{
    auto obs = mrpt::obs::CObservationPointCloud::Create();
    if (!nullCloud) obs->pointcloud = toPointsMap(c);
    obs->sensorLabel = "lidar";
    obs->timestamp = mrpt::Clock::fromDouble(stamp);
    return obs;
}

/// A rawlog of n room scans at 10 Hz from t0.
inline std::string writeRoomRawlog(const std::string& path, int n, double t0 = 1000.0)
{
    RawlogWriter w(path);
    for (int k = 0; k < n; k++) w.write(cloudObs(roomScan(k), t0 + 0.1 * k));
    w.close();
    return path;
}

inline std::string readText(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

inline void writeText(const std::string& path, const std::string& text)
{
    std::ofstream(path, std::ios::binary) << text;
}

/// Result of one app run: exit code (128 + signal when killed), stdout, stderr.
struct AppRun
{
    int status = -1;
    std::string out, err;
};

/// Runs bin/locus-odometry with `args` (shell words), stdout/stderr captured via files in `dir`.
inline AppRun runOdometryApp(const std::string& args, const std::string& dir)
{
    const std::string o = dir + "/app.stdout", e = dir + "/app.stderr";
    const int st =
        std::system((binPath("locus-odometry") + " " + args + " >" + o + " 2>" + e).c_str());
    AppRun r;
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    r.out = readText(o);
    r.err = readText(e);
    return r;
}

/// True when `s` is exactly one line "error: <...>\n".
inline bool isOneErrorLine(const std::string& s)
{
    return s.rfind("error: ", 0) == 0 && s.size() > 8 && s.find('\n') == s.size() - 1;
}

/// The rows of a stats CSV the app wrote, read by locus::readStatsCsv. Fails the test if the
/// header is not the writer's, the last row does not end with a newline, or the reader rejects the
/// file (a row with missing cells, a value that does not parse).
inline std::vector<ScanStats> readStatsCsv(const std::string& path)
{
    const std::string text = readText(path);
    EXPECT_EQ(text.substr(0, text.find('\n')), statsCsvHeader())
        << path << ": not the app's header";
    if (!text.empty())
    {
        EXPECT_EQ(text.back(), '\n') << path << ": last row not terminated";
    }
    try
    {
        return locus::readStatsCsv(path);
    }
    catch (const locus::Error& e)
    {
        ADD_FAILURE() << e.what();
        return {};
    }
}

/// Number of bytes a binary little-endian PLY must have according to its header (vertex element
/// of float properties only, as the app writes), or -1 if the header is malformed.
inline long expectedPlySize(const std::string& text)
{
    const auto end = text.find("end_header\n");
    if (text.rfind("ply\n", 0) != 0 || end == std::string::npos) return -1;
    std::istringstream in(text.substr(0, end));
    std::string line;
    long vertices = -1, props = 0;
    while (std::getline(in, line))
    {
        if (line.rfind("element vertex ", 0) == 0) vertices = std::atol(line.c_str() + 15);
        if (line.rfind("property float ", 0) == 0) props++;
    }
    if (vertices < 0) return -1;
    return static_cast<long>(end + 11) + vertices * props * 4;
}

}  // namespace locus::test
