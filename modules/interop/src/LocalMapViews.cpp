#include <locus/interop/LocalMapViews.h>
#include <locus/io/PointsMapConversion.h>

#include <algorithm>
#include <limits>

namespace locus
{
mrpt::maps::CSimplePointsMap::Ptr localMapAsPointsMap(LocalMap& map)
{
    PointCloud c;
    map.exportPoints(c);
    auto out = mrpt::maps::CSimplePointsMap::Create();
    out->resize(c.size());
    for (std::size_t i = 0; i < c.size(); i++) out->setPointFast(i, c.x[i], c.y[i], c.z[i]);
    out->mark_as_modified();
    return out;
}

mrpt::opengl::CPointCloudColoured::Ptr localMapAsGlObject(LocalMap& map, float pointSize)
{
    PointCloud c;
    map.exportPoints(c);
    float zmin = std::numeric_limits<float>::max(), zmax = std::numeric_limits<float>::lowest();
    for (const float z : c.z)
    {
        zmin = std::min(zmin, z);
        zmax = std::max(zmax, z);
    }
    const float span = zmax > zmin ? zmax - zmin : 1.0f;
    auto gl = mrpt::opengl::CPointCloudColoured::Create();
    gl->reserve(c.size());
    for (std::size_t i = 0; i < c.size(); i++)
    {
        const float u = (c.z[i] - zmin) / span;  // blue -> yellow
        gl->push_back(c.x[i], c.y[i], c.z[i], u, u, 1.0f - u);
    }
    gl->setPointSize(pointSize);
    return gl;
}

}  // namespace locus
