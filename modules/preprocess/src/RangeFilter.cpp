#include <locus/common/Error.h>
#include <locus/preprocess/RangeFilter.h>

#include <cmath>
#include <string>

namespace locus
{
RangeFilter::RangeFilter(const RangeFilterParams& params) : params_(params)
{
    if (!std::isfinite(params.min_range) || params.min_range < 0)
        throw Error("RangeFilter: min_range must be a finite value >= 0, got " +
                    std::to_string(params.min_range));
    if (std::isnan(params.max_range) || params.max_range <= params.min_range)
        throw Error("RangeFilter: max_range must be > min_range (" +
                    std::to_string(params.min_range) + "), got " +
                    std::to_string(params.max_range));
}

std::size_t RangeFilter::filter(PointCloud& cloud)
{
    cloud.checkConsistent();
    droppedInvalid_ = droppedNear_ = droppedFar_ = 0;
    const double min2 = params_.min_range * params_.min_range;
    const double max2 = params_.max_range * params_.max_range;
    const bool withI = cloud.hasIntensity(), withT = cloud.hasTime(), withN = cloud.hasNormals(),
               withV = cloud.hasTilt(), withS = cloud.hasSupport();
    const std::size_t n = cloud.size();
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; i++)
    {
        const float px = cloud.x[i], py = cloud.y[i], pz = cloud.z[i];
        if (!std::isfinite(px) || !std::isfinite(py) || !std::isfinite(pz))
        {
            droppedInvalid_++;
            continue;
        }
        // Squared range in double: exact for float inputs, no sqrt needed.
        const double r2 = double(px) * px + double(py) * py + double(pz) * pz;
        if (r2 < min2)
        {
            droppedNear_++;
            continue;
        }
        if (r2 > max2)
        {
            droppedFar_++;
            continue;
        }
        if (kept != i)
        {
            cloud.x[kept] = px;
            cloud.y[kept] = py;
            cloud.z[kept] = pz;
            if (withI) cloud.intensity[kept] = cloud.intensity[i];
            if (withT) cloud.time[kept] = cloud.time[i];
            if (withN)
            {
                cloud.nx[kept] = cloud.nx[i];
                cloud.ny[kept] = cloud.ny[i];
                cloud.nz[kept] = cloud.nz[i];
                if (withV) cloud.tilt[kept] = cloud.tilt[i];
                if (withS) cloud.support[kept] = cloud.support[i];
            }
        }
        kept++;
    }
    cloud.resize(kept);
    return kept;
}

}  // namespace locus
