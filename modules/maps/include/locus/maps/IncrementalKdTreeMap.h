#pragma once
#include <locus/maps/IncrementalKdTree.h>
#include <locus/maps/MapInspection.h>
#include <locus/maps/SlidingWindow.h>

namespace locus
{
/// Sliding-window local map on an incremental k-d tree (ikd-tree, Cai et al. 2021, as used by
/// FAST-LIO2): points go straight into the tree (with on-tree downsampling at params.voxelLeaf),
/// and when the window re-centres everything outside the new box is deleted lazily, then the
/// violating subtrees are rebuilt (LOCUS 2.0's ikd-tree variant: delete 0.5, balance 0.6).
/// Subtrees of at least params.ikdBackgroundRebuildSize live points are rebuilt by a worker
/// thread (IncrementalKdTree::Params::backgroundRebuildSize) and put in place at the next
/// insert() or window slide (or sync()): the rebuild overlaps the next scan's registration, and
/// the tree's shape still follows from the calls alone.
///
/// Threading: one thread modifies (the worker only balances its own copy). target() is a view of
/// the live tree: query it (from any number of threads) only between modifications, and do not
/// keep it beyond the map.
class IncrementalKdTreeMap
{
   public:
    static constexpr const char* kTypeName = "ikd_tree";

    explicit IncrementalKdTreeMap(const LocalMapParams& params);
    IncrementalKdTreeMap(const IncrementalKdTreeMap&) = delete;  // view_ refers to tree_
    IncrementalKdTreeMap& operator=(const IncrementalKdTreeMap&) = delete;

    // LocalMap and MapInspection (see there; MapAdapter binds them).
    void insert(const PointCloud& worldPoints);
    void updateRobotPosition(const Eigen::Vector3d& p);
    std::shared_ptr<const RegistrationTarget> target();
    std::size_t size() const { return tree_.size(); }
    MapMemory memory() const { return tree_.memory(); }
    void exportPoints(PointCloud& out);
    void sync() { tree_.settle(); }
    std::size_t knn(const Eigen::Vector3f& query, std::size_t k,
                    std::vector<MapNeighbor>& out) const
    {
        return tree_.knn(query.data(), k, out);
    }
    std::size_t radiusSearch(const Eigen::Vector3f& query, float radius,
                             std::vector<MapNeighbor>& out) const
    {
        return tree_.radius(query.data(), radius, out);
    }
    void removeBox(const Eigen::AlignedBox3d& box)
    {
        tree_.settle();
        tree_.removeBox(box);
    }
    void removeRadius(const Eigen::Vector3d& center, double radius)
    {
        tree_.settle();
        tree_.removeBall(center, radius);
    }
    Eigen::Vector3d windowCenter() const { return window_.center(); }
    std::size_t rebuilds() const { return tree_.rebuilds(); }

    const IncrementalKdTree& tree() const { return tree_; }

   private:
    /// RegistrationTarget view of the live tree (indices = node slots).
    class View final : public RegistrationTarget
    {
       public:
        explicit View(const IncrementalKdTree& t) : t_(t) {}
        std::size_t size() const override { return t_.size(); }
        bool nearest(const float* q, float maxDist2, std::uint32_t& idx,
                     float& dist2) const override
        {
            return t_.nearest(q, maxDist2, idx, dist2);
        }
        Eigen::Vector3d point(std::uint32_t i) const override
        {
            const float* p = t_.point(i);
            return {p[0], p[1], p[2]};
        }
        Eigen::Vector3d normal(std::uint32_t i) const override
        {
            const float* n = t_.normal(i);
            return {n[0], n[1], n[2]};
        }
        double normalTilt(std::uint32_t i) const override { return t_.tilt(i); }

       private:
        const IncrementalKdTree& t_;
    };

    static IncrementalKdTree::Params treeParams(const LocalMapParams& p);

    LocalMapParams params_;
    SlidingWindow window_;
    IncrementalKdTree tree_;
    View view_;
};

}  // namespace locus
