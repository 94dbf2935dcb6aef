#pragma once
#include <locus/common/PointCloud.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <nanoflann.hpp>
#include <utility>
#include <vector>

namespace locus
{
/// nanoflann result set for the single nearest neighbour within a squared distance: the bound
/// prunes the search from the first node on (nanoflann's KNNResultSet(1) starts unbounded and only
/// tightens after its first hit), so queries far from every point end early. Same answer as a
/// 1-NN search followed by the distance check (ties: the first point found, as KNNResultSet).
class NearestWithinResultSet
{
   public:
    using DistanceType = float;
    using IndexType = std::uint32_t;
    /// Points at squared distance <= maxDist2 are accepted.
    explicit NearestWithinResultSet(float maxDist2)
        : bound_(std::nextafter(maxDist2, std::numeric_limits<float>::infinity()))
    {
    }
    std::size_t size() const { return found_ ? 1 : 0; }
    bool full() const { return true; }
    float worstDist() const { return bound_; }
    bool addPoint(float d2, std::uint32_t i)
    {
        if (d2 < bound_)
        {
            bound_ = d2;
            idx_ = i;
            found_ = true;
        }
        return true;
    }
    bool found() const { return found_; }
    std::uint32_t index() const { return idx_; }
    float dist2() const { return bound_; }

   private:
    float bound_;
    std::uint32_t idx_ = 0;
    bool found_ = false;
};

/// k-nearest-neighbour queries over the points of one PointCloud, whatever index serves them (a
/// KdTree, a map snapshot's own tree): what NormalEstimator::refine needs.
class NeighbourSearch
{
   public:
    virtual ~NeighbourSearch() = default;
    /// The cloud whose points are searched (indices refer to it).
    virtual const PointCloud* searchedCloud() const = 0;
    /// The k nearest points of `query`, sorted by distance, into idx / dist2 (capacity k);
    /// returns how many were found (<= k).
    virtual std::size_t knn(const float* query, std::size_t k, std::uint32_t* idx,
                            float* dist2) const = 0;
};

/// nanoflann (1.4 API) k-d tree over the x/y/z arrays of a PointCloud. The cloud must outlive the
/// tree and must not change size without rebuild(). Queries are const and thread-safe.
class KdTree
{
   public:
    KdTree() = default;
    explicit KdTree(const PointCloud* cloud, std::size_t leafMaxSize = 20)
    {
        build(cloud, leafMaxSize);
    }

    /// (Re)builds the index over `cloud` (O(N log N)).
    void build(const PointCloud* cloud, std::size_t leafMaxSize = 20)
    {
        adaptor_.cloud = cloud;
        index_ = std::make_unique<Index>(3, adaptor_,
                                         nanoflann::KDTreeSingleIndexAdaptorParams(leafMaxSize));
    }
    bool valid() const { return index_ && adaptor_.cloud && adaptor_.cloud->size() > 0; }
    const PointCloud* cloud() const { return adaptor_.cloud; }

    /// k nearest neighbours: fills idx/dist2 (capacity k), returns how many were found (<= k).
    std::size_t knn(const float* query, std::size_t k, std::uint32_t* idx, float* dist2) const
    {
        if (!valid()) return 0;
        nanoflann::KNNResultSet<float, std::uint32_t> rs(k);
        rs.init(idx, dist2);
        index_->findNeighbors(rs, query, nanoflann::SearchParams());
        return rs.size();
    }

    /// Nearest neighbour within sqrt(maxDist2); returns false if none.
    bool nearest(const float* query, float maxDist2, std::uint32_t& idx, float& dist2) const
    {
        if (!valid()) return false;
        NearestWithinResultSet rs(maxDist2);
        index_->findNeighbors(rs, query, nanoflann::SearchParams());
        if (!rs.found()) return false;
        idx = rs.index();
        dist2 = rs.dist2();
        return true;
    }

    /// All points within `radius` (sorted by distance), as (index, squared distance) pairs.
    std::size_t radius(const float* query, float radius,
                       std::vector<std::pair<std::uint32_t, float>>& out) const
    {
        out.clear();
        if (!valid()) return 0;
        nanoflann::SearchParams sp;
        sp.sorted = true;
        return index_->radiusSearch(query, radius * radius, out, sp);
    }

   private:
    struct Adaptor
    {
        const PointCloud* cloud = nullptr;
        std::size_t kdtree_get_point_count() const { return cloud ? cloud->size() : 0; }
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
    using Index = nanoflann::KDTreeSingleIndexAdaptor<
        nanoflann::L2_Simple_Adaptor<float, Adaptor, float, std::uint32_t>, Adaptor, 3,
        std::uint32_t>;

    Adaptor adaptor_;
    std::unique_ptr<Index> index_;
};

}  // namespace locus
