#pragma once
#include <locus/maps/MapInspection.h>
#include <locus/maps/SlidingWindow.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace locus
{
/// Sliding-window local map as a hash of voxels holding up to N points each (the structure of
/// KISS-ICP, Vizzo et al. 2023, and MOLA's hashed voxel maps). A point goes into the voxel
/// floor(p / voxelSize) unless that voxel is full (voxelMaxPoints) or already holds a point closer
/// than voxelLeaf. Voxels (and points) outside the window are removed when it re-centres.
///
/// Storage: an open-addressing hash table (linear probing, backward-shift deletion, load <= 1/2)
/// of voxel slots {cell, first point, count}; the points (with normals) live in one pool, linked
/// per voxel, with an intrusive free list, so insertions and removals do not allocate once the
/// pool and the table have grown to the window's size.
///
/// Exactness of the searches (all float distances as in the other maps):
/// - radiusSearch() and the registration target's nearest(q, maxDist) visit every voxel that
///   intersects the cube of half-size r around q (with a 1e-6-cell margin for the rounding of
///   floor), so they are exact;
/// - knn() visits Chebyshev shells of voxels around the query voxel, s = 0, 1, 2, ...; after shell
///   s every unvisited point is farther than the clearance c_s = distance from q to the faces of
///   the (2s+1)^3 visited block, so it stops as soon as it holds k points with the k-th distance <=
///   c_s and the result is exact. KISS-ICP searches only s <= 1, which is exact exactly when that
///   condition already holds at s = 1. When a shell (or a radius cube) would cost more lookups
///   than a quarter of the table's slots, it scans the whole table instead (still exact).
///
/// Threading: single-threaded structure; searches are const and may run concurrently between
/// modifications. target() is a view of the live map (indices = pool slots), valid until the
/// next modification and never beyond the map.
class VoxelHashMap
{
   public:
    static constexpr const char* kTypeName = "voxel_hash";

    explicit VoxelHashMap(const LocalMapParams& params);
    ~VoxelHashMap();
    VoxelHashMap(const VoxelHashMap&) = delete;
    VoxelHashMap& operator=(const VoxelHashMap&) = delete;

    // LocalMap and MapInspection (see there; MapAdapter binds them).
    void insert(const PointCloud& worldPoints);
    void updateRobotPosition(const Eigen::Vector3d& p);
    std::shared_ptr<const RegistrationTarget> target();
    std::size_t size() const { return live_; }
    MapMemory memory() const;
    void exportPoints(PointCloud& out);
    void sync() {}
    std::size_t knn(const Eigen::Vector3f& query, std::size_t k,
                    std::vector<MapNeighbor>& out) const;
    std::size_t radiusSearch(const Eigen::Vector3f& query, float radius,
                             std::vector<MapNeighbor>& out) const;
    void removeBox(const Eigen::AlignedBox3d& box);
    void removeRadius(const Eigen::Vector3d& center, double radius);
    Eigen::Vector3d windowCenter() const { return window_.center(); }
    std::size_t rebuilds() const { return 0; }

    /// Occupied voxels.
    std::size_t voxelCount() const { return used_; }
    /// Nearest point with squared distance <= maxDist2 (pool index), exact.
    bool nearest(const float* q, float maxDist2, std::uint32_t& idx, float& dist2) const;
    const float* pointAt(std::uint32_t i) const { return pool_[i].p; }
    const float* normalAt(std::uint32_t i) const { return pool_[i].n; }
    float tiltAt(std::uint32_t i) const { return pool_[i].tilt; }

   private:
    static constexpr std::uint32_t kNil = 0xFFFFFFFFu;
    struct PointRec
    {
        float p[3], n[3];
        float tilt;          ///< the normal's tilt variance (rad^2, 0 = exact)
        std::uint32_t next;  ///< next point of the voxel, or next free slot
    };
    struct Slot
    {
        std::int32_t k[3];
        std::uint32_t head;
        std::uint16_t count;
        std::uint8_t used;
    };
    class View;

    void cellOf(const float* p, std::int32_t* k) const;
    std::size_t hashOf(const std::int32_t* k) const;
    std::size_t find(const std::int32_t* k) const;  // slot index or table size
    std::size_t findOrAdd(const std::int32_t* k);
    void eraseSlot(std::size_t s);
    void grow();
    void cellBounds(const std::int32_t* k, float* lo, float* hi) const;
    void insertPoint(const float* p, const float* n, float tilt);
    /// Removes the points of region r; `bounds` (if any) limits the voxels to visit.
    template <class Region>
    void removeRegion(const Region& r, const Eigen::AlignedBox3d* bounds);
    template <class Region>
    bool filterVoxel(std::size_t s, const Region& r);
    template <class Fn>
    void forEachInCells(const std::int32_t* lo, const std::int32_t* hi, Fn&& fn) const;
    bool cellRange(const float* q, float r, std::int32_t* lo, std::int32_t* hi) const;
    void recomputeBounds();

    LocalMapParams params_;
    SlidingWindow window_;
    double inv_;
    std::vector<Slot> table_;
    std::size_t used_ = 0;
    std::int32_t bbLo_[3] = {0, 0, 0}, bbHi_[3] = {0, 0, 0};  // occupied cells (a superset)
    std::vector<PointRec> pool_;
    bool anyTilt_ = false;  // a non-zero tilt was inserted (exportPoints)
    std::uint32_t freeHead_ = kNil;
    std::size_t live_ = 0;
    std::vector<Slot> scratch_;  // voxels to erase after a full scan
    std::unique_ptr<View> view_;
};

}  // namespace locus
