#include <locus/io/PointsMapConversion.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/maps/CSimplePointsMap.h>

namespace locus
{
mrpt::maps::CPointsMap::Ptr toPointsMap(const PointCloud& cloud)
{
    cloud.checkConsistent();
    const std::size_t n = cloud.size();
    if (cloud.hasIntensity())
    {
        auto m = mrpt::maps::CPointsMapXYZI::Create();
        m->resize(n);
        for (std::size_t i = 0; i < n; i++)
        {
            m->setPointFast(i, cloud.x[i], cloud.y[i], cloud.z[i]);
            m->setPointColor_fast(i, cloud.intensity[i], 0, 0);  // sets the intensity only
        }
        m->mark_as_modified();
        return m;
    }
    auto m = mrpt::maps::CSimplePointsMap::Create();
    m->resize(n);
    for (std::size_t i = 0; i < n; i++) m->setPointFast(i, cloud.x[i], cloud.y[i], cloud.z[i]);
    m->mark_as_modified();
    return m;
}

void fromPointsMap(const mrpt::maps::CPointsMap& map, PointCloud& out)
{
    out.clear();
    const auto& xs = map.getPointsBufferRef_x();
    const auto& ys = map.getPointsBufferRef_y();
    const auto& zs = map.getPointsBufferRef_z();
    out.x.assign(xs.begin(), xs.end());
    out.y.assign(ys.begin(), ys.end());
    out.z.assign(zs.begin(), zs.end());
    if (const auto* xyzi = dynamic_cast<const mrpt::maps::CPointsMapXYZI*>(&map))
    {
        const auto& is = xyzi->getPointsBufferRef_intensity();
        if (is.size() == xs.size()) out.intensity.assign(is.begin(), is.end());
    }
}

}  // namespace locus
