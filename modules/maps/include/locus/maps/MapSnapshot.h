#pragma once
#include <locus/common/KdTree.h>
#include <locus/common/PointCloud.h>
#include <locus/maps/MapInspection.h>
#include <locus/registration/RegistrationTarget.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace locus
{
/// An immutable, indexed set of map points with normals (one buffer of the double-buffered map):
/// what registration queries. Its own nanoflann k-d tree (so that the index memory is known
/// exactly). All queries are const and thread-safe.
class MapSnapshot final : public RegistrationTarget, public NeighbourSearch
{
   public:
    /// Before the snapshot is served (immutable from then on): may change the normals (tilts,
    /// radii) of its cloud, never the points, using the snapshot's own tree for neighbours.
    using Finish = std::function<void(PointCloud& cloud, const MapSnapshot& search)>;

    /// Takes the cloud (moved in; it must have normals or be empty) and builds its k-d tree with
    /// at most `leafMaxSize` points per leaf; then calls `finish` when given.
    explicit MapSnapshot(PointCloud&& cloud, std::size_t leafMaxSize = 10,
                         const Finish& finish = {});
    ~MapSnapshot() override;
    MapSnapshot(const MapSnapshot&) = delete;
    MapSnapshot& operator=(const MapSnapshot&) = delete;

    std::size_t size() const override { return cloud_.size(); }
    /// Nearest point with squared distance <= maxDist2.
    bool nearest(const float* q, float maxDist2, std::uint32_t& idx, float& dist2) const override;
    Eigen::Vector3d point(std::uint32_t i) const override { return cloud_.pointd(i); }
    Eigen::Vector3d normal(std::uint32_t i) const override { return cloud_.normald(i); }
    double normalTilt(std::uint32_t i) const override
    {
        return cloud_.hasTilt() ? double(cloud_.tilt[i]) : 0.0;
    }

    /// k nearest (sorted by distance) into out.
    std::size_t knn(const float* q, std::size_t k, std::vector<MapNeighbor>& out) const;
    /// NeighbourSearch: k nearest (sorted by distance) as indices into cloud().
    std::size_t knn(const float* q, std::size_t k, std::uint32_t* idx, float* dist2) const override;
    /// The same given a bound above the k-th squared distance (KnnChain).
    std::size_t knn(const float* q, std::size_t k, float bound2, std::uint32_t* idx,
                    float* dist2) const override;
    const PointCloud* searchedCloud() const override { return &cloud_; }
    /// All points at squared distance < radius^2 (sorted by distance) into out.
    std::size_t radius(const float* q, float radius, std::vector<MapNeighbor>& out) const;

    const PointCloud& cloud() const { return cloud_; }
    const PointCloud* pointCloud() const override { return &cloud_; }
    /// Heap bytes: point/normal capacities plus the k-d tree (its index array and node pool).
    MapMemory memory() const;

   private:
    struct Adaptor
    {
        const PointCloud* cloud = nullptr;
        std::size_t kdtree_get_point_count() const { return cloud->size(); }
        float kdtree_get_pt(std::size_t i, std::size_t dim) const
        {
            return dim == 0 ? cloud->x[i] : (dim == 1 ? cloud->y[i] : cloud->z[i]);
        }
        template <class BBOX>
        bool kdtree_get_bbox(BBOX&) const
        {
            return false;
        }
    };
    struct Index;

    PointCloud cloud_;
    Adaptor adaptor_;
    std::unique_ptr<Index> index_;
    std::size_t indexBytes_ = 0;
};

}  // namespace locus
