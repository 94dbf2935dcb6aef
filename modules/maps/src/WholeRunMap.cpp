#include <locus/common/Error.h>
#include <locus/maps/WholeRunMap.h>

#include <cmath>
#include <limits>

namespace locus
{
void WholeRunMapParams::validate() const
{
    if (!(resolution > 0) || !std::isfinite(resolution))
        throw Error("whole-run map: resolution must be > 0 (got " + std::to_string(resolution) +
                    ")");
    if (max_points < 1000)
        throw Error("whole-run map: max_points must be >= 1000 (got " + std::to_string(max_points) +
                    ")");
}

WholeRunMap::WholeRunMap(const WholeRunMapParams& params)
    : params_(params), resolution_(params.resolution)
{
    params_.validate();
}

WholeRunMap::Key WholeRunMap::keyOf(float x, float y, float z) const
{
    // Coordinates beyond +-2^31 voxels saturate (a bounded map, never undefined behaviour).
    const auto cell = [this](float v)
    {
        const double c = std::floor(double(v) / resolution_);
        constexpr double lo = std::numeric_limits<std::int32_t>::min();
        constexpr double hi = std::numeric_limits<std::int32_t>::max();
        return static_cast<std::int32_t>(c < lo ? lo : c > hi ? hi : c);
    };
    return {cell(x), cell(y), cell(z)};
}

void WholeRunMap::addThinned(const PointCloud& c)
{
    const bool normals = c.hasNormals() && (points_.empty() || points_.hasNormals());
    for (std::size_t i = 0; i < c.size(); i++)
    {
        if (!std::isfinite(c.x[i]) || !std::isfinite(c.y[i]) || !std::isfinite(c.z[i])) continue;
        const auto [it, fresh] = voxels_.try_emplace(keyOf(c.x[i], c.y[i], c.z[i]),
                                                     static_cast<std::uint32_t>(points_.size()));
        if (!fresh) continue;
        points_.push_back(c.x[i], c.y[i], c.z[i]);
        if (normals)
        {
            points_.nx.push_back(c.nx[i]);
            points_.ny.push_back(c.ny[i]);
            points_.nz.push_back(c.nz[i]);
        }
    }
    if (!normals)  // normals for all points or none (a cloud without them drops them all)
    {
        points_.nx.clear();
        points_.ny.clear();
        points_.nz.clear();
    }
}

void WholeRunMap::coarsen()
{
    PointCloud old;
    std::swap(old, points_);
    voxels_.clear();
    resolution_ *= 2;
    coarsenings_++;
    addThinned(old);
}

void WholeRunMap::insert(const PointCloud& body, const Eigen::Isometry3d& T_world_body)
{
    transformCloud(body, T_world_body.rotation(), T_world_body.translation(), world_);
    addThinned(world_);
    // A map past its bound is thinned on a coarser grid until it fits (each doubling of the
    // edge divides a surface's point count by about 4).
    while (points_.size() > params_.max_points) coarsen();
}

}  // namespace locus
