#pragma once
#include <locus/maps/LocalMap.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <memory>
#include <vector>

namespace locus
{
/// One search result: a map point, its normal (as inserted) and its squared distance to the query.
struct MapNeighbor
{
    Eigen::Vector3f point = Eigen::Vector3f::Zero();
    Eigen::Vector3f normal = Eigen::Vector3f::Zero();
    float dist2 = 0;
};

/// What tests and benchmarks need beyond the pipeline's LocalMap: exact searches, removal of
/// regions and introspection of the window and the index. The same threading rules as LocalMap
/// (searches are queries, removals are modifications). Not owned through this interface: a map
/// that has it is an InspectableMap.
class MapInspection
{
   public:
    /// The k nearest map points to `query` (exact), sorted by increasing distance; returns how many
    /// were found (< k only when the map holds fewer points). `out` is resized, its capacity
    /// reused.
    virtual std::size_t knn(const Eigen::Vector3f& query, std::size_t k,
                            std::vector<MapNeighbor>& out) const = 0;
    /// All map points at distance < radius from `query` (exact), sorted by increasing distance.
    virtual std::size_t radiusSearch(const Eigen::Vector3f& query, float radius,
                                     std::vector<MapNeighbor>& out) const = 0;
    /// Removes the map points inside the closed box (DoubleBufferedMap: effective at the next
    /// rebuild, which this call starts).
    virtual void removeBox(const Eigen::AlignedBox3d& box) = 0;
    /// Removes the map points at distance <= radius from `center`.
    virtual void removeRadius(const Eigen::Vector3d& center, double radius) = 0;
    /// Centre of the current window.
    virtual Eigen::Vector3d windowCenter() const = 0;
    /// Number of index (re)builds so far: snapshots for double_buffered, partial subtree rebuilds
    /// for ikd_tree, 0 for voxel_hash (its index is never rebuilt).
    virtual std::size_t rebuilds() const = 0;
    /// The LocalMapParams::type that names this map.
    virtual const char* typeName() const = 0;

   protected:
    ~MapInspection() = default;
};

/// A local map together with its inspection interface (what makeInspectableMap returns).
class InspectableMap : public LocalMap, public MapInspection
{
};

/// Creates the map named by params.type, as makeLocalMap does (same validation, same map).
std::unique_ptr<InspectableMap> makeInspectableMap(const LocalMapParams& params);

}  // namespace locus
