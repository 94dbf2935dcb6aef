#pragma once
#include <locus/common/PointCloud.h>
#include <locus/maps/MapInspection.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace locus
{
/// Incremental k-d tree written from the description of ikd-tree (Cai, Xu, Zhang, "ikd-Tree: An
/// Incremental K-D Tree for Robotic Applications", 2021):
/// - every node stores one point (with its normal), its split axis, the size of its subtree, the
///   number of deleted nodes in it and the bounding box of the subtree's live points ("range");
/// - insertion descends by the split axes and attaches a leaf (O(log n));
/// - deletion is lazy: a node is labelled deleted; a box (or ball) deletion labels a whole subtree
///   in O(1) when its range lies inside the region ("tree deleted" label, pushed down to the
///   children only when a later insertion descends there);
/// - partial re-balancing: after each insertion or deletion, a subtree on the touched path is
///   rebuilt (flattened and split at medians) when it violates the paper's criteria: the
///   alpha-balance criterion max(|left|, |right|) <= balanceRatio (|T| - 1) or the deleted
///   criterion deleted(T) <= deleteRatio |T| (defaults 0.6 and 0.5, as in the paper). Subtrees
///   below 10 nodes are exempt from both (a 2-node tree can never be 0.6-balanced), except that a
///   fully deleted subtree is always freed;
/// - optional on-tree downsampling (the paper's "box-wise downsampling"): with a leaf l > 0, a new
///   point whose voxel of edge l already holds points is kept only if it is nearer the voxel
///   centre than all of them, which are then deleted, so each voxel keeps the point nearest its
///   centre.
/// - parallel rebuild of large subtrees (the paper's second thread; Params::backgroundRebuildSize):
///   a violating subtree T with at least that many live points is copied (its live points) and
///   balanced by a worker thread while T itself stays in the tree, searched and modified as any
///   other subtree, only never rebuilt (nor its ancestors). settle() then puts the balanced copy
///   in T's place and carries over what changed since the copy: copied points deleted since are
///   labelled deleted in it, points inserted into T since are inserted into it again. (The paper
///   logs the operations and replays them; the end state is the same live set.) Several such
///   subtrees may be under way (disjoint, none above another); the worker takes them in order.
///   The caller decides when to settle: IncrementalKdTreeMap does at its next modification, a
///   scan later, so the worker overlaps that scan's registration and the tree's shape, hence
///   every result, depends on the calls made, never on timing.
/// Searches prune by the ranges (not by the split planes), so they are exact whatever the shape of
/// the tree.
///
/// Threading: const methods only read (no lazy label is pushed down by a search), so any number
/// of threads may search concurrently; modifications need exclusive access. The worker reads and
/// writes only its own copy. Node indices returned by nearest() are valid until the next
/// modification.
class IncrementalKdTree
{
   public:
    struct Params
    {
        double deleteRatio = 0.5;   ///< alpha_del, in (0, 1)
        double balanceRatio = 0.6;  ///< alpha_bal, in [0.5, 1)
        double downsampleLeaf = 0;  ///< on-tree downsampling voxel edge (m), 0 = off
        /// Rebuilds of subtrees with at least this many live points run on a worker thread (up
        /// to kMaxPending under way; see the class comment); 0: every rebuild on the calling
        /// thread.
        std::uint32_t backgroundRebuildSize = 0;
    };
    static constexpr std::uint32_t kMinRebuildSize = 10;

    explicit IncrementalKdTree(const Params& params);
    ~IncrementalKdTree();  // waits for a background rebuild
    IncrementalKdTree(const IncrementalKdTree&) = delete;
    IncrementalKdTree& operator=(const IncrementalKdTree&) = delete;

    /// Completes the background rebuilds under way (waiting for the worker) and puts their
    /// results in the tree; no-op when none is. Until then the tree is exact but those subtrees
    /// and their ancestors are not re-balanced. The points carried over are inserted as any
    /// others, so they may start new ones. Rethrows what the worker threw (std::bad_alloc; the
    /// subtree then stays as it was).
    void settle();
    /// Background rebuilds wait for settle().
    bool rebuildPending() const { return pendingCount_ > 0; }
    /// Rebuilds so far that ran on the worker (counted in rebuilds() when settled).
    std::size_t backgroundRebuilds() const { return backgroundRebuilds_; }

    /// Inserts one point with its normal (3 floats) and the normal's tilt variance (rad^2, 0 =
    /// exact); returns false when downsampling rejected it.
    bool insert(const float* p, const float* n, float tilt = 0.0f);
    /// Lazy deletions; each returns the number of points removed.
    std::size_t removeBox(const Eigen::AlignedBox3d& box);
    std::size_t removeBall(const Eigen::Vector3d& center, double radius);
    /// Removes every point outside the closed box (the sliding window).
    std::size_t removeOutside(const Eigen::AlignedBox3d& box);
    void clear();

    /// Live (not deleted) points.
    std::size_t size() const;
    /// Nodes in the tree, deleted ones included.
    std::size_t nodeCount() const;
    /// Nearest live point with squared distance <= maxDist2 (returns its node index).
    bool nearest(const float* q, float maxDist2, std::uint32_t& idx, float& dist2) const;
    std::size_t knn(const float* q, std::size_t k, std::vector<MapNeighbor>& out) const;
    /// Live points at squared distance < radius^2.
    std::size_t radius(const float* q, float radius, std::vector<MapNeighbor>& out) const;
    const float* point(std::uint32_t idx) const { return nodes_[idx].p; }
    const float* normal(std::uint32_t idx) const { return &normals_[kSlot * std::size_t(idx)]; }
    float tilt(std::uint32_t idx) const { return normals_[kSlot * std::size_t(idx) + 3]; }
    /// Appends the live points with normals to `out` (and their tilts once any was non-zero).
    void exportPoints(PointCloud& out) const;

    /// Subtree rebuilds so far and points they re-inserted in total.
    std::size_t rebuilds() const { return rebuilds_; }
    std::size_t rebuiltPoints() const { return rebuiltPoints_; }
    /// Depth of the deepest node (0 for an empty tree).
    int height() const;
    /// Recomputes sizes, deleted counts and ranges from scratch and compares them with the stored
    /// ones (tests). Returns false on the first mismatch.
    bool checkInvariants() const;
    MapMemory memory() const;

   private:
    static constexpr std::uint32_t kNil = 0xFFFFFFFFu;
    /// Node::frozen: kInPending = in a subtree the worker is balancing; the low bits count such
    /// subtrees below the node. A frozen node (non-zero) is never rebuilt.
    static constexpr std::uint8_t kInPending = 0x80;
    static constexpr std::size_t kMaxPending = 64;  // subtrees under way at once (< 0x80)
    struct Node  // the normal lives in normals_ (not needed while descending)
    {
        float p[3];
        float lo[3], hi[3];  ///< bounding box of the live points of the subtree (lo > hi: none)
        std::uint32_t left = kNil, right = kNil;
        std::uint32_t size = 1;     ///< nodes in the subtree
        std::uint32_t invalid = 0;  ///< deleted nodes in the subtree
        std::uint8_t axis = 0;
        bool deleted = false;
        bool treeDeleted = false;  ///< lazy label: every node below is deleted too
        std::uint8_t frozen = 0;   ///< see kInPending
    };
    /// A node of a subtree balanced apart: its children as positions in the array of its points
    /// (the ranges and counts follow from the points when it is put in place).
    struct BuiltNode
    {
        std::uint32_t left, right;
        std::uint8_t axis;
    };
    struct BuildPoint  // compact copy of a live node for the median splits of a rebuild
    {
        float p[3];
        std::uint32_t idx;  // its slot
    };

    std::uint32_t allocNode(const float* p, const float* n, float tilt, std::uint8_t axis);
    void pushDown(Node& nd);
    void markTreeDeleted(Node& nd);
    void pullUp(Node& nd);
    bool violates(const Node& nd) const;
    std::uint32_t rebuild(std::uint32_t n);
    /// Either launches the background rebuild of subtree n (ancestors: the nodes above it, root
    /// first; returns n, still in place) or rebuilds it now (returns the new subtree root).
    std::uint32_t rebuildOrLaunch(std::uint32_t n, const std::vector<std::uint32_t>& ancestors);
    /// Writes a subtree balanced over pts[0, n) (nodes as in built[0, n), the root at position
    /// `root`) into the slots pts[j].idx, each node deleted where `dead` says so (or none);
    /// returns the root slot.
    template <class Dead>
    std::uint32_t placeBuilt(const BuildPoint* pts, const BuiltNode* built, std::size_t n,
                             std::uint32_t root, Dead&& dead);
    void insertRaw(const float* p, const float* n, float tilt);
    template <class Region>
    void removeRec(std::uint32_t& slot, const Region& r, std::size_t& removed);
    template <class Region>
    std::size_t removeRegion(const Region& r);
    template <class Visit>
    void visitCell(std::uint32_t n, const float* lo, const float* hi, Visit&& v) const;
    void knnRec(std::uint32_t n, const float* q, std::size_t k,
                std::vector<std::pair<float, std::uint32_t>>& heap) const;
    void nearestRec(std::uint32_t n, const float* q, float& best, std::uint32_t& bestIdx,
                    bool& found) const;
    void radiusRec(std::uint32_t n, const float* q, float r2, std::vector<MapNeighbor>& out) const;
    float boxDist2(const Node& nd, const float* q) const;
    bool checkRec(std::uint32_t n, bool dead, std::uint32_t& size, std::uint32_t& invalid,
                  float* lo, float* hi) const;
    int heightRec(std::uint32_t n) const;

    Params params_;
    std::vector<Node> nodes_;                // node pool (indices are stable)
    static constexpr std::size_t kSlot = 4;  // per node slot: nx, ny, nz, tilt
    std::vector<float> normals_;             // kSlot per node slot
    bool anyTilt_ = false;                   // a non-zero tilt was inserted (exportPoints)
    std::vector<std::uint32_t> free_;        // free node slots
    std::uint32_t root_ = kNil;
    std::size_t rebuilds_ = 0, rebuiltPoints_ = 0;
    // Reused scratch buffers.
    /// Balances pts[b, e) by median splits on the axis of largest extent (positions permuted in
    /// place; built[j] describes the node at position j); returns the root position or kNil.
    /// Touches nothing else: the worker runs it on its own copy.
    static std::uint32_t buildBalanced(BuildPoint* pts, std::size_t b, std::size_t e,
                                       BuiltNode* built);
    /// Visits every node of subtree n (deadAbove: under a lazy label): visit(slot, node, dead),
    /// dead = deleted or under a label.
    template <class Visit>
    void walk(std::uint32_t n, bool deadAbove, Visit&& visit);
    /// Live points of subtree n appended to `out` (the traversal order of a rebuild); with
    /// `freeDead` the dead nodes go back to the free list, with `freeze` every node gets
    /// kInPending.
    void flatten(std::uint32_t n, std::vector<BuildPoint>& out, bool freeDead, bool freeze);
    struct Pending;
    /// settle() for one finished subtree: puts the worker's result in place (unless it failed or
    /// the subtree died under a label above); points to insert again go to carried_.
    void applyPending(Pending& rec);
    void workerLoop();
    std::vector<std::uint32_t> path_;
    std::vector<std::uint32_t> removePath_;  // removeRec: the nodes above the current one
    std::vector<std::uint32_t> above_;       // insertRaw: the nodes above a rebuilt one
    std::vector<std::uint32_t> oldSlots_;    // settle(): the nodes of the subtree replaced
    std::vector<BuildPoint> build_;
    std::vector<BuiltNode> built_;
    std::vector<std::pair<std::uint32_t, bool>> stack_;
    /// A subtree the worker balances (see the class comment).
    struct Pending
    {
        std::uint32_t root = kNil;          // the subtree, in place meanwhile
        std::vector<std::uint32_t> above;   // its ancestors, root first
        std::size_t offset = 0, count = 0;  // its live points' copies: copies_[offset, + count)
        std::uint32_t builtRoot = kNil;     // the worker's result (in copiesBuilt_, same range)
        std::exception_ptr error;
    };
    /// The copies of every subtree under way, one after another (disjoint subtrees: at most the
    /// live points; capacity reserved when the first is started, so appending never moves what
    /// the worker works on; a subtree that would not fit is rebuilt on the calling thread).
    std::vector<BuildPoint> copies_;
    std::vector<BuiltNode> copiesBuilt_;
    std::vector<std::unique_ptr<Pending>> pending_;  // records, reused; the first pendingCount_
    std::size_t pendingCount_ = 0;                   // are under way
    // The worker: takes records [processed_, queued_) in order (both guarded by mtx_).
    std::thread worker_;
    std::mutex mtx_;
    std::condition_variable cvJob_, cvDone_;
    std::size_t queued_ = 0, processed_ = 0;
    bool stop_ = false;
    std::size_t backgroundRebuilds_ = 0;
    std::vector<std::uint8_t> status_;  // settle(): per slot, 0 / live / dead / claimed
    struct Carried                      // settle(): a point inserted into T meanwhile, still live
    {
        float p[3], n[3], tilt;
    };
    std::vector<Carried> carried_;
};

}  // namespace locus
