#include <locus/common/Error.h>
#include <locus/common/ThreadPool.h>
#include <locus/preprocess/NormalEstimator.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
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

/// k nearest neighbours of point i, restricted to `radius` when > 0. Returns the count.
std::size_t neighbours(const PointCloud& c, const KdTree& tree, std::size_t i, std::size_t k,
                       double radius, std::uint32_t* idx, float* d2)
{
    const float q[3] = {c.x[i], c.y[i], c.z[i]};
    std::size_t n = tree.knn(q, k, idx, d2);
    if (radius > 0)
    {
        // knn results are sorted by distance: keep the prefix inside the radius.
        const double r2 = radius * radius;
        std::size_t m = 0;
        while (m < n && double(d2[m]) <= r2) m++;
        n = m;
    }
    return n;
}

void requireTree(const PointCloud& cloud, const KdTree& tree, const char* who)
{
    if (!cloud.empty() && (tree.cloud() != &cloud || !tree.valid()))
        throw Error(std::string(who) + ": the k-d tree is not built over this cloud");
}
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

void NormalEstimator::compute(PointCloud& cloud, const KdTree& tree,
                              const Eigen::Vector3f& viewpoint)
{
    cloud.checkConsistent();
    requireTree(cloud, tree, "NormalEstimator");
    const std::size_t n = cloud.size();
    const std::size_t k = std::size_t(params_.k);
    const bool withCurv = params_.compute_curvature;
    const bool withTilt = params_.tilt_variance;
    cloud.nx.resize(n);
    cloud.ny.resize(n);
    cloud.nz.resize(n);
    flags_.assign(n, 0);
    if (withTilt)
        cloud.tilt.assign(n, kMaxTilt);
    else
        cloud.tilt.clear();
    if (withCurv)
        curvature_.assign(n, 0.0f);
    else
        curvature_.clear();
    const Eigen::Vector3d vp = viewpoint.cast<double>();

    // Fixed contiguous chunks; each point's result depends only on its own neighbourhood, so the
    // output is bit-identical for any thread count.
    pool_->parallelFor(
        n,
        [&](std::size_t begin, std::size_t end)
        {
            std::vector<std::uint32_t> idxBuf(k);  // one small buffer per chunk
            std::vector<float> distBuf(k);
            std::uint32_t* idx = idxBuf.data();
            float* d2 = distBuf.data();
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es2;
            for (std::size_t i = begin; i < end; i++)
            {
                const Eigen::Vector3d p = cloud.pointd(i);
                const Eigen::Vector3d toView = vp - p;
                Eigen::Vector3d nrm;
                bool ok = false;
                const std::size_t m = neighbours(cloud, tree, i, k, params_.radius, idx, d2);
                if (m >= 3 && params_.planar)
                {
                    es2.computeDirect(covarianceOf(cloud, idx, m).topLeftCorner<2, 2>());
                    const Eigen::Vector2d ev = es2.eigenvalues();  // ascending
                    if (ev(1) > 0)
                    {
                        const Eigen::Vector2d n2 = es2.eigenvectors().col(0).normalized();
                        nrm = Eigen::Vector3d(n2.x(), n2.y(), 0);
                        if (nrm.dot(toView) < 0) nrm = -nrm;
                        ok = nrm.allFinite();
                        if (ok && withCurv)
                            curvature_[i] = float(std::max(0.0, ev(0)) / (ev(0) + ev(1)));
                        if (ok && withTilt)
                            cloud.tilt[i] = float(std::min(
                                double(kMaxTilt), tiltTowards(ev(1), std::max(0.0, ev(0)), m)));
                    }
                }
                else if (m >= 3)
                {
                    es.computeDirect(covarianceOf(cloud, idx, m));
                    const Eigen::Vector3d ev = es.eigenvalues();  // ascending
                    if (ev(2) > 0 && ev(1) > kDegenerateRatio * ev(2))
                    {
                        nrm = es.eigenvectors().col(0).normalized();
                        if (nrm.dot(toView) < 0) nrm = -nrm;
                        ok = nrm.allFinite();
                        if (ok && withCurv)
                            curvature_[i] = float(std::max(0.0, ev(0)) / (ev(0) + ev(1) + ev(2)));
                        if (ok && withTilt)
                        {
                            const double l3 = std::max(0.0, ev(0));
                            cloud.tilt[i] =
                                float(std::min(double(kMaxTilt), tiltTowards(ev(1), l3, m) +
                                                                     tiltTowards(ev(2), l3, m)));
                        }
                    }
                }
                if (!ok)
                {
                    const double len = toView.norm();
                    nrm = len > 0 ? Eigen::Vector3d(toView / len) : Eigen::Vector3d::UnitZ();
                    flags_[i] = 1;
                    if (withCurv) curvature_[i] = 0.0f;
                }
                cloud.nx[i] = float(nrm.x());
                cloud.ny[i] = float(nrm.y());
                cloud.nz[i] = float(nrm.z());
            }
        });
    degenerateCount_ = std::size_t(std::count(flags_.begin(), flags_.end(), std::uint8_t(1)));
}

void computeNeighbourhoodCovariances(const PointCloud& cloud, const KdTree& tree, int k,
                                     std::vector<Eigen::Matrix3d>& covs, int threads)
{
    if (k < 3)
        throw Error("computeNeighbourhoodCovariances: k must be >= 3, got " + std::to_string(k));
    if (threads < 1)
        throw Error("computeNeighbourhoodCovariances: threads must be >= 1, got " +
                    std::to_string(threads));
    requireTree(cloud, tree, "computeNeighbourhoodCovariances");
    const std::size_t n = cloud.size(), kk = std::size_t(k);
    covs.resize(n);
    ThreadPool pool(threads);
    pool.parallelFor(n,
                     [&](std::size_t begin, std::size_t end)
                     {
                         std::vector<std::uint32_t> idxBuf(kk);  // one small buffer per chunk
                         std::vector<float> distBuf(kk);
                         std::uint32_t* idx = idxBuf.data();
                         float* d2 = distBuf.data();
                         for (std::size_t i = begin; i < end; i++)
                         {
                             const std::size_t m = neighbours(cloud, tree, i, kk, 0.0, idx, d2);
                             covs[i] =
                                 m >= 3 ? covarianceOf(cloud, idx, m) : Eigen::Matrix3d::Identity();
                         }
                     });
}

}  // namespace locus
