#pragma once
// Validation of clouds handed to a map (private header).
#include <locus/common/Error.h>
#include <locus/common/PointCloud.h>

#include <limits>
#include <string>

namespace locus::detail
{
/// Throws locus::Error unless x, y, z, nx, ny, nz all have the same size (maps store normals).
inline void requireNormals(const PointCloud& c, const char* who)
{
    c.checkConsistent();
    const std::size_t n = c.size();
    if (c.nx.size() != n || c.ny.size() != n || c.nz.size() != n)
        throw Error(std::string(who) + ": the cloud has no normals (nx/ny/nz must have " +
                    std::to_string(n) + " elements each)");
}

/// Appends point i's normal tilt to `out`, whose coordinates already hold that point: a map keeps
/// a tilt channel only once a cloud with tilts came in (earlier points then get 0, exact), and
/// points of clouds without tilts get 0.
inline void appendTilt(PointCloud& out, const PointCloud& in, std::size_t i)
{
    if (in.hasTilt())
    {
        out.tilt.resize(out.x.size() - 1, 0.0f);
        out.tilt.push_back(in.tilt[i]);
    }
    else if (!out.tilt.empty())
        out.tilt.push_back(0.0f);
}
/// The same for the normal's support radius (PointCloud::support): +inf, unknown, for points of
/// clouds without one.
inline void appendSupport(PointCloud& out, const PointCloud& in, std::size_t i)
{
    constexpr float kUnknown = std::numeric_limits<float>::infinity();
    if (in.hasSupport())
    {
        out.support.resize(out.x.size() - 1, kUnknown);
        out.support.push_back(in.support[i]);
    }
    else if (!out.support.empty())
        out.support.push_back(kUnknown);
}
}  // namespace locus::detail
