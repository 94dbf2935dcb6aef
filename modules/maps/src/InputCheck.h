#pragma once
// Validation of clouds handed to a map (private header).
#include <locus/common/Error.h>
#include <locus/common/PointCloud.h>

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
}  // namespace locus::detail
