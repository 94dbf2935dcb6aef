#pragma once
// Conversions between locus::PointCloud and MRPT points maps.
#include <locus/common/PointCloud.h>
#include <mrpt/maps/CPointsMap.h>

#include <string>

namespace locus
{
/// A new MRPT map holding the cloud's points: mrpt::maps::CPointsMapXYZI when the cloud has
/// intensity, else mrpt::maps::CSimplePointsMap. Normals and per-point time are not carried
/// (MRPT 2.5 points maps have no such fields).
mrpt::maps::CPointsMap::Ptr toPointsMap(const PointCloud& cloud);

/// Replaces `out` with the map's points (x, y, z, plus intensity when `map` is a CPointsMapXYZI);
/// reuses the buffers of `out`.
void fromPointsMap(const mrpt::maps::CPointsMap& map, PointCloud& out);

/// Writes the cloud as MRPT's serialized points map (.mm: a gzip-compressed archive holding one
/// CSimplePointsMap, or CPointsMapXYZI with intensity), to PATH.tmp then renamed. Read it with
/// loadPointsMapFile or, in any MRPT program, `archiveFrom(CFileGZInputStream(path)) >> map`.
/// Throws locus::Error naming the file.
void savePointsMapFile(const std::string& path, const PointCloud& cloud);
/// Reads a .mm written by savePointsMapFile (any serialized CPointsMap). Throws locus::Error
/// naming the file when it is missing, truncated or holds another object.
PointCloud loadPointsMapFile(const std::string& path);

}  // namespace locus
