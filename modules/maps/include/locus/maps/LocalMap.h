#pragma once
#include <locus/common/PointCloud.h>
#include <locus/registration/RegistrationTarget.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <memory>
#include <string>

namespace locus
{
/// Parameters shared by every local map type, plus the parameters of each type (prefixed).
struct LocalMapParams
{
    /// "double_buffered" (the paper's multi-threaded map "mto"), "ikd_tree" (incremental k-d tree,
    /// Cai et al. 2021) or "voxel_hash" (hash of voxels, the structure of KISS-ICP / MOLA).
    std::string type = "double_buffered";
    /// Half-size of the box kept around the robot (m): the paper's 50 m map size.
    double windowHalfSize = 50.0;
    /// The window is re-centred on the robot once it moved this far (L-inf) from the centre; the
    /// points outside the new box are then dropped (paper Fig. 2: keep all until the boundary).
    double recenterDistance = 25.0;
    /// On-insert downsampling resolution (m); 0 keeps every point. Its meaning per type:
    /// double_buffered: a new point whose voxel of this size already holds a map point is not added
    ///   (the original's octree map: a point is added only to an empty leaf, so this plays the
    ///   role of the paper's octree leaf size 0.001 / 0.01 / 0.1 m);
    /// ikd_tree: on-tree downsampling (ikd-tree paper): per voxel of this size only the point
    ///   nearest the voxel centre is kept;
    /// voxel_hash: minimum distance between two points of the same hash voxel (KISS-ICP).
    double voxelLeaf = 0.1;
    /// double_buffered only. true: target() and searches wait for a rebuild started before them,
    /// so results do not depend on timing (batch runs, bit-identical trajectories). false:
    /// real-time, they never wait and serve the last finished index.
    bool deterministic = true;
    /// double_buffered, deterministic mode: points inserted with LocalMap::insertLaggable after
    /// scan s (the t-th target() call) are registered against from scan s + 1 + lag on, those
    /// inserted with insert() from scan s + 1 on (and with them everything inserted before).
    /// Their rebuild then has lag + 1 scan periods to finish before a scan waits for it, and
    /// results still do not depend on timing. 0: every insert from the next scan on (LOCUS 2.0).
    int deterministicLag = 0;
    /// double_buffered: maximum points per leaf of the nanoflann k-d tree (>= 1).
    int kdLeafMaxSize = 10;
    /// ikd_tree: a subtree is rebuilt when more than this fraction of its nodes are deleted
    /// (the paper's alpha_del), in (0, 1).
    double ikdDeleteRatio = 0.5;
    /// ikd_tree: a subtree is rebuilt when one child holds more than this fraction of its other
    /// nodes (the paper's alpha_bal), in [0.5, 1).
    double ikdBalanceRatio = 0.6;
    /// ikd_tree: subtrees with at least this many live points are rebuilt on a worker thread
    /// (the paper's parallel rebuild; results do not depend on its timing); 0: every rebuild on
    /// the thread that modifies the map.
    int ikdBackgroundRebuildSize = 1500;
    /// voxel_hash: edge of a hash voxel (m), > 0 (KISS-ICP uses max_range / 100, i.e. ~1 m).
    double voxelSize = 1.0;
    /// voxel_hash: maximum points per voxel (KISS-ICP: 20), in [1, 65535].
    int voxelMaxPoints = 20;
    /// double_buffered: > 0 re-estimates, after every rebuild that adds points, the normals (tilts,
    /// radii) of the added points and of their k nearest map points whose normal came from a
    /// wider neighbourhood, from the map's own k nearest neighbours (PCA as in the scans,
    /// NormalEstimator::refine: a new estimate only where it is better determined and more
    /// local). It runs on the worker after the snapshot is served, and the refined normals are
    /// served from the next rebuild on. 0: each point keeps the normal of the scan it came from
    /// (LOCUS 2.0: normals computed once).
    int refineNormalsK = 0;
    /// refineNormalsK for a 2D laser's map (every normal in the x-y plane; ObservationProcessor-
    /// Params::normals_k_2d); 0: refineNormalsK.
    int refineNormalsK2d = 0;
    /// double_buffered with refineNormalsK: > 0 caps the map points re-estimated around each
    /// rebuild's added points at this many per added point, those whose normal came from the
    /// widest neighbourhood (relative to the map's there) first; the others wait for a later
    /// rebuild. Bounds the worker's work per keyframe where a map only densifies (a room seen
    /// again and again). 0: no cap.
    double refineBudget = 0;
};

/// Heap bytes held by a map, by purpose (vector capacities and allocator pools, not sizes).
struct MapMemory
{
    std::size_t points = 0;   ///< coordinates + normals
    std::size_t index = 0;    ///< search structure (tree nodes, hash table, index arrays)
    std::size_t buffers = 0;  ///< pending insertions, scratch space, free lists
    std::size_t total() const { return points + index + buffers; }
};

/// A sliding-window map of world-frame points with normals (normals are never recomputed: LOCUS
/// 2.0), as the odometry pipeline uses it: add registered scans, report the robot position, hand
/// the registration a target. It holds only points inside the window box (centre +-
/// windowHalfSize): inserted points outside it are ignored, and when the robot moved more than
/// recenterDistance from the centre the box is re-centred on the robot and the points outside it
/// are dropped. Before the first updateRobotPosition() the window is centred at the origin.
/// Searches, removals and introspection (for tests and benchmarks) are MapInspection.
///
/// Threading: one thread modifies the map (insert, update, remove). DoubleBufferedMap is fully
/// thread-safe (searches and target() may run on any thread while the map changes). For the other
/// types, searches and target() queries are const and may run concurrently with each other, but
/// not with a modification: call them between modifications (what LidarOdometry does).
class LocalMap
{
   public:
    virtual ~LocalMap() = default;

    /// Adds points with normals, already in the world frame. Throws locus::Error when the cloud
    /// has no normals or inconsistent channels.
    virtual void insert(const PointCloud& worldPoints) = 0;
    /// The same, for points the next scans can do without for a while (a keyframe that adds
    /// little new view): DoubleBufferedMap in deterministic mode may serve them
    /// LocalMapParams::deterministicLag scans late; every other map inserts them at once.
    virtual void insertLaggable(const PointCloud& worldPoints) { insert(worldPoints); }
    /// Reports the robot position; slides the window when it crossed the re-centre distance.
    virtual void updateRobotPosition(const Eigen::Vector3d& p) = 0;
    /// The current registration target: nearest() within a maximum distance, point()/normal() by
    /// the returned index. DoubleBufferedMap: an immutable shared snapshot, valid on any thread for
    /// as long as it is held. Other types: a view of the live structure (indices and answers are
    /// valid until the next modification; the view must not outlive the map).
    virtual std::shared_ptr<const RegistrationTarget> target() = 0;
    /// Points currently in the map (exact after sync()).
    virtual std::size_t size() const = 0;
    /// Heap bytes held by the map (points, normals, indices, buffers).
    virtual MapMemory memory() const = 0;
    std::size_t memoryBytes() const { return memory().total(); }
    /// Copy of all map points with normals (for export). Order is unspecified.
    virtual void exportPoints(PointCloud& out) = 0;
    /// Blocks until background work is done (no-op for single-threaded maps).
    virtual void sync() = 0;
};

/// Creates the map named by params.type. Throws locus::Error for an unknown type or an invalid
/// parameter (the message names the field). makeInspectableMap (MapInspection.h) creates the same
/// map with its inspection interface.
std::unique_ptr<LocalMap> makeLocalMap(const LocalMapParams& params);

}  // namespace locus
