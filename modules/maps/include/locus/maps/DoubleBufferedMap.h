#pragma once
#include <locus/maps/MapInspection.h>
#include <locus/maps/MapSnapshot.h>
#include <locus/maps/SlidingWindow.h>
#include <locus/preprocess/NormalEstimator.h>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace locus
{
/// The paper's multi-threaded double-buffered map ("mto", LOCUS 2.0 Sec. III-D). Queries go to the
/// active snapshot (an immutable point buffer + k-d tree) while a background thread builds the next
/// one from the newest finished snapshot: crop to the window (and apply the removals requested
/// since), add the points inserted since, voxel de-duplication, nanoflann k-d tree; then it is
/// swapped in. Nothing inserted is lost, and at most one rebuild runs at a time.
///
/// De-duplication (params.voxelLeaf > 0) mirrors the original's octree map, where a point is added
/// only to an empty leaf: a new point is dropped when, at the rebuild that indexes it, its voxel of
/// edge voxelLeaf already holds a map point (or an earlier new point). The snapshot cloud is kept
/// sorted by voxel key, so this check is a binary search (no hash set, no extra memory). The index
/// itself stays a k-d tree (kdLeafMaxSize points per leaf): the leaf size of the paper's octree
/// only matters through this de-duplication, which is what bounds the density and the memory.
///
/// Changes come in batches: each insert() and each removal closes one (with the window crops
/// requested before it), and the worker builds one snapshot per batch, in order, each from the
/// previous one. A window re-centre alone does not start a rebuild: its crop rides on the next
/// batch (the dropped points are far from the robot; the memory bound holds, since nothing is
/// added without a batch).
///
/// Threading: every method is thread-safe. In real-time mode (params.deterministic = false),
/// target(), knn() and radiusSearch() never wait for a rebuild: they take a mutex only to copy the
/// snapshot pointer (writers hold it for at most one scan copy), and serve the last finished
/// snapshot, so inserts and removals become visible one rebuild later; the worker then merges
/// the batches queued behind a running rebuild into one. In deterministic mode every batch gets
/// its own snapshot, and target() serves the newest one that holds every batch closed before
/// the call params.deterministicLag calls ago and every batch of an insert() or removal before
/// this call (waiting for it if it is not finished), knn() and radiusSearch() the newest one.
/// Superseded snapshots are freed outside the mutex. The normal refinement (params.refineNormalsK)
/// is not waited for: it runs on the worker after each rebuild and before the next one, so its
/// result does not depend on timing either; sync() waits for it too.
class DoubleBufferedMap
{
   public:
    static constexpr const char* kTypeName = "double_buffered";

    explicit DoubleBufferedMap(const LocalMapParams& params);
    ~DoubleBufferedMap();
    DoubleBufferedMap(const DoubleBufferedMap&) = delete;
    DoubleBufferedMap& operator=(const DoubleBufferedMap&) = delete;

    // LocalMap and MapInspection (see there; MapAdapter binds them).
    void insert(const PointCloud& worldPoints);
    /// insert() that target() may serve params.deterministicLag scans late (deterministic mode).
    void insertLaggable(const PointCloud& worldPoints);
    void updateRobotPosition(const Eigen::Vector3d& p);
    std::shared_ptr<const RegistrationTarget> target();
    std::size_t size() const;
    MapMemory memory() const;
    void exportPoints(PointCloud& out);
    void sync();
    std::size_t knn(const Eigen::Vector3f& query, std::size_t k,
                    std::vector<MapNeighbor>& out) const;
    std::size_t radiusSearch(const Eigen::Vector3f& query, float radius,
                             std::vector<MapNeighbor>& out) const;
    void removeBox(const Eigen::AlignedBox3d& box);
    void removeRadius(const Eigen::Vector3d& center, double radius);
    Eigen::Vector3d windowCenter() const;
    std::size_t rebuilds() const;

    /// The newest finished snapshot, swapped in (in deterministic mode it waits for every batch
    /// closed so far). target() is the lagged one (params.deterministicLag).
    std::shared_ptr<const MapSnapshot> snapshot();
    /// True while a rebuild is queued or running.
    bool rebuilding() const;
    /// CPU time the background thread spent in rebuilds so far (s), and the wall time of the last.
    double rebuildCpuSeconds() const;
    double lastRebuildSeconds() const;

    /// A removal requested between two rebuilds (applied to the base snapshot of the next one).
    struct Removal
    {
        bool ball = false;
        Eigen::AlignedBox3d box;
        Eigen::Vector3d center = Eigen::Vector3d::Zero();
        double radius2 = 0;
    };

   private:
    /// Inserted points and removals between two rebuild starts, applied in this order to the
    /// base snapshot: crop to `keep`, drop `removals`, add `added` (already inside the window
    /// and outside the removals requested before).
    struct Batch
    {
        std::uint64_t id = 0;
        PointCloud added;
        std::vector<Removal> removals;
        std::optional<Eigen::AlignedBox3d> keep;
        bool empty() const { return added.empty() && removals.empty() && !keep; }
    };

    void closeOpenLocked();
    void insertLocked(const PointCloud& worldPoints, bool laggable);
    void workerLoop();
    void serveLocked(std::uint64_t wanted, std::unique_lock<std::mutex>& lk,
                     std::vector<std::shared_ptr<const MapSnapshot>>& released);
    std::uint64_t floorLocked() const;
    void removeLocked(const Removal& r);

    LocalMapParams params_;
    mutable std::mutex mtx_;
    mutable std::condition_variable cv_;
    std::thread worker_;
    bool stop_ = false, jobRunning_ = false;
    Batch open_;               // collecting (only window crops between two closes)
    std::deque<Batch> queue_;  // closed, not yet started
    Batch running_;            // the running rebuild's batch (size(), memory())
    std::uint64_t closed_ = 0, built_ = 0, activeId_ = 0;
    std::uint64_t lastUrgent_ = 0;  // the newest batch target() must serve from the next call on
    std::shared_ptr<const MapSnapshot> active_;   // served (target(), snapshot())
    std::shared_ptr<const MapSnapshot> newest_;   // newest built: the next rebuild's base
    std::shared_ptr<const MapSnapshot> jobBase_;  // base of the running rebuild (memory report)
    // Deterministic mode: the built snapshots target() may still serve (id order), and closed_
    // at each of the last deterministicLag + 1 target() calls.
    std::deque<std::pair<std::uint64_t, std::shared_ptr<const MapSnapshot>>> finished_;
    std::deque<std::uint64_t> closedAtTarget_;
    SlidingWindow window_;
    std::size_t rebuilds_ = 0;
    double rebuildCpu_ = 0, lastRebuildWall_ = 0;
    // params.refineNormalsK: the worker's list of the last rebuild's new points, and the copy of
    // the snapshot refinedFor_ with the normals refined around them (the next rebuild's base).
    std::vector<std::uint32_t> fresh_;
    /// The new points' k nearest neighbours on the newest snapshot, found by the pass that
    /// refines them and reused by the pass around them (same points, same tree: same answers).
    KnownNeighbours freshNeighbours_;
    bool refining_ = false;
    PointCloud refinedBase_;
    std::shared_ptr<const MapSnapshot> refinedFor_;
};

}  // namespace locus
