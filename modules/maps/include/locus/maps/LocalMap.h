#pragma once
#include <locus/common/PointCloud.h>
#include <locus/registration/RegistrationTarget.h>

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <string>

namespace locus
{
/// Parameters shared by every local map type.
struct LocalMapParams
{
    /// "double_buffered" (the paper's multi-threaded map "mto"); more types in later issues.
    std::string type = "double_buffered";
    /// Half-size of the box kept around the robot (m): the paper's 50 m map size.
    double windowHalfSize = 50.0;
    /// The window is re-centred on the robot once it moved this far (L-inf) from the centre; the
    /// points outside the new box are then dropped (paper Fig. 2: keep all until the boundary).
    double recenterDistance = 25.0;
    /// Minimum spacing of map points (m): a new point whose voxel of this size already holds a map
    /// point is not added (bounded density on revisits). 0 keeps every point.
    double voxelLeaf = 0.1;
    /// true: target() waits for a rebuild started before it, so results do not depend on timing
    /// (batch runs, bit-identical trajectories). false: real-time, target() never waits and serves
    /// the last finished index.
    bool deterministic = true;
};

/// A sliding-window map of world-frame points with normals (normals are never recomputed: LOCUS
/// 2.0). Not thread-safe for writers: one thread inserts/updates; target() snapshots are immutable
/// and may be queried from any thread while the map keeps changing.
class LocalMap
{
   public:
    virtual ~LocalMap() = default;

    /// Adds points with normals, already in the world frame.
    virtual void insert(const PointCloud& worldPoints) = 0;
    /// Reports the robot position; slides the window when it crossed the re-centre distance.
    virtual void updateRobotPosition(const Eigen::Vector3d& p) = 0;
    /// The current registration target (immutable snapshot, shared).
    virtual std::shared_ptr<const RegistrationTarget> target() = 0;
    /// Points currently in the map (including ones not yet indexed).
    virtual std::size_t size() const = 0;
    /// Heap bytes held by the map (points, normals, indices, buffers).
    virtual std::size_t memoryBytes() const = 0;
    /// Copy of all map points (for export).
    virtual void exportPoints(PointCloud& out) = 0;
    /// Blocks until background work is done.
    virtual void sync() = 0;
    /// Number of index rebuilds so far.
    virtual std::size_t rebuilds() const = 0;
    virtual const char* typeName() const = 0;
};

/// Creates the map named by params.type (throws locus::Error for an unknown type).
std::unique_ptr<LocalMap> makeLocalMap(const LocalMapParams& params);

}  // namespace locus
