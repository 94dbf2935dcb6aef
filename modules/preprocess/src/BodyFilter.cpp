#include <locus/common/Error.h>
#include <locus/preprocess/BodyFilter.h>

#include <cmath>

namespace locus
{
BodyFilter::BodyFilter(const BodyFilterParams& p) : p_(p)
{
    if (p.minX > p.maxX || p.minY > p.maxY || p.minZ > p.maxZ)
        throw Error("BodyFilter: box min must be <= max on every axis");
}

std::size_t BodyFilter::filter(PointCloud& c) const
{
    if (!p_.enabled) return 0;
    const float cy = float(std::cos(p_.yaw)), sy = float(std::sin(p_.yaw));
    const bool withN = c.hasNormals(), withV = c.hasTilt(), withS = c.hasSupport(),
               withI = c.hasIntensity(), withT = c.hasTime();
    std::size_t w = 0;
    const std::size_t n = c.size();
    for (std::size_t i = 0; i < n; i++)
    {
        // body -> box frame: rotate by -yaw about z
        const float bx = cy * c.x[i] + sy * c.y[i];
        const float by = -sy * c.x[i] + cy * c.y[i];
        const float bz = c.z[i];
        const bool inside = bx >= p_.minX && bx <= p_.maxX && by >= p_.minY && by <= p_.maxY &&
                            bz >= p_.minZ && bz <= p_.maxZ;
        if (inside) continue;
        c.x[w] = c.x[i];
        c.y[w] = c.y[i];
        c.z[w] = c.z[i];
        if (withN)
        {
            c.nx[w] = c.nx[i];
            c.ny[w] = c.ny[i];
            c.nz[w] = c.nz[i];
            if (withV) c.tilt[w] = c.tilt[i];
            if (withS) c.support[w] = c.support[i];
        }
        if (withI) c.intensity[w] = c.intensity[i];
        if (withT) c.time[w] = c.time[i];
        w++;
    }
    c.resize(w);
    return n - w;
}

}  // namespace locus
