#pragma once
// Helpers shared by the simulation tests.
#include <locus/common/PointCloud.h>
#include <locus/common/Trajectory.h>
#include <locus/simulation/Simulator.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/system/datetime.h>

#include <cstdio>
#include <string>
#include <vector>

namespace locus::test
{
/// Decodes a simulated velodyne observation with MRPT (points in the sensor frame, time in s
/// after the observation timestamp).
inline PointCloud decodeVelodyne(const mrpt::obs::CObservationVelodyneScan& in)
{
    mrpt::obs::CObservationVelodyneScan v = in;
    mrpt::obs::CObservationVelodyneScan::TGeneratePointCloudParameters gp;
    gp.generatePerPointTimestamp = true;
    v.generatePointCloud(gp);
    PointCloud out;
    const auto& pc = v.point_cloud;
    for (std::size_t i = 0; i < pc.size(); i++)
    {
        out.push_back(pc.x[i], pc.y[i], pc.z[i]);
        out.intensity.push_back(pc.intensity[i]);
        out.time.push_back(
            static_cast<float>(mrpt::system::timeDifference(v.timestamp, pc.timestamp[i])));
    }
    return out;
}

/// A whole (short) run kept in memory.
struct MemoryRun
{
    std::vector<mrpt::obs::CObservation::Ptr> observations;
    Trajectory groundTruth;
    simulation::Simulator::Stats stats;
};
inline MemoryRun runInMemory(simulation::Simulator& sim)
{
    MemoryRun r;
    r.stats = sim.run([&](const mrpt::obs::CObservation::Ptr& o) { r.observations.push_back(o); },
                      [&](const StampedPose& p) { r.groundTruth.push_back(p); });
    return r;
}

struct CommandResult
{
    int exitCode = -1;
    std::string output;  // stdout + stderr
};
inline CommandResult runCommand(const std::string& cmd)
{
    CommandResult r;
    std::FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return r;
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
    const int status = pclose(p);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}
}  // namespace locus::test
