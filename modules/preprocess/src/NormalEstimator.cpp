#include <locus/common/Error.h>
#include <locus/common/ThreadPool.h>
#include <locus/preprocess/NormalEstimator.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace locus
{
namespace
{
/// Middle / largest eigenvalue ratio below which a neighbourhood is collinear (no normal).
constexpr double kDegenerateRatio = 1e-6;

/// Variance of the normal's tilt towards an in-plane eigenvector of eigenvalue lj, for the normal
/// of eigenvalue l3 <= lj of an m-point neighbourhood (first-order eigenvector perturbation).
double tiltTowards(double lj, double l3, std::size_t m)
{
    const double gap = lj - l3;
    if (!(gap > 0)) return double(kMaxTilt);
    return lj * l3 / (double(m) * gap * gap);
}

/// Neighbourhood covariance about its mean (1/n), in double, points taken relative to the first
/// one for accuracy far from the origin.
Eigen::Matrix3d covarianceOf(const PointCloud& c, const std::uint32_t* idx, std::size_t n)
{
    const Eigen::Vector3d ref = c.pointd(idx[0]);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < n; j++) mean += c.pointd(idx[j]) - ref;
    mean /= double(n);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t j = 0; j < n; j++)
    {
        const Eigen::Vector3d d = c.pointd(idx[j]) - ref - mean;
        cov.noalias() += d * d.transpose();
    }
    return cov / double(n);
}

/// The first n of k nearest neighbours (sorted by distance) inside `radius` when > 0.
std::size_t insideRadius(const float* d2, std::size_t n, double radius)
{
    if (!(radius > 0)) return n;
    const double r2 = radius * radius;
    std::size_t m = 0;
    while (m < n && double(d2[m]) <= r2) m++;
    return m;
}

/// k nearest neighbours of point i, restricted to `radius` when > 0. Returns the count. `chain`
/// (the previous query's answer) bounds the search; it is updated with this one's.
template <class Search>
std::size_t neighbours(const PointCloud& c, const Search& tree, std::size_t i, std::size_t k,
                       double radius, KnnChain& chain, std::uint32_t* idx, float* d2)
{
    const float q[3] = {c.x[i], c.y[i], c.z[i]};
    const std::size_t n = tree.knn(q, k, chain.bound2(q), idx, d2);
    chain.record(q, n, k, d2);
    return insideRadius(d2, n, radius);
}

void requireTree(const PointCloud& cloud, const KdTree& tree, const char* who)
{
    if (!cloud.empty() && (tree.cloud() != &cloud || !tree.valid()))
        throw Error(std::string(who) + ": the k-d tree is not built over this cloud");
}

/// The search must index `cloud` or a cloud with exactly its points in the same order (a copy
/// that differs only in normals).
void requireTree(const PointCloud& cloud, const NeighbourSearch& search, const char* who)
{
    const PointCloud* s = search.searchedCloud();
    if (cloud.empty() || s == &cloud) return;
    if (!s || s->x != cloud.x || s->y != cloud.y || s->z != cloud.z)
        throw Error(std::string(who) + ": the k-d tree is not built over this cloud's points");
}

/// A KdTree as a NeighbourSearch.
class KdTreeSearch final : public NeighbourSearch
{
   public:
    explicit KdTreeSearch(const KdTree& t) : t_(t) {}
    const PointCloud* searchedCloud() const override { return t_.cloud(); }
    std::size_t knn(const float* q, std::size_t k, std::uint32_t* idx, float* d2) const override
    {
        return t_.knn(q, k, idx, d2);
    }
    std::size_t knn(const float* q, std::size_t k, float bound2, std::uint32_t* idx,
                    float* d2) const override
    {
        return t_.knn(q, k, bound2, idx, d2);
    }

   private:
    const KdTree& t_;
};
}  // namespace

NormalEstimator::~NormalEstimator() = default;
NormalEstimator::NormalEstimator(NormalEstimator&&) noexcept = default;
NormalEstimator& NormalEstimator::operator=(NormalEstimator&&) noexcept = default;

NormalEstimator::NormalEstimator(const NormalEstimatorParams& p) : params_(p)
{
    if (p.k < 3) throw Error("NormalEstimator: k must be >= 3, got " + std::to_string(p.k));
    if (!std::isfinite(p.radius) || p.radius < 0)
        throw Error("NormalEstimator: radius must be >= 0, got " + std::to_string(p.radius));
    if (p.threads < 1)
        throw Error("NormalEstimator: threads must be >= 1, got " + std::to_string(p.threads));
    pool_ = std::make_unique<ThreadPool>(p.threads);
}

void NormalEstimator::compute(PointCloud& cloud, const Eigen::Vector3f& viewpoint)
{
    if (cloud.empty())
    {
        tree_ = KdTree();
        compute(cloud, tree_, viewpoint);
        return;
    }
    tree_.build(&cloud);
    compute(cloud, tree_, viewpoint);
}

template <class Search>
bool NormalEstimator::estimateAt(const PointCloud& cloud, const Search& tree, std::size_t i,
                                 PointScratch& w, Eigen::Vector3d& nrm, float& tilt,
                                 float& curvature, float& support) const
{
    const std::size_t m = neighbours(cloud, tree, i, std::size_t(params_.k), params_.radius,
                                     w.chain, w.idx.data(), w.d2.data());
    return estimateFrom(cloud, w.idx.data(), w.d2.data(), m, nrm, tilt, curvature, support);
}

bool NormalEstimator::estimateFrom(const PointCloud& cloud, const std::uint32_t* idx,
                                   const float* d2, std::size_t m, Eigen::Vector3d& nrm,
                                   float& tilt, float& curvature, float& support) const
{
    // PCA of the neighbourhood (class comment); nrm unoriented, tilt and curvature when asked.
    if (m < 3) return false;
    support = std::sqrt(d2[m - 1]);  // knn results are sorted by distance
    const Eigen::Matrix3d cov = covarianceOf(cloud, idx, m);
    if (params_.planar)
    {
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es2;
        es2.computeDirect(cov.topLeftCorner<2, 2>());
        const Eigen::Vector2d ev = es2.eigenvalues();  // ascending
        if (!(ev(1) > 0)) return false;
        const Eigen::Vector2d n2 = es2.eigenvectors().col(0).normalized();
        nrm = Eigen::Vector3d(n2.x(), n2.y(), 0);
        curvature = float(std::max(0.0, ev(0)) / (ev(0) + ev(1)));
        tilt = float(std::min(double(kMaxTilt), tiltTowards(ev(1), std::max(0.0, ev(0)), m)));
        return nrm.allFinite();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov);
    const Eigen::Vector3d ev = es.eigenvalues();  // ascending
    if (!(ev(2) > 0 && ev(1) > kDegenerateRatio * ev(2))) return false;
    nrm = es.eigenvectors().col(0).normalized();
    curvature = float(std::max(0.0, ev(0)) / (ev(0) + ev(1) + ev(2)));
    const double l3 = std::max(0.0, ev(0));
    tilt = float(std::min(double(kMaxTilt), tiltTowards(ev(1), l3, m) + tiltTowards(ev(2), l3, m)));
    return nrm.allFinite();
}

void NormalEstimator::compute(PointCloud& cloud, const KdTree& tree,
                              const Eigen::Vector3f& viewpoint)
{
    cloud.checkConsistent();
    requireTree(cloud, tree, "NormalEstimator");
    const std::size_t n = cloud.size();
    const bool withCurv = params_.compute_curvature;
    const bool withTilt = params_.tilt_variance;
    const bool withSupport = params_.support_radius;
    cloud.nx.resize(n);
    cloud.ny.resize(n);
    cloud.nz.resize(n);
    flags_.assign(n, 0);
    if (withTilt)
        cloud.tilt.assign(n, kMaxTilt);
    else
        cloud.tilt.clear();
    if (withSupport)
        cloud.support.assign(n, std::numeric_limits<float>::infinity());
    else
        cloud.support.clear();
    if (withCurv)
        curvature_.assign(n, 0.0f);
    else
        curvature_.clear();
    const Eigen::Vector3d vp = viewpoint.cast<double>();

    // Fixed contiguous chunks of the tree's leaf order (consecutive queries are neighbours, so
    // each bounds the next one's search: KnnChain); each point's result depends only on its own
    // neighbourhood, so the output is bit-identical for any thread count and order.
    const std::vector<std::uint32_t>& order = tree.leafOrder();
    if (order.size() != n) throw Error("NormalEstimator: the k-d tree does not hold every point");
    pool_->parallelFor(
        n,
        [&](std::size_t begin, std::size_t end)
        {
            PointScratch w(std::size_t(params_.k));  // one small buffer per chunk
            for (std::size_t o = begin; o < end; o++)
            {
                const std::size_t i = order[o];
                const Eigen::Vector3d toView = vp - cloud.pointd(i);
                Eigen::Vector3d nrm;
                float tilt = kMaxTilt, curv = 0.0f, support = 0.0f;
                const bool ok = estimateAt(cloud, tree, i, w, nrm, tilt, curv, support);
                if (ok)
                {
                    if (nrm.dot(toView) < 0) nrm = -nrm;
                    if (withCurv) curvature_[i] = curv;
                    if (withTilt) cloud.tilt[i] = tilt;
                    if (withSupport) cloud.support[i] = support;
                }
                else
                {
                    const double len = toView.norm();
                    nrm = len > 0 ? Eigen::Vector3d(toView / len) : Eigen::Vector3d::UnitZ();
                    flags_[i] = 1;
                }
                cloud.nx[i] = float(nrm.x());
                cloud.ny[i] = float(nrm.y());
                cloud.nz[i] = float(nrm.z());
            }
        });
    degenerateCount_ = std::size_t(std::count(flags_.begin(), flags_.end(), std::uint8_t(1)));
}

std::size_t NormalEstimator::refine(PointCloud& cloud, const KdTree& tree,
                                    const std::vector<std::uint32_t>& which)
{
    requireTree(cloud, tree, "NormalEstimator::refine");
    return refine(cloud, KdTreeSearch(tree), which);
}

std::size_t NormalEstimator::refine(PointCloud& cloud, const NeighbourSearch& tree,
                                    const std::vector<std::uint32_t>& which)
{
    return refineWith(cloud, tree, which, nullptr);
}

std::size_t NormalEstimator::refine(PointCloud& cloud, const NeighbourSearch& search,
                                    const std::vector<std::uint32_t>& which,
                                    const KnownNeighbours& known)
{
    if (known.k() != std::size_t(params_.k) || known.points() != cloud.size())
        throw Error("NormalEstimator::refine: the known neighbours are for k = " +
                    std::to_string(known.k()) + " over " + std::to_string(known.points()) +
                    " points, the estimator has k = " + std::to_string(params_.k) +
                    " and the cloud " + std::to_string(cloud.size()) + " points");
    return refineWith(cloud, search, which, &known);
}

std::size_t NormalEstimator::refine(PointCloud& cloud, const KdTree& tree,
                                    const std::vector<std::uint32_t>& which,
                                    const KnownNeighbours& known)
{
    requireTree(cloud, tree, "NormalEstimator::refine");
    return refine(cloud, KdTreeSearch(tree), which, known);
}

template <class Search>
std::size_t NormalEstimator::refineWith(PointCloud& cloud, const Search& tree,
                                        const std::vector<std::uint32_t>& which,
                                        const KnownNeighbours* known)
{
    cloud.checkConsistent();
    requireTree(cloud, tree, "NormalEstimator::refine");
    if (!cloud.hasNormals() && !cloud.empty())
        throw Error("NormalEstimator::refine: the cloud has no normals to refine");
    const std::size_t n = cloud.size();
    for (const std::uint32_t i : which)
        if (i >= n)
            throw Error("NormalEstimator::refine: index " + std::to_string(i) +
                        " >= " + std::to_string(n) + " points");
    const bool withTilt = params_.tilt_variance && cloud.hasTilt();
    const bool withSupport = params_.support_radius && cloud.hasSupport();
    // Results first, written after every estimate (the neighbourhoods read positions only, but
    // a chunk must not see another chunk's new normals: bit-identical for any thread count).
    refined_.resize(which.size());
    pool_->parallelFor(
        which.size(),
        [&](std::size_t begin, std::size_t end)
        {
            PointScratch w(std::size_t(params_.k));
            for (std::size_t j = begin; j < end; j++)
            {
                Refined& r = refined_[j];
                float curv = 0.0f;
                const std::uint32_t* idx = nullptr;
                const float* d2 = nullptr;
                std::size_t found = 0;
                if (known && known->find(which[j], idx, d2, found))
                {
                    const std::size_t m = insideRadius(d2, found, params_.radius);
                    r.ok = estimateFrom(cloud, idx, d2, m, r.n, r.tilt, curv, r.support);
                    continue;
                }
                r.ok = estimateAt(cloud, tree, which[j], w, r.n, r.tilt, curv, r.support);
            }
        });
    std::size_t changed = 0;
    for (std::size_t j = 0; j < which.size(); j++)
    {
        const Refined& r = refined_[j];
        if (!r.ok) continue;  // a degenerate neighbourhood keeps the normal it had
        const std::uint32_t i = which[j];
        // The new estimate only when it is better determined (smaller tilt variance) and, when
        // the radii are known, also more local: see the header.
        if (withSupport && !(r.support < cloud.support[i])) continue;
        if (withTilt && !(r.tilt < cloud.tilt[i])) continue;
        // No single viewpoint in a map: the sign of the normal the point came with.
        const Eigen::Vector3d old = cloud.normald(i);
        const Eigen::Vector3d nrm = r.n.dot(old) < 0 ? Eigen::Vector3d(-r.n) : r.n;
        cloud.nx[i] = float(nrm.x());
        cloud.ny[i] = float(nrm.y());
        cloud.nz[i] = float(nrm.z());
        if (withTilt) cloud.tilt[i] = r.tilt;
        if (withSupport) cloud.support[i] = r.support;
        changed++;
    }
    return changed;
}

void KnownNeighbours::reset(std::size_t k, std::size_t points)
{
    k_ = k;
    row_.assign(points, -1);
    idx_.clear();
    d2_.clear();
    found_.clear();
}

void KnownNeighbours::add(std::uint32_t i, const std::uint32_t* idx, const float* d2,
                          std::size_t found)
{
    if (i >= row_.size())
        throw Error("KnownNeighbours::add: point " + std::to_string(i) + " of a cloud of " +
                    std::to_string(row_.size()));
    if (found > k_)
        throw Error("KnownNeighbours::add: " + std::to_string(found) +
                    " neighbours, k = " + std::to_string(k_));
    std::size_t r = found_.size();
    if (row_[i] >= 0)
        r = std::size_t(row_[i]);
    else
    {
        row_[i] = std::int32_t(r);
        found_.push_back(0);
        idx_.resize(idx_.size() + k_);
        d2_.resize(d2_.size() + k_);
    }
    std::copy(idx, idx + found, idx_.begin() + std::ptrdiff_t(r * k_));
    std::copy(d2, d2 + found, d2_.begin() + std::ptrdiff_t(r * k_));
    found_[r] = std::uint32_t(found);
}

bool KnownNeighbours::find(std::uint32_t i, const std::uint32_t*& idx, const float*& d2,
                           std::size_t& found) const
{
    if (i >= row_.size() || row_[i] < 0) return false;
    const std::size_t r = std::size_t(row_[i]);
    idx = idx_.data() + r * k_;
    d2 = d2_.data() + r * k_;
    found = found_[r];
    return true;
}

void computeNeighbourhoodCovariances(const PointCloud& cloud, const KdTree& tree, int k,
                                     std::vector<Eigen::Matrix3d>& covs, int threads)
{
    if (threads < 1)
        throw Error("computeNeighbourhoodCovariances: threads must be >= 1, got " +
                    std::to_string(threads));
    ThreadPool pool(threads);
    computeNeighbourhoodCovariances(cloud, tree, k, covs, pool);
}

void computeNeighbourhoodCovariances(const PointCloud& cloud, const KdTree& tree, int k,
                                     std::vector<Eigen::Matrix3d>& covs, ThreadPool& pool)
{
    if (k < 3)
        throw Error("computeNeighbourhoodCovariances: k must be >= 3, got " + std::to_string(k));
    requireTree(cloud, tree, "computeNeighbourhoodCovariances");
    const std::size_t n = cloud.size(), kk = std::size_t(k);
    covs.resize(n);
    pool.parallelFor(
        n,
        [&](std::size_t begin, std::size_t end)
        {
            std::vector<std::uint32_t> idxBuf(kk);  // one small buffer per chunk
            std::vector<float> distBuf(kk);
            std::uint32_t* idx = idxBuf.data();
            float* d2 = distBuf.data();
            KnnChain chain;
            for (std::size_t i = begin; i < end; i++)
            {
                const std::size_t m = neighbours(cloud, tree, i, kk, 0.0, chain, idx, d2);
                covs[i] = m >= 3 ? covarianceOf(cloud, idx, m) : Eigen::Matrix3d::Identity();
            }
        });
}

}  // namespace locus
