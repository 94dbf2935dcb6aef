#pragma once
// Outputs of a batch run, written so that an interrupted run keeps everything up to the last scan:
// trajectory and stats are appended and flushed per scan; the map is written atomically.
#include <locus/common/PointCloud.h>
#include <locus/common/Trajectory.h>
#include <locus/odometry/LidarOdometry.h>

#include <cstdio>
#include <memory>
#include <string>

namespace locus
{
/// Per-scan stats CSV (header + one flushed row per scan).
class StatsCsvWriter
{
   public:
    explicit StatsCsvWriter(const std::string& path);
    ~StatsCsvWriter();
    void write(const ScanStats& s);

   private:
    std::string path_;
    std::FILE* f_ = nullptr;
};

/// Binary little-endian PLY with x y z nx ny nz (float32), written to PATH.tmp then renamed.
void writePlyWithNormals(const std::string& path, const PointCloud& cloud);

}  // namespace locus
