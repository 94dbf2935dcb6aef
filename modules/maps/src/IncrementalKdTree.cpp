#include <locus/common/Error.h>
#include <locus/maps/IncrementalKdTree.h>
#include <locus/maps/SlidingWindow.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <system_error>

#include "Regions.h"

namespace locus
{
namespace
{
constexpr float kInf = std::numeric_limits<float>::infinity();

template <class N>
bool hasLive(const N& nd)
{
    return nd.invalid < nd.size;
}

/// Voxel cell of the on-tree downsampling: membership by the integer cell index, pruning by the
/// cell's bounds slightly enlarged (so that rounding in floor(x / l) never prunes a member).
struct CellRegion
{
    std::int64_t k[3];
    double inv;
    float lo[3], hi[3];
    bool disjoint(const float* rlo, const float* rhi) const
    {
        for (int a = 0; a < 3; a++)
            if (rhi[a] < lo[a] || rlo[a] > hi[a]) return true;
        return false;
    }
    bool covers(const float*, const float*) const { return false; }
    bool contains(const float* p) const
    {
        for (int a = 0; a < 3; a++)
            if (static_cast<std::int64_t>(std::floor(double(p[a]) * inv)) != k[a]) return false;
        return true;
    }
};

CellRegion cellOf(const float* p, double leaf)
{
    CellRegion c;
    c.inv = 1.0 / leaf;
    const double pad = 1e-6 * leaf;
    for (int a = 0; a < 3; a++)
    {
        c.k[a] = static_cast<std::int64_t>(std::floor(double(p[a]) * c.inv));
        c.lo[a] = static_cast<float>(double(c.k[a]) * leaf - pad - 1e-9);
        c.hi[a] = static_cast<float>(double(c.k[a] + 1) * leaf + pad + 1e-9);
    }
    return c;
}
}  // namespace

IncrementalKdTree::IncrementalKdTree(const Params& params) : params_(params)
{
    if (!(params.deleteRatio > 0 && params.deleteRatio < 1))
        throw Error("IncrementalKdTree: deleteRatio must be in (0, 1)");
    if (!(params.balanceRatio >= 0.5 && params.balanceRatio < 1))
        throw Error("IncrementalKdTree: balanceRatio must be in [0.5, 1)");
    if (!(params.downsampleLeaf >= 0))
        throw Error("IncrementalKdTree: downsampleLeaf must be >= 0");
}

IncrementalKdTree::~IncrementalKdTree()
{
    if (!worker_.joinable()) return;
    {
        std::lock_guard<std::mutex> lk(mtx_);
        stop_ = true;
    }
    cvJob_.notify_all();
    worker_.join();
}

void IncrementalKdTree::workerLoop()
{
    for (;;)
    {
        Pending* job;
        BuildPoint* points;
        BuiltNode* built;
        {
            std::unique_lock<std::mutex> lk(mtx_);
            cvJob_.wait(lk, [this] { return stop_ || processed_ < queued_; });
            if (processed_ == queued_) return;  // stopping, nothing left
            job = pending_[processed_].get();
            // Only its own range of the copies, through pointers taken here: the calling thread
            // may append others meanwhile (within the reserved capacity: they never move).
            points = copies_.data() + job->offset;
            built = copiesBuilt_.data() + job->offset;
        }
        try
        {
            job->builtRoot = buildBalanced(points, 0, job->count, built);
        }
        catch (...)
        {
            job->error = std::current_exception();
        }
        {
            std::lock_guard<std::mutex> lk(mtx_);
            processed_++;
        }
        cvDone_.notify_all();
    }
}

void IncrementalKdTree::clear()
{
    {
        std::unique_lock<std::mutex> lk(mtx_);  // the worker's copies are dropped
        cvDone_.wait(lk, [this] { return processed_ == queued_; });
        queued_ = processed_ = 0;
    }
    pendingCount_ = 0;
    nodes_.clear();
    normals_.clear();
    anyTilt_ = false;
    free_.clear();
    root_ = kNil;
}

std::size_t IncrementalKdTree::size() const
{
    return root_ == kNil ? 0 : nodes_[root_].size - nodes_[root_].invalid;
}

std::size_t IncrementalKdTree::nodeCount() const
{
    return root_ == kNil ? 0 : nodes_[root_].size;
}

std::uint32_t IncrementalKdTree::allocNode(const float* p, const float* n, float tilt,
                                           std::uint8_t axis)
{
    std::uint32_t i;
    if (!free_.empty())
    {
        i = free_.back();
        free_.pop_back();
    }
    else
    {
        if (nodes_.size() >= kNil) throw Error("IncrementalKdTree: too many nodes");
        i = static_cast<std::uint32_t>(nodes_.size());
        nodes_.emplace_back();
        normals_.resize(normals_.size() + kSlot);
    }
    Node& nd = nodes_[i];
    nd = Node();
    for (int a = 0; a < 3; a++)
    {
        nd.p[a] = p[a];
        normals_[kSlot * std::size_t(i) + a] = n[a];
        nd.lo[a] = nd.hi[a] = p[a];
    }
    normals_[kSlot * std::size_t(i) + 3] = tilt;
    nd.axis = axis;
    return i;
}

void IncrementalKdTree::markTreeDeleted(Node& nd)
{
    nd.treeDeleted = true;
    nd.deleted = true;
    nd.invalid = nd.size;
    for (int a = 0; a < 3; a++)
    {
        nd.lo[a] = kInf;
        nd.hi[a] = -kInf;
    }
}

void IncrementalKdTree::pushDown(Node& nd)
{
    // The paper's lazy label: hand "whole subtree deleted" to the children before descending.
    if (!nd.treeDeleted) return;
    for (std::uint32_t c : {nd.left, nd.right})
        if (c != kNil) markTreeDeleted(nodes_[c]);
    nd.treeDeleted = false;
}

void IncrementalKdTree::pullUp(Node& nd)
{
    nd.size = 1;
    nd.invalid = nd.deleted ? 1 : 0;
    for (int a = 0; a < 3; a++)
    {
        nd.lo[a] = nd.deleted ? kInf : nd.p[a];
        nd.hi[a] = nd.deleted ? -kInf : nd.p[a];
    }
    for (std::uint32_t c : {nd.left, nd.right})
    {
        if (c == kNil) continue;
        const Node& ch = nodes_[c];
        nd.size += ch.size;
        nd.invalid += ch.invalid;
        if (!hasLive(ch)) continue;
        for (int a = 0; a < 3; a++)
        {
            nd.lo[a] = std::min(nd.lo[a], ch.lo[a]);
            nd.hi[a] = std::max(nd.hi[a], ch.hi[a]);
        }
    }
}

bool IncrementalKdTree::violates(const Node& nd) const
{
    if (nd.invalid == nd.size) return true;  // nothing alive: free it
    if (nd.size < kMinRebuildSize) return false;
    // Deleted criterion (ikd-tree eq. 2): too many deleted nodes.
    if (double(nd.invalid) > params_.deleteRatio * double(nd.size)) return true;
    // alpha-balance criterion (eq. 1).
    const std::uint32_t l = nd.left == kNil ? 0 : nodes_[nd.left].size;
    const std::uint32_t r = nd.right == kNil ? 0 : nodes_[nd.right].size;
    return double(std::max(l, r)) > params_.balanceRatio * double(nd.size - 1);
}

template <class Visit>
void IncrementalKdTree::walk(std::uint32_t n, bool deadAbove, Visit&& visit)
{
    stack_.clear();
    stack_.push_back({n, deadAbove});
    while (!stack_.empty())
    {
        const auto [i, deadHere] = stack_.back();
        stack_.pop_back();
        Node& nd = nodes_[i];
        const bool dead = deadHere || nd.treeDeleted;  // the lazy labels resolved
        visit(i, nd, dead || nd.deleted);
        if (nd.left != kNil) stack_.push_back({nd.left, dead});
        if (nd.right != kNil) stack_.push_back({nd.right, dead});
    }
}

void IncrementalKdTree::flatten(std::uint32_t n, std::vector<BuildPoint>& out, bool freeDead,
                                bool freeze)
{
    // Live nodes are copied (point + slot) to `out`; deleted ones (and everything under a
    // tree-deleted label) are skipped, and freed with freeDead.
    walk(n, false,
         [&](std::uint32_t i, Node& nd, bool dead)
         {
             if (freeze) nd.frozen = kInPending;
             if (!dead)
                 out.push_back({{nd.p[0], nd.p[1], nd.p[2]}, i});
             else if (freeDead)
                 free_.push_back(i);
         });
}

std::uint32_t IncrementalKdTree::rebuild(std::uint32_t n)
{
    // Flatten (freeing the deleted nodes), balance, and write the result into the live slots.
    build_.clear();
    flatten(n, build_, true, false);
    rebuilds_++;
    rebuiltPoints_ += build_.size();
    built_.resize(build_.size());
    const std::uint32_t root = buildBalanced(build_.data(), 0, build_.size(), built_.data());
    return placeBuilt(build_.data(), built_.data(), build_.size(), root,
                      [](std::uint32_t) { return false; });
}

std::uint32_t IncrementalKdTree::buildBalanced(BuildPoint* pts, std::size_t b, std::size_t e,
                                               BuiltNode* built)
{
    if (b >= e) return kNil;
    // Split on the axis of largest extent, at the median; the node keeps its slot and point.
    float lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
    for (std::size_t i = b; i < e; i++)
    {
        const float* p = pts[i].p;
        for (int a = 0; a < 3; a++)
        {
            lo[a] = std::min(lo[a], p[a]);
            hi[a] = std::max(hi[a], p[a]);
        }
    }
    int axis = 0;
    for (int a = 1; a < 3; a++)
        if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
    const std::size_t mid = b + (e - b) / 2;
    if (e - b > 2)
        std::nth_element(pts + b, pts + mid, pts + e,
                         [axis](const BuildPoint& u, const BuildPoint& v)
                         { return u.p[axis] < v.p[axis]; });
    BuiltNode nd;
    nd.left = buildBalanced(pts, b, mid, built);
    nd.right = buildBalanced(pts, mid + 1, e, built);
    nd.axis = static_cast<std::uint8_t>(axis);
    built[mid] = nd;
    return static_cast<std::uint32_t>(mid);
}

template <class Dead>
std::uint32_t IncrementalKdTree::placeBuilt(const BuildPoint* pts, const BuiltNode* built,
                                            std::size_t n, std::uint32_t root, Dead&& dead)
{
    const auto slotOf = [&](std::uint32_t j) { return j == kNil ? kNil : pts[j].idx; };
    for (std::size_t j = 0; j < n; j++)
    {
        const BuiltNode& b = built[j];
        Node& nd = nodes_[pts[j].idx];
        nd.left = slotOf(b.left);
        nd.right = slotOf(b.right);
        nd.axis = b.axis;
        nd.deleted = dead(pts[j].idx);
        nd.treeDeleted = false;
        nd.frozen = 0;
    }
    // Counts and ranges bottom-up: the node of positions [b, e) sits at their middle.
    const auto refresh = [&](const auto& self, std::size_t b, std::size_t e) -> void
    {
        if (b >= e) return;
        const std::size_t mid = b + (e - b) / 2;
        self(self, b, mid);
        self(self, mid + 1, e);
        pullUp(nodes_[pts[mid].idx]);
    };
    refresh(refresh, 0, n);
    return slotOf(root);
}

std::uint32_t IncrementalKdTree::rebuildOrLaunch(std::uint32_t n,
                                                 const std::vector<std::uint32_t>& ancestors)
{
    const Node& nd = nodes_[n];
    if (params_.backgroundRebuildSize == 0 || pendingCount_ >= kMaxPending ||
        nd.size - nd.invalid < params_.backgroundRebuildSize)
        return rebuild(n);
    // The worker balances a copy of the live points; n stays in place until settle().
    if (pendingCount_ == 0)
    {
        copies_.clear();  // the worker is idle: nothing of it is in use
        copiesBuilt_.clear();
        copies_.reserve(size());  // every copy is of a live point
        copiesBuilt_.reserve(size());
    }
    const std::size_t live = nd.size - nd.invalid;
    if (copies_.size() + live > std::min(copies_.capacity(), copiesBuilt_.capacity()))
        return rebuild(n);  // appending would move the copies the worker works on
    if (!worker_.joinable())
    {
        try
        {
            worker_ = std::thread([this] { workerLoop(); });
        }
        catch (const std::system_error&)
        {
            return rebuild(n);  // no thread to be had: the rebuild is done here
        }
    }
    if (pendingCount_ == pending_.size())
    {
        std::lock_guard<std::mutex> lk(mtx_);  // the worker indexes pending_
        pending_.push_back(std::make_unique<Pending>());
    }
    Pending& rec = *pending_[pendingCount_++];
    rec.root = n;
    rec.above = ancestors;
    for (const std::uint32_t a : ancestors) nodes_[a].frozen++;
    rec.offset = copies_.size();
    flatten(n, copies_, false, true);
    rec.count = copies_.size() - rec.offset;
    copiesBuilt_.resize(copies_.size());
    rec.builtRoot = kNil;
    rec.error = nullptr;
    {
        std::lock_guard<std::mutex> lk(mtx_);
        queued_ = pendingCount_;
    }
    cvJob_.notify_one();
    return n;
}

void IncrementalKdTree::settle()
{
    if (pendingCount_ == 0) return;
    {
        std::unique_lock<std::mutex> lk(mtx_);
        cvDone_.wait(lk, [this] { return processed_ == queued_; });
        queued_ = processed_ = 0;
    }
    const std::size_t n = pendingCount_;
    pendingCount_ = 0;
    // In the order they were started (disjoint subtrees, none above another). status_ is read only
    // at the slots the walk of the same subtree has just set (the copied points are nodes of it:
    // a frozen subtree frees none), so it is grown, never cleared: no O(pool) pass per settle.
    if (status_.size() < nodes_.size()) status_.resize(nodes_.size());
    carried_.clear();
    std::exception_ptr error;
    for (std::size_t k = 0; k < n; k++)
    {
        Pending& rec = *pending_[k];
        if (rec.error && !error) error = rec.error;
        applyPending(rec);
    }
    for (const Carried& c : carried_) insertRaw(c.p, c.n, c.tilt);
    if (error) std::rethrow_exception(error);
}

void IncrementalKdTree::applyPending(Pending& rec)
{
    // The subtree as it is now: which of its nodes are live (lazy labels resolved), unfrozen.
    constexpr std::uint8_t kLive = 1, kDead = 2, kClaimedLive = 3, kClaimedDead = 4;
    const std::uint32_t T = rec.root;
    bool deadAbove = false;
    for (const std::uint32_t a : rec.above)
    {
        deadAbove = deadAbove || nodes_[a].treeDeleted;
        nodes_[a].frozen--;
    }
    oldSlots_.clear();
    walk(T, deadAbove,
         [&](std::uint32_t i, Node& nd, bool dead)
         {
             nd.frozen = 0;  // nothing under way below a node of a subtree under way
             status_[i] = dead ? kDead : kLive;
             oldSlots_.push_back(i);
         });
    // A failed worker leaves the subtree as it is. Under a lazy label above, every count below
    // it is stale and it is dead anyway: it stays until a rebuild above frees it.
    if (rec.error || deadAbove) return;

    // The copied points keep their slots (now in the balanced shape); those deleted meanwhile
    // are labelled deleted there. Points inserted into the subtree meanwhile and still live are
    // carried over (inserted again after every subtree is in place); its other nodes are freed.
    const BuildPoint* pts = copies_.data() + rec.offset;
    for (std::size_t j = 0; j < rec.count; j++)
        status_[pts[j].idx] = status_[pts[j].idx] == kLive ? kClaimedLive : kClaimedDead;
    for (const std::uint32_t i : oldSlots_)
    {
        if (status_[i] == kClaimedLive || status_[i] == kClaimedDead) continue;
        if (status_[i] == kLive)
        {
            Carried c;
            const float* nn = normal(i);
            for (int a = 0; a < 3; a++)
            {
                c.p[a] = nodes_[i].p[a];
                c.n[a] = nn[a];
            }
            c.tilt = tilt(i);
            carried_.push_back(c);
        }
        free_.push_back(i);
    }
    const std::uint32_t fresh =
        placeBuilt(pts, copiesBuilt_.data() + rec.offset, rec.count, rec.builtRoot,
                   [&](std::uint32_t slot) { return status_[slot] == kClaimedDead; });
    if (rec.above.empty())
        root_ = fresh;
    else
    {
        Node& parent = nodes_[rec.above.back()];
        (parent.left == T ? parent.left : parent.right) = fresh;
    }
    for (std::size_t a = rec.above.size(); a-- > 0;) pullUp(nodes_[rec.above[a]]);
    rebuilds_++;
    rebuiltPoints_ += rec.count;
    backgroundRebuilds_++;
}

void IncrementalKdTree::insertRaw(const float* p, const float* nrm, float tilt)
{
    if (root_ == kNil)
    {
        root_ = allocNode(p, nrm, tilt, 0);
        return;
    }
    std::uint32_t cur = root_;
    path_.clear();
    for (;;)
    {
        Node& nd = nodes_[cur];
        pushDown(nd);
        path_.push_back(cur);
        const std::uint32_t child = p[nd.axis] < nd.p[nd.axis] ? nd.left : nd.right;
        if (child == kNil) break;
        cur = child;
    }
    const std::uint32_t leaf = allocNode(p, nrm, tilt, 0);  // the pool may grow: indices below
    Node& parent = nodes_[path_.back()];
    (p[parent.axis] < parent.p[parent.axis] ? parent.left : parent.right) = leaf;
    nodes_[leaf].axis = static_cast<std::uint8_t>((parent.axis + 1) % 3);
    if (parent.frozen & kInPending) nodes_[leaf].frozen = kInPending;  // joins that subtree
    for (std::uint32_t i : path_)
    {
        Node& nd = nodes_[i];
        nd.size++;
        for (int a = 0; a < 3; a++)
        {
            nd.lo[a] = std::min(nd.lo[a], p[a]);
            nd.hi[a] = std::max(nd.hi[a], p[a]);
        }
    }
    // Re-balance at the highest violating node of the path (one rebuild covers the rest), not
    // in or above a subtree a worker is balancing.
    for (std::size_t d = 0; d < path_.size(); d++)
    {
        const Node& nd = nodes_[path_[d]];
        if (nd.frozen != 0 || !violates(nd)) continue;
        std::uint32_t& slot =
            d == 0 ? root_
                   : (nodes_[path_[d - 1]].left == path_[d] ? nodes_[path_[d - 1]].left
                                                            : nodes_[path_[d - 1]].right);
        above_.assign(path_.begin(), path_.begin() + std::ptrdiff_t(d));
        slot = rebuildOrLaunch(path_[d], above_);
        // The rebuild freed the deleted nodes of that subtree: refresh the ancestors' counts.
        for (std::size_t a = d; a-- > 0;) pullUp(nodes_[path_[a]]);
        break;
    }
}

bool IncrementalKdTree::insert(const float* p, const float* n, float tilt)
{
    if (params_.downsampleLeaf > 0 && root_ != kNil)
    {
        const CellRegion cell = cellOf(p, params_.downsampleLeaf);
        double c[3], dNew = 0;
        for (int a = 0; a < 3; a++)
        {
            c[a] = (double(cell.k[a]) + 0.5) * params_.downsampleLeaf;
            dNew += (double(p[a]) - c[a]) * (double(p[a]) - c[a]);
        }
        double best = std::numeric_limits<double>::infinity();
        bool any = false;
        const auto visit = [&](const Node& nd)
        {
            if (!cell.contains(nd.p)) return;
            double d = 0;
            for (int a = 0; a < 3; a++) d += (double(nd.p[a]) - c[a]) * (double(nd.p[a]) - c[a]);
            best = std::min(best, d);
            any = true;
        };
        visitCell(root_, cell.lo, cell.hi, visit);
        if (any)
        {
            if (!(dNew < best)) return false;
            removeRegion(cell);
        }
    }
    if (tilt != 0.0f) anyTilt_ = true;
    insertRaw(p, n, tilt);
    return true;
}

template <class Visit>
void IncrementalKdTree::visitCell(std::uint32_t n, const float* lo, const float* hi,
                                  Visit&& v) const
{
    if (n == kNil) return;
    const Node& nd = nodes_[n];
    if (!hasLive(nd)) return;
    for (int a = 0; a < 3; a++)
        if (nd.hi[a] < lo[a] || nd.lo[a] > hi[a]) return;
    if (!nd.deleted) v(nd);
    visitCell(nd.left, lo, hi, v);
    visitCell(nd.right, lo, hi, v);
}

template <class Region>
void IncrementalKdTree::removeRec(std::uint32_t& slot, const Region& r, std::size_t& removed)
{
    const std::uint32_t n = slot;
    if (n == kNil) return;
    Node& nd = nodes_[n];  // the pool does not grow during a removal
    if (!hasLive(nd) || r.disjoint(nd.lo, nd.hi)) return;
    if (r.covers(nd.lo, nd.hi))
    {
        removed += nd.size - nd.invalid;
        markTreeDeleted(nd);
    }
    else
    {
        // A subtree with live points carries no tree-deleted label, so children are up to date.
        if (!nd.deleted && r.contains(nd.p))
        {
            nd.deleted = true;
            removed++;
        }
        removePath_.push_back(n);
        removeRec(nd.left, r, removed);
        removeRec(nd.right, r, removed);
        removePath_.pop_back();
        pullUp(nd);
    }
    // Bottom-up partial re-balancing of the touched subtrees (not in or above a subtree a
    // worker is balancing).
    if (nd.frozen == 0 && violates(nd)) slot = rebuildOrLaunch(n, removePath_);
}

template <class Region>
std::size_t IncrementalKdTree::removeRegion(const Region& r)
{
    std::size_t removed = 0;
    removeRec(root_, r, removed);
    return removed;
}

std::size_t IncrementalKdTree::removeBox(const Eigen::AlignedBox3d& box)
{
    return removeRegion(detail::BoxRegion{box});
}

std::size_t IncrementalKdTree::removeBall(const Eigen::Vector3d& center, double radius)
{
    if (!(radius >= 0)) return 0;
    return removeRegion(detail::BallRegion{center, radius * radius});
}

std::size_t IncrementalKdTree::removeOutside(const Eigen::AlignedBox3d& box)
{
    return removeRegion(detail::OutsideRegion{detail::BoxRegion{box}});
}

float IncrementalKdTree::boxDist2(const Node& nd, const float* q) const
{
    // Lower bound of the float squared distance to any live point of the subtree (float rounding
    // is monotonic, so this never exceeds squaredDistance() of such a point).
    float d2 = 0;
    for (int a = 0; a < 3; a++)
    {
        float g = 0;
        if (q[a] < nd.lo[a])
            g = nd.lo[a] - q[a];
        else if (q[a] > nd.hi[a])
            g = q[a] - nd.hi[a];
        d2 += g * g;
    }
    return d2;
}

void IncrementalKdTree::knnRec(std::uint32_t n, const float* q, std::size_t k,
                               std::vector<std::pair<float, std::uint32_t>>& heap) const
{
    const Node& nd = nodes_[n];
    if (!nd.deleted)
    {
        const float d2 = squaredDistance(q, nd.p[0], nd.p[1], nd.p[2]);
        if (heap.size() < k)
        {
            heap.push_back({d2, n});
            std::push_heap(heap.begin(), heap.end());
        }
        else if (d2 < heap.front().first)
        {
            std::pop_heap(heap.begin(), heap.end());
            heap.back() = {d2, n};
            std::push_heap(heap.begin(), heap.end());
        }
    }
    std::uint32_t c[2] = {nd.left, nd.right};
    float d[2] = {kInf, kInf};
    for (int j = 0; j < 2; j++)
        if (c[j] != kNil && hasLive(nodes_[c[j]])) d[j] = boxDist2(nodes_[c[j]], q);
    if (d[1] < d[0])
    {
        std::swap(c[0], c[1]);
        std::swap(d[0], d[1]);
    }
    for (int j = 0; j < 2; j++)
    {
        if (d[j] == kInf) continue;
        if (heap.size() == k && d[j] > heap.front().first) continue;
        knnRec(c[j], q, k, heap);
    }
}

std::size_t IncrementalKdTree::knn(const float* q, std::size_t k,
                                   std::vector<MapNeighbor>& out) const
{
    out.clear();
    if (k == 0) return 0;
    if (size() > 0)
    {
        thread_local std::vector<std::pair<float, std::uint32_t>> heap;
        heap.clear();
        knnRec(root_, q, k, heap);
        std::sort_heap(heap.begin(), heap.end());
        out.resize(heap.size());
        for (std::size_t j = 0; j < heap.size(); j++)
        {
            const Node& nd = nodes_[heap[j].second];
            const float* nn = normal(heap[j].second);
            out[j].point = Eigen::Vector3f(nd.p[0], nd.p[1], nd.p[2]);
            out[j].normal = Eigen::Vector3f(nn[0], nn[1], nn[2]);
            out[j].dist2 = heap[j].first;
        }
    }
    return out.size();
}

void IncrementalKdTree::nearestRec(std::uint32_t n, const float* q, float& best,
                                   std::uint32_t& bestIdx, bool& found) const
{
    const Node& nd = nodes_[n];
    if (!nd.deleted)
    {
        const float d2 = squaredDistance(q, nd.p[0], nd.p[1], nd.p[2]);
        if (d2 < best || (!found && d2 <= best))
        {
            best = d2;
            bestIdx = n;
            found = true;
        }
    }
    std::uint32_t c[2] = {nd.left, nd.right};
    float d[2] = {kInf, kInf};
    for (int j = 0; j < 2; j++)
        if (c[j] != kNil && hasLive(nodes_[c[j]])) d[j] = boxDist2(nodes_[c[j]], q);
    if (d[1] < d[0])
    {
        std::swap(c[0], c[1]);
        std::swap(d[0], d[1]);
    }
    for (int j = 0; j < 2; j++)
        if (d[j] != kInf && d[j] <= best) nearestRec(c[j], q, best, bestIdx, found);
}

bool IncrementalKdTree::nearest(const float* q, float maxDist2, std::uint32_t& idx,
                                float& dist2) const
{
    if (size() == 0 || boxDist2(nodes_[root_], q) > maxDist2) return false;
    float best = maxDist2;
    bool found = false;
    nearestRec(root_, q, best, idx, found);
    if (found) dist2 = best;
    return found;
}

void IncrementalKdTree::radiusRec(std::uint32_t n, const float* q, float r2,
                                  std::vector<MapNeighbor>& out) const
{
    const Node& nd = nodes_[n];
    if (!hasLive(nd) || !(boxDist2(nd, q) < r2)) return;
    if (!nd.deleted)
    {
        const float d2 = squaredDistance(q, nd.p[0], nd.p[1], nd.p[2]);
        if (d2 < r2)
        {
            MapNeighbor m;
            const float* nn = normal(n);
            m.point = Eigen::Vector3f(nd.p[0], nd.p[1], nd.p[2]);
            m.normal = Eigen::Vector3f(nn[0], nn[1], nn[2]);
            m.dist2 = d2;
            out.push_back(m);
        }
    }
    if (nd.left != kNil) radiusRec(nd.left, q, r2, out);
    if (nd.right != kNil) radiusRec(nd.right, q, r2, out);
}

std::size_t IncrementalKdTree::radius(const float* q, float r, std::vector<MapNeighbor>& out) const
{
    out.clear();
    if (!(r > 0)) return 0;
    if (root_ != kNil) radiusRec(root_, q, r * r, out);
    std::sort(out.begin(), out.end(),
              [](const MapNeighbor& a, const MapNeighbor& b) { return a.dist2 < b.dist2; });
    return out.size();
}

void IncrementalKdTree::exportPoints(PointCloud& out) const
{
    std::vector<std::uint32_t> st;
    if (root_ != kNil) st.push_back(root_);
    while (!st.empty())
    {
        const std::uint32_t i = st.back();
        const Node& nd = nodes_[i];
        st.pop_back();
        if (!hasLive(nd)) continue;
        if (!nd.deleted)
        {
            const float* nn = normal(i);
            out.push_back(nd.p[0], nd.p[1], nd.p[2]);
            out.nx.push_back(nn[0]);
            out.ny.push_back(nn[1]);
            out.nz.push_back(nn[2]);
            if (anyTilt_) out.tilt.push_back(nn[3]);
        }
        if (nd.left != kNil) st.push_back(nd.left);
        if (nd.right != kNil) st.push_back(nd.right);
    }
}

int IncrementalKdTree::heightRec(std::uint32_t n) const
{
    if (n == kNil) return 0;
    return 1 + std::max(heightRec(nodes_[n].left), heightRec(nodes_[n].right));
}

int IncrementalKdTree::height() const
{
    return heightRec(root_);
}

bool IncrementalKdTree::checkRec(std::uint32_t n, bool dead, std::uint32_t& size,
                                 std::uint32_t& invalid, float* lo, float* hi) const
{
    const Node& nd = nodes_[n];
    // Below a tree-deleted label, stored fields may be stale: only the structure is checked.
    const bool deadHere = dead || nd.treeDeleted;
    std::uint32_t s = 1, inv = (deadHere || nd.deleted) ? 1 : 0;
    float l[3] = {kInf, kInf, kInf}, h[3] = {-kInf, -kInf, -kInf};
    if (!inv)
        for (int a = 0; a < 3; a++) l[a] = h[a] = nd.p[a];
    for (std::uint32_t c : {nd.left, nd.right})
    {
        if (c == kNil) continue;
        std::uint32_t cs, ci;
        float cl[3], ch[3];
        if (!checkRec(c, deadHere, cs, ci, cl, ch)) return false;
        s += cs;
        inv += ci;
        for (int a = 0; a < 3; a++)
        {
            l[a] = std::min(l[a], cl[a]);
            h[a] = std::max(h[a], ch[a]);
        }
    }
    if (!dead)
    {
        if (nd.size != s || nd.invalid != inv) return false;
        for (int a = 0; a < 3; a++)
            if (inv < s && (nd.lo[a] != l[a] || nd.hi[a] != h[a])) return false;
    }
    size = s;
    invalid = inv;
    for (int a = 0; a < 3; a++)
    {
        lo[a] = l[a];
        hi[a] = h[a];
    }
    return true;
}

bool IncrementalKdTree::checkInvariants() const
{
    if (root_ == kNil) return true;
    std::uint32_t s, inv;
    float lo[3], hi[3];
    if (!checkRec(root_, false, s, inv, lo, hi)) return false;
    // Every pool slot is either in the tree or free.
    return s + free_.size() == nodes_.size();
}

MapMemory IncrementalKdTree::memory() const
{
    MapMemory m;
    m.points = nodes_.capacity() * 3 * sizeof(float) + normals_.capacity() * sizeof(float);
    m.index = nodes_.capacity() * (sizeof(Node) - 3 * sizeof(float));
    m.buffers = (free_.capacity() + path_.capacity() + removePath_.capacity() + above_.capacity() +
                 oldSlots_.capacity()) *
                    sizeof(std::uint32_t) +
                build_.capacity() * sizeof(BuildPoint) + built_.capacity() * sizeof(BuiltNode) +
                stack_.capacity() * sizeof(stack_[0]) + status_.capacity() +
                carried_.capacity() * sizeof(Carried);
    m.buffers += copies_.capacity() * sizeof(BuildPoint) +  // the worker's copies
                 copiesBuilt_.capacity() * sizeof(BuiltNode);
    for (const auto& rec : pending_)
        m.buffers += sizeof(Pending) + rec->above.capacity() * sizeof(std::uint32_t);
    return m;
}

}  // namespace locus
