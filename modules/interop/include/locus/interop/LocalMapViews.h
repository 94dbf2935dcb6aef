#pragma once
// The odometry's sliding local map as MRPT objects, on request (each call copies the map).
#include <locus/maps/LocalMap.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/opengl/CPointCloudColoured.h>

namespace locus
{
/// A snapshot of the local map (world frame) as an MRPT points map: any MRPT algorithm that takes
/// a CPointsMap / CMetricMap (CICP, insertion into other maps, saveToPlyFile, ...) can use it.
mrpt::maps::CSimplePointsMap::Ptr localMapAsPointsMap(LocalMap& map);

/// The local map as an mrpt::opengl point cloud coloured by height (blue low .. yellow high),
/// ready to insert into a COpenGLScene / CDisplayWindow3D.
mrpt::opengl::CPointCloudColoured::Ptr localMapAsGlObject(LocalMap& map, float pointSize = 2.0f);

}  // namespace locus
