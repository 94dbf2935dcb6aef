#pragma once
// The map output of a batch run, written atomically (an interrupted run leaves no half-written
// map). Trajectory and stats are appended and flushed per scan (TumWriter, StatsCsvWriter).
#include <locus/common/PointCloud.h>

#include <string>

namespace locus
{
/// Binary little-endian PLY with x y z nx ny nz (float32), written to PATH.tmp then renamed.
void writePlyWithNormals(const std::string& path, const PointCloud& cloud);

}  // namespace locus
