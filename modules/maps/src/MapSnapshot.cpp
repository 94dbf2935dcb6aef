#include <locus/maps/MapSnapshot.h>

namespace locus
{
MapSnapshot::MapSnapshot(PointCloud&& cloud) : cloud_(std::move(cloud))
{
    tree_.build(&cloud_);
}

std::size_t MapSnapshot::memoryBytes() const
{
    std::size_t b = 0;
    for (const auto* v : {&cloud_.x, &cloud_.y, &cloud_.z, &cloud_.nx, &cloud_.ny, &cloud_.nz,
                          &cloud_.intensity, &cloud_.time})
        b += v->capacity() * sizeof(float);
    // nanoflann: one index per point plus about one node (~48 B) per leaf of <= 10 points, two
    // per leaf counting internal nodes.
    b += cloud_.size() * sizeof(std::uint32_t) + (cloud_.size() / 5 + 1) * 48;
    return b;
}

}  // namespace locus
