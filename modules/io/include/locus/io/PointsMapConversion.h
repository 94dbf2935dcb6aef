#pragma once
// Conversions between locus::PointCloud and MRPT points maps.
#include <locus/common/PointCloud.h>
#include <mrpt/maps/CPointsMap.h>

namespace locus
{
/// A new MRPT map holding the cloud's points: mrpt::maps::CPointsMapXYZI when the cloud has
/// intensity, else mrpt::maps::CSimplePointsMap. Normals and per-point time are not carried
/// (MRPT 2.5 points maps have no such fields).
mrpt::maps::CPointsMap::Ptr toPointsMap(const PointCloud& cloud);

/// Replaces `out` with the map's points (x, y, z, plus intensity when `map` is a CPointsMapXYZI);
/// reuses the buffers of `out`.
void fromPointsMap(const mrpt::maps::CPointsMap& map, PointCloud& out);

}  // namespace locus
