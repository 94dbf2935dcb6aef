#pragma once
#include <locus/common/Error.h>
#include <locus/common/PointCloud.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <nanoflann.hpp>
#include <string>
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

/// nanoflann result set for the k nearest neighbours when an upper bound on the k-th squared
/// distance is known before the search (KnnChain): nodes and points beyond it are pruned from the
/// first node on, where nanoflann's KNNResultSet starts unbounded. When the bound exceeds the k-th
/// nearest squared distance the answer is KNNResultSet's exactly, order of ties included: every
/// point of that answer is closer than both bounds, so it is met and inserted as there; only
/// points that would have been pushed out later are skipped. With a bound that is too small it
/// returns fewer than k points (the k nearest of those inside it).
class BoundedKnnResultSet
{
   public:
    using DistanceType = float;
    using IndexType = std::uint32_t;
    BoundedKnnResultSet(std::size_t k, std::uint32_t* idx, float* dist2, float bound2)
        : idx_(idx), d2_(dist2), k_(k)
    {
        if (k_ > 0) d2_[k_ - 1] = bound2;
    }
    std::size_t size() const { return n_; }
    bool full() const { return n_ == k_; }
    float worstDist() const { return d2_[k_ - 1]; }
    bool addPoint(float d2, std::uint32_t i)
    {
        // Insertion from the back; equal distances keep their arrival order (as KNNResultSet).
        std::size_t j = n_;
        for (; j > 0 && d2_[j - 1] > d2; --j)
        {
            if (j < k_)
            {
                d2_[j] = d2_[j - 1];
                idx_[j] = idx_[j - 1];
            }
        }
        if (j < k_)
        {
            d2_[j] = d2;
            idx_[j] = i;
        }
        if (n_ < k_) n_++;
        return true;
    }

   private:
    std::uint32_t* idx_;
    float* d2_;
    std::size_t k_;
    std::size_t n_ = 0;
};

/// Upper bound on a query's k-th neighbour distance from the previous query's (triangle
/// inequality: the previous query's k neighbours lie within |q - p| + r_p of q), for queries
/// made one after another near each other (a tree's leaf order, a map's voxel order). The bound
/// is widened by 1e-4 relative (far above float rounding), so BoundedKnnResultSet answers exactly
/// as an unbounded search.
class KnnChain
{
   public:
    /// Squared bound for query q (+inf before the first full answer).
    float bound2(const float* q) const
    {
        if (!valid_) return std::numeric_limits<float>::infinity();
        const double dx = double(q[0]) - p_[0], dy = double(q[1]) - p_[1],
                     dz = double(q[2]) - p_[2];
        const double r = std::sqrt(dx * dx + dy * dy + dz * dz) + r_;
        return std::nextafter(float(r * r * (1.0 + 1e-4)), std::numeric_limits<float>::infinity());
    }
    /// The answer to query q: `found` of k neighbours, squared distances ascending.
    void record(const float* q, std::size_t found, std::size_t k, const float* dist2)
    {
        valid_ = k > 0 && found == k;
        if (!valid_) return;
        p_[0] = q[0];
        p_[1] = q[1];
        p_[2] = q[2];
        r_ = std::sqrt(double(dist2[k - 1]));
    }

   private:
    double p_[3] = {0, 0, 0};
    double r_ = 0;
    bool valid_ = false;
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
    /// The same answer given a bound above the k-th squared distance (KnnChain); an index that
    /// cannot use it searches unbounded.
    virtual std::size_t knn(const float* query, std::size_t k, float bound2, std::uint32_t* idx,
                            float* dist2) const
    {
        (void)bound2;
        return knn(query, k, idx, dist2);
    }
};

/// nanoflann (1.4 API) k-d tree over the x/y/z arrays of a PointCloud. The cloud must outlive the
/// tree and must not change size without rebuild(). Queries are const and thread-safe. Movable:
/// the index refers to an adaptor on the heap, which a move carries along.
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
        if (!adaptor_) adaptor_ = std::make_unique<Adaptor>();
        adaptor_->cloud = cloud;
        index_ = std::make_unique<Index>(3, *adaptor_,
                                         nanoflann::KDTreeSingleIndexAdaptorParams(leafMaxSize));
    }
    /// Points the built index at `cloud`, which must hold exactly the points the tree was built
    /// over, in the same order (the same cloud after a swap or a move): no rebuild. The caller
    /// vouches for the points; a different point count throws.
    void rebind(const PointCloud* cloud)
    {
        const std::size_t n = cloud ? cloud->size() : 0;
        if (!index_ || n != indexedPoints())
            throw Error("KdTree::rebind: the tree indexes " + std::to_string(indexedPoints()) +
                        " points, the cloud has " + std::to_string(n));
        adaptor_->cloud = cloud;
    }
    bool valid() const { return index_ && adaptor_->cloud && adaptor_->cloud->size() > 0; }
    const PointCloud* cloud() const { return adaptor_ ? adaptor_->cloud : nullptr; }
    /// Points indexed (0 when never built).
    std::size_t indexedPoints() const { return index_ ? index_->vAcc.size() : 0; }

    /// k nearest neighbours: fills idx/dist2 (capacity k), returns how many were found (<= k).
    /// (An unbounded BoundedKnnResultSet: nanoflann's KNNResultSet answer, ties included.)
    std::size_t knn(const float* query, std::size_t k, std::uint32_t* idx, float* dist2) const
    {
        return knn(query, k, std::numeric_limits<float>::infinity(), idx, dist2);
    }

    /// The same with a bound above the k-th squared distance (BoundedKnnResultSet, KnnChain).
    std::size_t knn(const float* query, std::size_t k, float bound2, std::uint32_t* idx,
                    float* dist2) const
    {
        if (!valid() || k == 0) return 0;
        BoundedKnnResultSet rs(k, idx, dist2, bound2);
        index_->findNeighbors(rs, query, nanoflann::SearchParams());
        return rs.size();
    }

    /// The cloud's points in the tree's leaf order (neighbours in space mostly next to each
    /// other): an order for queries over the tree's own points that keeps a KnnChain's bounds
    /// tight.
    const std::vector<std::uint32_t>& leafOrder() const
    {
        static const std::vector<std::uint32_t> none;
        return index_ ? index_->vAcc : none;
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

    std::unique_ptr<Adaptor> adaptor_;  ///< on the heap: index_ keeps a reference to it
    std::unique_ptr<Index> index_;
};

}  // namespace locus
