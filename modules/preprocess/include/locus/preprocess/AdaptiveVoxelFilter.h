#pragma once
#include <locus/common/PointCloud.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace locus
{
class ThreadPool;

/// Parameters of AdaptiveVoxelFilter (plain values; validated by the constructor).
struct AdaptiveVoxelFilterParams
{
    int n_desired = 3000;        ///< target number of output points per scan (paper: 1000..10000)
    double initial_leaf = 0.25;  ///< [m] leaf used for the first scan
    double min_leaf = 0.01;      ///< [m] lower clamp of the leaf
    double max_leaf = 5.0;       ///< [m] upper clamp of the leaf
    bool adaptive = true;        ///< false: fixed leaf = initial_leaf, one pass
    /// Exponent of the control law d_{t+1} = d_t (N/N_desired)^gain. gain = 1 is the paper's law.
    double gain = 0.5;
    /// Passes per scan: pass 1 uses the leaf from the previous scan; if its count is off by more
    /// than `tolerance`, the scan is filtered again with the updated leaf (up to max_passes).
    /// Partial sweeps (Hesai XT32M: 13k-37k points) need 4 passes at N_desired 3000, 8 at 10000.
    int max_passes = 8;
    double tolerance = 0.1;  ///< relative count error that triggers a refinement pass
    /// Worker threads (>= 1, a persistent pool) for the bounds and the points' voxel keys; the
    /// sums are added serially in input order, so the output is bit-identical for any count.
    int threads = 1;
};

/// Centroid voxel grid whose leaf size adapts to keep about n_desired points per scan
/// (LOCUS 2.0, step 4: d_{t+1} = d_t * N_scan / N_desired, clamped to [min_leaf, max_leaf]).
///
/// Control law. With N(d) ~ c d^-alpha (alpha ~ 2 for surfaces), the paper's law gives
/// ln d_{t+1} - ln d* = (1 - alpha) (ln d_t - ln d*), i.e. for alpha = 2 the error flips sign with
/// unchanged magnitude (d_{t+1} d_t = const: a sustained oscillation). We use
/// d_{t+1} = d_t (N_t / N_desired)^gain, whose error factor is (1 - gain * alpha): gain = 0.5 is
/// dead-beat for alpha = 2 and converges for any 0 < alpha < 4. gain = 1 reproduces the paper.
/// The leaf computed from scan t is used for scan t+1 (synchronously; the original applied it one
/// scan late), and optional refinement passes correct the count within the same scan.
///
/// Each output point is the mean of the input points in its voxel (intensity and time averaged
/// when present; normals are not expected on input and are not output). Non-finite input points are
/// ignored. The grid is aligned to multiples of the leaf in the input frame (cell = floor(p / d)).
/// Output order is deterministic (sorted by voxel key: z, then y, then x cell index).
/// Implementation: a linear voxel key per point looked up in a reused open-addressing table, the
/// voxels then sorted by key; extents too large for a 62-bit key fall back to sorting (cell,
/// index) records.
class AdaptiveVoxelFilter
{
   public:
    /// Throws locus::Error on invalid parameters (message names the field).
    explicit AdaptiveVoxelFilter(const AdaptiveVoxelFilterParams& params = {});
    ~AdaptiveVoxelFilter();
    AdaptiveVoxelFilter(AdaptiveVoxelFilter&&) noexcept;
    AdaptiveVoxelFilter& operator=(AdaptiveVoxelFilter&&) noexcept;

    /// Adaptive filtering of one scan (`in` and `out` may be the same object).
    /// Returns the number of output points. An empty input gives an empty output and leaves the
    /// leaf unchanged.
    std::size_t filter(const PointCloud& in, PointCloud& out);

    /// One pass with a fixed leaf; does not touch the adaptive state. `in` and `out` may alias.
    /// Throws locus::Error if leaf is not a finite value > 0.
    std::size_t voxelize(const PointCloud& in, double leaf, PointCloud& out);

    /// The control law (clamped): leaf * (count / n_desired)^gain; count == 0 keeps the leaf.
    double updatedLeaf(double leaf, std::size_t count) const;

    /// Leaf used for the last scan (initial_leaf before the first scan).
    double leafSize() const { return leaf_; }
    /// Leaf that the next scan will start with.
    double nextLeafSize() const { return nextLeaf_; }
    /// Passes used for the last scan (0 for an empty scan).
    int lastPasses() const { return passes_; }
    /// Restarts the controller at initial_leaf.
    void reset();

    const AdaptiveVoxelFilterParams& params() const { return params_; }

   private:
    struct Bounds
    {
        float min[3] = {0, 0, 0}, max[3] = {0, 0, 0};
        std::size_t finite = 0;  ///< number of finite points
    };
    Bounds computeBounds(const PointCloud& in);
    std::size_t voxelizeInto(const PointCloud& in, double leaf, const Bounds& b, PointCloud& out);
    std::size_t voxelizeChecked(const PointCloud& in, double leaf, const Bounds& b,
                                PointCloud& out);
    std::size_t accumulateHashed(const PointCloud& in, double inv, const std::int64_t c0[3],
                                 std::uint64_t nx, std::uint64_t ny, PointCloud& out);
    void sortCellsFallback(const PointCloud& in, double leaf);

    AdaptiveVoxelFilterParams params_;
    double leaf_ = 0, nextLeaf_ = 0;
    int passes_ = 0;

    // Reused buffers. Fast path: every point's linear key (keys_), an open-addressing table
    // (key -> voxel slot) and per-voxel sums in first-seen order; fallback: sorted cells with run
    // numbers as keys (keys_ again).
    struct VoxelSum
    {
        std::uint64_t key;
        double x, y, z, intensity, time;
        std::uint32_t count;
    };
    void growTable();
    std::vector<std::uint32_t> table_;
    std::vector<VoxelSum> sums_;
    std::vector<Bounds> chunkBounds_;
    std::unique_ptr<ThreadPool> pool_;
    std::vector<std::uint32_t> order_;
    std::vector<std::uint64_t> keys_;
    std::vector<std::uint32_t> idx_;
    struct Cell
    {
        std::int64_t cz, cy, cx;
        std::uint32_t idx;
    };
    std::vector<Cell> cells_;
    PointCloud scratch_;
};

}  // namespace locus
