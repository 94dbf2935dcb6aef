#pragma once
#include <locus/common/PointCloud.h>

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <unordered_map>

namespace locus
{
struct WholeRunMapParams
{
    /// Edge of the voxels that thin the map (m): one point per voxel.
    double resolution = 0.2;
    /// Memory bound: when a keyframe would take the map past this many points, the voxel edge
    /// doubles and the map is thinned again (as often as needed).
    std::size_t max_points = 4'000'000;
    /// Throws locus::Error naming the bad field.
    void validate() const;
};

/// The whole run's map (not the sliding local map the registration uses): keyframe clouds placed
/// at their poses and accumulated on a voxel grid that keeps the first point (and its normal) to
/// reach each voxel. Memory is bounded by the explored volume / resolution^3 and, hard, by
/// max_points (the grid coarsens instead of growing past it). Not thread-safe.
class WholeRunMap
{
   public:
    explicit WholeRunMap(const WholeRunMapParams& params);

    /// Adds a body-frame cloud placed at T_world_body.
    void insert(const PointCloud& body, const Eigen::Isometry3d& T_world_body);

    /// The map's points in the world frame (normals if the inserted clouds had them).
    const PointCloud& points() const { return points_; }
    std::size_t size() const { return points_.size(); }
    /// The voxel edge in use now (params.resolution * 2^coarsenings()).
    double resolution() const { return resolution_; }
    std::size_t coarsenings() const { return coarsenings_; }

   private:
    struct Key
    {
        std::int32_t x, y, z;
        bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
    };
    struct KeyHash
    {
        std::size_t operator()(const Key& k) const
        {
            // The spatial hash of Teschner et al. (2003): three large primes.
            return std::size_t(k.x) * 73856093u ^ std::size_t(k.y) * 19349663u ^
                   std::size_t(k.z) * 83492791u;
        }
    };
    Key keyOf(float x, float y, float z) const;
    /// Keeps the first point of `candidates` in each voxel that is still empty.
    void addThinned(const PointCloud& candidates);
    /// Doubles the voxel edge and thins the map again.
    void coarsen();

    WholeRunMapParams params_;
    double resolution_;
    std::size_t coarsenings_ = 0;
    std::unordered_map<Key, std::uint32_t, KeyHash> voxels_;  ///< voxel -> index into points_
    PointCloud points_;
    PointCloud world_;  ///< reused buffer: the keyframe in the world frame
};

}  // namespace locus
