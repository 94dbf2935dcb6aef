#pragma once
// Re-assembling a point map from a rawlog's scans placed along a trajectory (e.g. the TUM output
// of locus-odometry), voxel-decimated so long runs stay bounded.
#include <locus/common/PointCloud.h>
#include <locus/common/Trajectory.h>

#include <cstddef>
#include <string>

namespace locus
{
struct MapAssemblyOptions
{
    /// A scan is placed with the trajectory pose nearest to its timestamp, if within maxDt (s).
    double maxDt = 0.05;
    std::size_t scanStep = 1;  ///< use every scanStep-th scan
    std::size_t maxScans = 0;  ///< stop after this many scans read (0: all)
    /// Keep one point per voxel of this size (m); 0 keeps every point.
    double voxel = 0.1;
    /// Ignore points closer / farther than this to the sensor (m); maxRange 0 = no limit.
    double minRange = 0.0, maxRange = 0.0;
};

struct MapAssemblyStats
{
    std::size_t scansRead = 0;         ///< point-cloud observations seen
    std::size_t scansUsed = 0;         ///< placed into the map
    std::size_t scansWithoutPose = 0;  ///< no trajectory pose within maxDt
    std::size_t pointsIn = 0;          ///< points of the used scans
    std::size_t pointsOut = 0;         ///< map points after decimation
};

/// World points = T_world_body(t_scan) * sensorPose * p_sensor, with intensity when every used
/// scan has it. Throws locus::Error for a bad rawlog (RawlogReader errors), an empty trajectory,
/// invalid options, or when no scan matched a pose (the message gives both time ranges).
PointCloud assembleMapFromRawlog(const std::string& rawlogPath, const Trajectory& trajectory,
                                 const MapAssemblyOptions& opt = {},
                                 MapAssemblyStats* stats = nullptr);

}  // namespace locus
