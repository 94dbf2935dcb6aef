#pragma once
// Runs LidarOdometry over a folder of real scans as MRPT observations (the path a robot program
// takes).
#include <locus/common/Trajectory.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/ScanReaders.h>
#include <locus/io/SequenceFiles.h>
#include <locus/odometry/LidarOdometry.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/system/datetime.h>

#include <string>
#include <vector>

namespace locus::test
{
/// One CObservationPointCloud per scan file (sorted), stamped from `times` (or 10 Hz from 0).
inline Trajectory runSequence(const std::string& dir, const std::string& format,
                              const OdometryParams& params, const std::vector<double>& times = {},
                              std::vector<ScanStats>* stats = nullptr,
                              std::size_t maxScans = 1000000)
{
    LidarOdometry odom(params);
    Trajectory traj;
    const auto files = listScanFiles(dir, format);
    for (std::size_t i = 0; i < files.size() && i < maxScans; i++)
    {
        PointCloud c;
        readCloud(files[i], format, c);
        auto obs = mrpt::obs::CObservationPointCloud::Create();
        obs->pointcloud = toPointsMap(c);
        obs->sensorLabel = "lidar";
        obs->timestamp = mrpt::Clock::fromDouble(times.empty() ? 0.1 * i : times.at(i));
        if (odom.process(obs)) traj.push_back(odom.currentPose());
        if (stats) stats->push_back(odom.lastStats());
    }
    return traj;
}
}  // namespace locus::test
