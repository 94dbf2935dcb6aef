#pragma once
#include <locus/common/KdTree.h>
#include <locus/common/PointCloud.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace locus
{
class ThreadPool;

/// Largest normal tilt variance [rad^2] NormalEstimator reports: an unknown normal.
constexpr float kMaxTilt = 1.0f;

/// Parameters of NormalEstimator (plain values; validated by the constructor).
struct NormalEstimatorParams
{
    int k = 20;           ///< neighbours per point (the point itself included), >= 3
    double radius = 0.0;  ///< [m] 0: pure kNN; > 0: the k nearest that are within radius
    int threads = 1;      ///< worker threads (>= 1, a persistent pool); bit-identical for any count
    bool compute_curvature = false;  ///< also fill curvature() (surface variation)
    /// 2D scanners (issue 16): the normal of the line through the neighbours in the x-y plane
    /// (PCA of x and y only, n_z = 0). The 3D PCA of points that all lie in one plane returns
    /// that plane's normal, (0, 0, 1), for every point.
    bool planar = false;
    /// Also fill PointCloud::tilt: each normal's angular variance from its neighbourhood's own
    /// noise (first-order PCA perturbation, see the class comment). Off: the channel is cleared.
    bool tilt_variance = false;
    /// Also fill PointCloud::support: the radius of each normal's neighbourhood (+inf for a
    /// flagged point), which refine() compares. Off: the channel is cleared.
    bool support_radius = false;
};

/// k-nearest-neighbour answers already found for some points of a cloud (a pass that needed
/// them anyway, e.g. a local map's refinement choosing whom to refine): NormalEstimator::refine
/// uses a point's row instead of searching again. Rows hold exactly what the search answered
/// (KdTree::knn / NeighbourSearch::knn with the estimator's k: nearest first), so the estimate is
/// the same bit for bit.
class KnownNeighbours
{
   public:
    /// Forgets every row; rows of k neighbours for a cloud of `points` points follow.
    void reset(std::size_t k, std::size_t points);
    /// Row of point i: its `found` (<= k) neighbours, nearest first. A point listed twice keeps
    /// the last row.
    void add(std::uint32_t i, const std::uint32_t* idx, const float* d2, std::size_t found);
    /// Point i's row, or false when it has none (or i is outside the cloud given to reset()).
    bool find(std::uint32_t i, const std::uint32_t*& idx, const float*& d2,
              std::size_t& found) const;
    std::size_t k() const { return k_; }
    std::size_t points() const { return row_.size(); }
    std::size_t rows() const { return found_.size(); }

   private:
    std::size_t k_ = 0;
    std::vector<std::int32_t> row_;  // per point: its row, -1 without
    std::vector<std::uint32_t> idx_;
    std::vector<float> d2_;
    std::vector<std::uint32_t> found_;
};

/// LOCUS 2.0, step 5: one unit normal per point from PCA of its k nearest neighbours, computed once
/// per scan and stored in PointCloud::nx/ny/nz (normals then travel with the points).
/// The normal is the eigenvector of the smallest eigenvalue of the neighbourhood covariance
/// (closed-form 3x3 solver in double), oriented towards the viewpoint (the sensor origin).
/// A point with fewer than 3 neighbours, or whose neighbourhood is degenerate (coincident or
/// collinear points: middle eigenvalue < 1e-6 x largest), gets the unit vector pointing to the
/// viewpoint as its normal and is flagged.
///
/// Tilt variance (tilt_variance): with eigenvalues l1 >= l2 >= l3 of the m-point neighbourhood
/// covariance and the residual noise along the normal taken as l3, first-order perturbation of
/// the eigenvector gives the variance of the normal's tilt towards e_j as
/// l_j l3 / (m (l_j - l3)^2), j = 1, 2; the channel holds their sum, at most kMaxTilt (1 rad^2)
/// (and kMaxTilt for flagged points). A neighbourhood on a plane, spread in two directions, has a
/// small tilt; a collinear one (a single lidar ring on a wall, a pole) an unknown normal (l2 ~ l3),
/// whatever its PCA says. 2D (planar): the same with the two eigenvalues of the x-y covariance.
class NormalEstimator
{
   public:
    /// Throws locus::Error on invalid parameters (message names the field).
    explicit NormalEstimator(const NormalEstimatorParams& params = {});
    ~NormalEstimator();
    NormalEstimator(NormalEstimator&&) noexcept;
    NormalEstimator& operator=(NormalEstimator&&) noexcept;

    /// Builds an internal k-d tree over `cloud` (see tree()) and fills its normals.
    void compute(PointCloud& cloud, const Eigen::Vector3f& viewpoint);
    /// Same with a k-d tree the caller already built over `cloud`.
    void compute(PointCloud& cloud, const KdTree& tree, const Eigen::Vector3f& viewpoint);

    /// Estimates again the normals (and tilts, when the cloud has them and tilt_variance is on) of
    /// the points `which` of a cloud that already has normals, from `cloud`'s own neighbourhoods
    /// (`tree` built over it): a local map's points, whose neighbourhoods grow denser than the
    /// scan each came from. Each new normal keeps the sign of the point's old one (a map has no
    /// single viewpoint); a point whose neighbourhood is degenerate keeps its normal and tilt.
    /// The new estimate replaces the old one only where it is better in every respect known:
    /// - with tilts (tilt_variance on and a tilt channel): its tilt variance is smaller (better
    ///   determined: e.g. not a neighbourhood along one or two lidar rings);
    /// - with radii (support_radius on and a support channel): its neighbourhood is strictly
    ///   smaller, i.e. the cloud has grown denser there than the data the normal came from. A
    ///   wider neighbourhood has a smaller noise-only tilt but reaches further over curved or
    ///   other surfaces, a bias the tilt does not model (a map de-duplicated more coarsely than
    ///   the scan was filtered: the better-determined rule alone swaps in such normals).
    /// Returns the number of points refined. Throws locus::Error on an index out of range or a
    /// cloud without normals. Does not touch degenerateFlags() / curvature().
    std::size_t refine(PointCloud& cloud, const KdTree& tree,
                       const std::vector<std::uint32_t>& which);
    /// Same with any index over `cloud`, or over a cloud with exactly the same points in the same
    /// order (e.g. a map snapshot's own tree, for a copy of its cloud).
    std::size_t refine(PointCloud& cloud, const NeighbourSearch& search,
                       const std::vector<std::uint32_t>& which);
    /// Same, taking each listed point's neighbours from `known` where it has a row (the answer
    /// `search` would give: same result) and searching for the others. Throws locus::Error when
    /// `known` was filled for another k or another number of points.
    std::size_t refine(PointCloud& cloud, const NeighbourSearch& search,
                       const std::vector<std::uint32_t>& which, const KnownNeighbours& known);
    std::size_t refine(PointCloud& cloud, const KdTree& tree,
                       const std::vector<std::uint32_t>& which, const KnownNeighbours& known);

    /// Number of flagged points (too few neighbours or degenerate neighbourhood) in the last call.
    std::size_t degenerateCount() const { return degenerateCount_; }
    /// Per-point flags of the last call (1 = flagged).
    const std::vector<std::uint8_t>& degenerateFlags() const { return flags_; }
    /// Surface variation lambda_min / (lambda_0 + lambda_1 + lambda_2) in [0, 1/3] per point
    /// (0 = perfectly planar; 0 for flagged points); empty unless compute_curvature.
    const std::vector<float>& curvature() const { return curvature_; }
    /// The tree built by compute(cloud, viewpoint): valid while that cloud's points are unchanged
    /// and until releaseTree().
    const KdTree& tree() const { return tree_; }
    /// Hands that tree over (the next compute(cloud, viewpoint) builds a new one): a consumer that
    /// indexes the same points (the scan-to-scan target) need not build it again.
    KdTree releaseTree() { return std::move(tree_); }

    const NormalEstimatorParams& params() const { return params_; }

   private:
    /// Per-chunk neighbour buffers.
    struct PointScratch
    {
        explicit PointScratch(std::size_t k) : idx(k), d2(k) {}
        std::vector<std::uint32_t> idx;
        std::vector<float> d2;
        KnnChain chain;  // the chunk's previous query
    };
    /// PCA normal (unoriented), tilt variance and curvature of point i; false when it has fewer
    /// than 3 neighbours or a degenerate neighbourhood.
    template <class Search>
    bool estimateAt(const PointCloud& cloud, const Search& tree, std::size_t i, PointScratch& w,
                    Eigen::Vector3d& nrm, float& tilt, float& curvature, float& support) const;
    /// The same from the k nearest neighbours of the point (`found` of them, nearest first).
    bool estimateFrom(const PointCloud& cloud, const std::uint32_t* idx, const float* d2,
                      std::size_t found, Eigen::Vector3d& nrm, float& tilt, float& curvature,
                      float& support) const;
    template <class Search>
    std::size_t refineWith(PointCloud& cloud, const Search& search,
                           const std::vector<std::uint32_t>& which, const KnownNeighbours* known);
    struct Refined
    {
        Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
        float tilt = kMaxTilt;
        float support = 0.0f;
        bool ok = false;
    };
    std::vector<Refined> refined_;  // refine(): results before they are written
    NormalEstimatorParams params_;
    KdTree tree_;
    std::vector<std::uint8_t> flags_;
    std::vector<float> curvature_;
    std::size_t degenerateCount_ = 0;
    std::unique_ptr<ThreadPool> pool_;  // persistent workers (threads - 1 of them)
};

/// Covariance (1/n normalisation, about the neighbourhood mean, in double) of the k nearest
/// neighbours of every point of `cloud` (the point itself included), for classic GICP (Segal et
/// al.). Points with fewer than 3 neighbours get the identity. `tree` must be built over `cloud`.
/// Multi-threaded over fixed contiguous chunks on `pool`; bit-identical for any thread count.
void computeNeighbourhoodCovariances(const PointCloud& cloud, const KdTree& tree, int k,
                                     std::vector<Eigen::Matrix3d>& covs, ThreadPool& pool);
/// The same on a pool of `threads` (>= 1) made for this call (one-off callers and tests).
void computeNeighbourhoodCovariances(const PointCloud& cloud, const KdTree& tree, int k,
                                     std::vector<Eigen::Matrix3d>& covs, int threads = 1);

}  // namespace locus
