#include <ceres/ceres.h>
#include <locus/common/Error.h>
#include <locus/common/KdTree.h>
#include <locus/preprocess/NormalEstimator.h>
#include <locus/registration/GicpCovariance.h>
#include <locus/registration/Registration.h>
#include <locus/registration/Se3Manifold.h>
#include <locus/registration/TangentOffset.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

namespace locus
{
namespace
{
Eigen::Matrix3d skew(const Eigen::Vector3d& v)
{
    Eigen::Matrix3d S;
    S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return S;
}

/// IRLS weight for a squared whitened residual e2 (robust kernels as in Zhang's M-estimator notes).
double robustWeight(RobustLoss loss, double e2, double c)
{
    switch (loss)
    {
        case RobustLoss::None:
            return 1.0;
        case RobustLoss::Huber:
        {
            const double e = std::sqrt(e2);
            return e <= c ? 1.0 : c / e;
        }
        case RobustLoss::Cauchy:
            return 1.0 / (1.0 + e2 / (c * c));
        case RobustLoss::GemanMcClure:
        {
            const double d = c * c + e2;
            return (c * c * c * c) / (d * d);
        }
    }
    return 1.0;
}

/// One correspondence, frozen during an outer iteration: source point a (source frame), target
/// point b and the information M = (C_b + R C_a R^T)^-1 (times the robust weight); point-to-plane:
/// M = n n^T. The cost of the match is r^T M r with r = b - R a - t.
struct Match
{
    Eigen::Vector3d a, b;
    Eigen::Matrix3d M;
    std::uint32_t target = 0;  ///< index of b in the target (its normal: the plane information)
    double e2 = 0;             ///< r^T M r at association (before the robust weight)
    double distance = 0;       ///< |b - (R a + t)| at association
};

using Mat13 = Eigen::Matrix<double, 13, 13>;

/// With correspondences frozen, the GICP cost sum_i r_i^T M_i r_i, r_i = b_i - R a_i - t (Segal et
/// al. 2009, eq. 2) is an exact quadratic form theta^T Q theta in theta = [vec(R); t; 1] (13
/// numbers):
///   Q_RR = sum (a a^T) (x) M,  Q_Rt = sum a (x) M,  Q_R1 = -sum a (x) M b,
///   Q_tt = sum M,  Q_t1 = -sum M b,  Q_11 = sum b^T M b.
/// Accumulating Q is O(n) once per outer iteration; Ceres then minimises |U theta(q, t)|^2 with
/// Q = U^T U (13 residuals), so every Levenberg-Marquardt iteration costs O(1) instead of O(n).
/// Partial sums are taken over fixed chunks of matches and added in chunk order, so Q (and the
/// whole result) is bit-identical for any thread count.
void accumulateQuadraticForm(const std::vector<Match>& perPoint,
                             const std::vector<std::uint32_t>& matches, ThreadPool& pool,
                             std::vector<Mat13>& partial, Mat13& Q)
{
    constexpr std::size_t kChunk = 256;
    const std::size_t nChunks = (matches.size() + kChunk - 1) / kChunk;
    partial.resize(nChunks);
    pool.parallelFor(
        nChunks,
        [&](std::size_t cb, std::size_t ce)
        {
            for (std::size_t c = cb; c < ce; c++)
            {
                Mat13 S = Mat13::Zero();
                const std::size_t e = std::min(matches.size(), (c + 1) * kChunk);
                for (std::size_t i = c * kChunk; i < e; i++)
                {
                    const Match& m = perPoint[matches[i]];
                    const Eigen::Matrix3d& M = m.M;
                    const Eigen::Vector3d Mb = M * m.b;
                    const Eigen::Vector3d& a = m.a;
                    for (int j = 0; j < 3; j++)
                    {
                        for (int k = j; k < 3; k++)
                            S.block<3, 3>(3 * j, 3 * k) += (a[j] * a[k]) * M;
                        S.block<3, 3>(3 * j, 9) += a[j] * M;
                        S.block<3, 1>(3 * j, 12) -= a[j] * Mb;
                    }
                    S.block<3, 3>(9, 9) += M;
                    S.block<3, 1>(9, 12) -= Mb;
                    S(12, 12) += m.b.dot(Mb);
                }
                partial[c] = S;
            }
        },
        1);  // ~40 chunks of 256 matches each: worth splitting
    Q.setZero();
    for (const Mat13& S : partial) Q += S;
    // Only the upper block triangle was accumulated: mirror it.
    Q.triangularView<Eigen::StrictlyLower>() = Q.transpose().triangularView<Eigen::StrictlyLower>();
}

/// Ceres cost |U theta(q, t)|^2 over the 7-number pose [t, q] (one residual block, 13 residuals).
class QuadraticGicpCost final : public ceres::SizedCostFunction<13, 7>
{
   public:
    Eigen::Matrix<double, 13, 13, Eigen::RowMajor> U;

    bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override
    {
        const double* p = params[0];
        const double x = p[3], y = p[4], z = p[5], w = p[6];
        Eigen::Matrix<double, 13, 1> theta;
        // vec(R) column-major, R from the unit quaternion (kept unit by Se3Manifold).
        theta << 1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y),
            2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x), 2 * (x * z + w * y),
            2 * (y * z - w * x), 1 - 2 * (x * x + y * y), p[0], p[1], p[2], 1.0;
        Eigen::Map<Eigen::Matrix<double, 13, 1>> r(residuals);
        r = U * theta;
        if (jacobians && jacobians[0])
        {
            // d theta / d [t, q(x y z w)]
            Eigen::Matrix<double, 13, 7> D = Eigen::Matrix<double, 13, 7>::Zero();
            D.block<3, 3>(9, 0).setIdentity();
            D.block<9, 4>(0, 3) << 0, -4 * y, -4 * z, 0,  //
                2 * y, 2 * x, 2 * w, 2 * z,               //
                2 * z, -2 * w, 2 * x, -2 * y,             //
                2 * y, 2 * x, -2 * w, -2 * z,             //
                -4 * x, 0, -4 * z, 0,                     //
                2 * w, 2 * z, 2 * y, 2 * x,               //
                2 * z, 2 * w, 2 * x, 2 * y,               //
                -2 * w, 2 * z, 2 * y, -2 * x,             //
                -4 * x, -4 * y, 0, 0;
            Eigen::Map<Eigen::Matrix<double, 13, 7, Eigen::RowMajor>> J(jacobians[0]);
            J = U * D;
        }
        return true;
    }
};

/// Soft motion prior over the pose [t, q] (6 residuals, automatic differentiation):
/// r = [(t - t_p) / sigma_t; 2 vec(q_p^-1 q) / sigma_r], the rotation part being the rotation
/// vector of q_p^-1 q to first order (sign chosen so that its scalar part is >= 0).
struct MotionPriorResidual
{
    Eigen::Vector3d tp;
    Eigen::Quaterniond qp;
    double invSigmaT, invSigmaR;

    template <class T>
    bool operator()(const T* x, T* r) const
    {
        for (int k = 0; k < 3; k++) r[k] = (x[k] - T(tp[k])) * T(invSigmaT);
        // q_d = conj(q_p) * q, Hamilton product; x = [t, qx qy qz qw]
        const T px = T(-qp.x()), py = T(-qp.y()), pz = T(-qp.z()), pw = T(qp.w());
        const T qx = x[3], qy = x[4], qz = x[5], qw = x[6];
        T dw = pw * qw - px * qx - py * qy - pz * qz;
        T dx = pw * qx + px * qw + py * qz - pz * qy;
        T dy = pw * qy - px * qz + py * qw + pz * qx;
        T dz = pw * qz + px * qy - py * qx + pz * qw;
        const T s = dw < T(0) ? T(-2.0 * invSigmaR) : T(2.0 * invSigmaR);
        r[3] = s * dx;
        r[4] = s * dy;
        r[5] = s * dz;
        return true;
    }
};

/// Gravity prior over the rotation of [t, q] (3 residuals): r = (R(q)^T u_target - u_source) /
/// sigma; for unit vectors its norm is the tilt angle between them to first order (the component
/// along u is of second order), so it constrains roll and pitch and leaves yaw free.
struct GravityResidual
{
    Eigen::Vector3d upTarget, upSource;
    double invSigma;

    template <class T>
    bool operator()(const T* x, T* r) const
    {
        const T qx = x[3], qy = x[4], qz = x[5], qw = x[6];
        // R^T u with R from the unit quaternion: rotate u by the conjugate quaternion.
        const T ux = T(upTarget.x()), uy = T(upTarget.y()), uz = T(upTarget.z());
        const T cx = -qx, cy = -qy, cz = -qz;
        // v = u + 2 w (c x u) + 2 c x (c x u)
        const T tx = T(2) * (cy * uz - cz * uy);
        const T ty = T(2) * (cz * ux - cx * uz);
        const T tz = T(2) * (cx * uy - cy * ux);
        const T vx = ux + qw * tx + (cy * tz - cz * ty);
        const T vy = uy + qw * ty + (cz * tx - cx * tz);
        const T vz = uz + qw * tz + (cx * ty - cy * tx);
        r[0] = (vx - T(upSource.x())) * T(invSigma);
        r[1] = (vy - T(upSource.y())) * T(invSigma);
        r[2] = (vz - T(upSource.z())) * T(invSigma);
        return true;
    }
};

/// The pose with its roll and pitch dropped (rotation about z by its heading), z kept.
Eigen::Isometry3d levelled(const Eigen::Isometry3d& T)
{
    const Eigen::Vector3d x = T.linear().col(0);
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() =
        Eigen::AngleAxisd(std::atan2(x.y(), x.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    out.translation() = T.translation();
    return out;
}

double rotationAngle(const Eigen::Matrix3d& R)
{
    return Eigen::AngleAxisd(R).angle();
}
/// Nearest target point to q within sqrt(maxD2), the search bounded by the distance to `hint` (the
/// point's match in the previous outer iteration; -1: none). The nearest point is no farther than
/// the hint, so the bound (with a relative slack for round-off) only prunes subtrees that cannot
/// hold it: the answer is the unbounded search's, found after visiting far fewer nodes once the
/// pose has nearly converged. Falls back to the hint if round-off made the bounded search miss.
bool nearestFrom(const RegistrationTarget& target, const float* q, float maxD2, std::int32_t hint,
                 std::uint32_t& idx, float& d2)
{
    if (hint < 0) return target.nearest(q, maxD2, idx, d2);
    const Eigen::Vector3d h = target.point(std::uint32_t(hint));
    const float dx = q[0] - float(h.x()), dy = q[1] - float(h.y()), dz = q[2] - float(h.z());
    const float hd2 = dx * dx + dy * dy + dz * dz;
    if (!(hd2 <= maxD2)) return target.nearest(q, maxD2, idx, d2);
    if (target.nearest(q, std::min(maxD2, hd2 * 1.0001f), idx, d2)) return true;
    idx = std::uint32_t(hint);
    d2 = hd2;
    return true;
}

/// One call's inputs, as the steps below read them.
struct AlignInputs
{
    const PointCloud& source;
    const std::vector<Eigen::Matrix3d>* sourceCovariances;  // ClassicGicp only
    const RegistrationTarget& target;
    const RegistrationParams& p;
};

/// The Ceres problem's extra residual blocks for the priors (owned here, not by the problem).
struct PriorCosts
{
    std::unique_ptr<ceres::CostFunction> motion, gravity;

    PriorCosts(const RegistrationPriors& priors)
    {
        if (priors.motion && priors.motion->sigmaTranslation > 0 &&
            priors.motion->sigmaRotation > 0)
        {
            const PosePrior& m = *priors.motion;
            motion.reset(new ceres::AutoDiffCostFunction<MotionPriorResidual, 6, 7>(
                new MotionPriorResidual{m.pose.translation(), Eigen::Quaterniond(m.pose.linear()),
                                        1.0 / m.sigmaTranslation, 1.0 / m.sigmaRotation}));
        }
        if (priors.gravity && priors.gravity->sigma > 0)
            gravity.reset(
                new ceres::AutoDiffCostFunction<GravityResidual, 3, 7>(new GravityResidual{
                    priors.gravity->upTarget.normalized(), priors.gravity->upSource.normalized(),
                    1.0 / priors.gravity->sigma}));
    }
};

/// Degrees of freedom of one match's whitened residual e^2 = r^T M r.
int residualDimension(const RegistrationParams& p)
{
    const bool alongNormal = p.residual == ResidualType::PointToPlane ||
                             (p.residual == ResidualType::NormalGicp && p.normalDistanceOnly);
    return alongNormal ? 1 : 3;
}

double elapsedMsSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

RegistrationSource::RegistrationSource(const PointCloud& cloud,
                                       std::vector<Eigen::Matrix3d> covariances)
    : cloud_(&cloud), covariances_(std::move(covariances)), haveCovariances_(true)
{
    if (covariances_.size() != cloud.size())
        throw Error("RegistrationSource: " + std::to_string(covariances_.size()) +
                    " covariances for " + std::to_string(cloud.size()) + " points");
}

const std::vector<Eigen::Matrix3d>& RegistrationSource::covariances(int k, double eps,
                                                                    ThreadPool& pool) const
{
    if (!haveCovariances_)
    {
        if (!cloud_->empty())
        {
            KdTree tree(cloud_);
            computeNeighbourhoodCovariances(*cloud_, tree, k, covariances_, pool);
            for (auto& C : covariances_) C = regularizeCovariance(C, eps);
        }
        haveCovariances_ = true;
    }
    return covariances_;
}

std::vector<Eigen::Matrix3d> RegistrationSource::releaseCovariances()
{
    haveCovariances_ = false;
    return std::move(covariances_);
}

std::shared_ptr<const RegistrationTarget> NeighbourhoodCovarianceCache::withCovariances(
    const std::shared_ptr<const RegistrationTarget>& target, int k, double eps, int threads)
{
    if (threads < 1)
        throw Error("NeighbourhoodCovarianceCache: threads must be >= 1, got " +
                    std::to_string(threads));
    if (target.get() == base_.get() && withCovariances_) return withCovariances_;
    base_ = target;
    const PointCloud* cloud = target ? target->pointCloud() : nullptr;
    if (!cloud)
    {
        withCovariances_ = target;  // covariances from the normals
        return target;
    }
    std::vector<Eigen::Matrix3d> covs;
    if (!cloud->empty())
    {
        if (!pool_ || pool_->threads() != threads) pool_ = std::make_unique<ThreadPool>(threads);
        KdTree tree(cloud);
        computeNeighbourhoodCovariances(*cloud, tree, k, covs, *pool_);
        for (auto& C : covs) C = regularizeCovariance(C, eps);
    }
    withCovariances_ = std::make_shared<TargetWithCovariances>(target, std::move(covs));
    return withCovariances_;
}

/// The steps of one registration (Segal et al. 2009 with the LOCUS 2.0 covariances): associate
/// (correspondences and their frozen information matrices), accumulate (the exact quadratic
/// form), solve (Ceres on SE(3) with the priors), summarize (cost, Hessian, degeneracy,
/// covariance at the solution). Buffers are kept across calls.
struct Registration::Impl
{
    std::vector<std::int32_t> corr;      // per source point: target index or -1
    std::vector<Match> perPoint;         // per source point (valid where corr >= 0)
    std::vector<std::uint32_t> matches;  // the matched source points (perPoint[i]), in order
    std::vector<double> residuals2;      // scratch: the matches' e^2 for the robust scale
    std::vector<Mat13> partial;          // per-chunk sums of the quadratic form
    // This alignment's iterations (cycle detection): the poses associated, and their
    // correspondence sets as hashes.
    std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> visited;
    std::vector<std::uint64_t> associations;

    /// FNV-1a hash of corr (which target point each source point matched, or none).
    std::uint64_t correspondenceHash() const
    {
        std::uint64_t h = 1469598103934665603ull;
        for (const std::int32_t c : corr)
        {
            h ^= static_cast<std::uint32_t>(c);
            h *= 1099511628211ull;
        }
        return h;
    }
    QuadraticGicpCost cost;
    Se3Manifold manifold;
    PlanarSe3Manifold planarManifold;

    bool associate(const AlignInputs& in, const Eigen::Isometry3d& T, bool warm, ThreadPool& pool,
                   RegistrationResult& res);
    void matchOne(const AlignInputs& in, std::size_t i, const Eigen::Matrix3d& R,
                  const Eigen::Vector3d& pa, std::uint32_t idx);
    /// One Levenberg-Marquardt solve of the frozen problem from T; returns the new pose.
    Eigen::Isometry3d solve(const Eigen::Isometry3d& T, const PriorCosts& priors,
                            const ceres::Solver::Options& opts, bool planar);
    void summarize(const AlignInputs& in, const RegistrationPriors& priors,
                   RegistrationResult& res) const;
};

void Registration::Impl::matchOne(const AlignInputs& in, std::size_t i, const Eigen::Matrix3d& R,
                                  const Eigen::Vector3d& pa, std::uint32_t idx)
{
    const RegistrationParams& p = in.p;
    Match& m = perPoint[i];
    m.a = in.source.pointd(i);
    m.b = in.target.point(idx);
    m.target = idx;
    m.distance = (m.b - pa).norm();
    if (p.residual == ResidualType::PointToPlane)
    {
        const Eigen::Vector3d nb = in.target.normal(idx);
        m.M = nb * nb.transpose();
    }
    else
    {
        const double eps = p.covarianceEpsilon;
        Eigen::Matrix3d Ca, Cb;
        if (p.residual == ResidualType::NormalGicp)
        {
            const Eigen::Vector3d na = in.source.normald(i), nb = in.target.normal(idx);
            const double ta = p.normalTilt && in.source.hasTilt() ? double(in.source.tilt[i]) : 0;
            const double tb = p.normalTilt ? in.target.normalTilt(idx) : 0;
            if (ta > 0 || tb > 0)
            {
                // RegistrationParams::normalTilt: each normal's own uncertainty at this offset
                const double d2 = (pa - m.b).squaredNorm();
                Ca = covarianceFromTiltedNormal(na, eps, ta, d2);
                Cb = covarianceFromTiltedNormal(nb, eps, tb, d2);
            }
            else
            {
                Ca = covarianceFromNormal(na, eps);
                Cb = covarianceFromNormal(nb, eps);
            }
        }
        else
        {
            Ca = (*in.sourceCovariances)[i];
            const Eigen::Matrix3d* cb = in.target.covariance(idx);
            Cb = cb ? *cb : covarianceFromNormal(in.target.normal(idx), eps);
        }
        const Eigen::Matrix3d S = Cb + R * Ca * R.transpose();
        if (p.normalDistanceOnly && p.residual == ResidualType::NormalGicp)
        {
            // RegistrationParams::normalDistanceOnly: n^T r ~ N(0, n^T S n), the in-plane part
            // of r marginalised out (n^T S n >= 2 eps > 0).
            const Eigen::Vector3d nb = in.target.normal(idx);
            m.M = nb * nb.transpose() / nb.dot(S * nb);
        }
        else
            m.M = S.inverse();  // S is symmetric positive definite (eps > 0): closed-form 3x3
    }
    if (p.robustLoss != RobustLoss::None)
    {
        const Eigen::Vector3d r = m.b - pa;
        m.e2 = r.dot(m.M * r);
        // with a scale from the residuals the weights wait for all of them (associate)
        if (!p.robustScaleFromResiduals) m.M *= robustWeight(p.robustLoss, m.e2, p.robustScale);
    }
}

bool Registration::Impl::associate(const AlignInputs& in, const Eigen::Isometry3d& T, bool warm,
                                   ThreadPool& pool, RegistrationResult& res)
{
    // Correspondences for pose T with the whitening of each frozen (GICP: M_i uses R of T). When
    // warm, each point's search starts bounded by its previous match.
    const std::size_t n = in.source.size();
    const double gate2 = in.p.maxCorrespondenceDistance * in.p.maxCorrespondenceDistance;
    const double gain2 = in.p.gateRangeGain * in.p.gateRangeGain;
    const double cap2 =
        in.p.gateMax > 0 ? in.p.gateMax * in.p.gateMax : std::numeric_limits<double>::infinity();
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d tt = T.translation();
    pool.parallelFor(n,
                     [&](std::size_t b, std::size_t e)
                     {
                         for (std::size_t i = b; i < e; i++)
                         {
                             const Eigen::Vector3d a = in.source.pointd(i);
                             const float maxD2 = static_cast<float>(
                                 std::min(cap2, gate2 + gain2 * a.squaredNorm()));
                             const Eigen::Vector3d pa = R * a + tt;
                             const float q[3] = {float(pa.x()), float(pa.y()), float(pa.z())};
                             std::uint32_t idx;
                             float d2;
                             if (!nearestFrom(in.target, q, maxD2, warm ? corr[i] : -1, idx, d2))
                             {
                                 corr[i] = -1;
                                 continue;
                             }
                             matchOne(in, i, R, pa, idx);
                             corr[i] = static_cast<std::int32_t>(idx);
                         }
                     });
    matches.clear();
    double sumDist = 0;
    for (std::size_t i = 0; i < n; i++)
        if (corr[i] >= 0)
        {
            matches.push_back(static_cast<std::uint32_t>(i));
            sumDist += perPoint[i].distance;  // summed in source order: any thread count
        }
    if (in.p.robustLoss != RobustLoss::None && in.p.robustScaleFromResiduals && !matches.empty())
    {
        // the robust residual sigma of this association: the median e^2 over that of chi^2(3)
        // (chi^2(1) for residuals along a normal)
        residuals2.resize(matches.size());
        for (std::size_t k = 0; k < matches.size(); k++) residuals2[k] = perPoint[matches[k]].e2;
        const auto mid = residuals2.begin() + std::ptrdiff_t(residuals2.size() / 2);
        std::nth_element(residuals2.begin(), mid, residuals2.end());
        const double chi2Median = residualDimension(in.p) == 1 ? 0.4549 : 2.366;
        const double sigma = std::sqrt(std::max(*mid, 1e-18) / chi2Median);
        const double c = in.p.robustScale * sigma;
        for (const std::uint32_t i : matches)
        {
            Match& m = perPoint[i];
            m.M *= robustWeight(in.p.robustLoss, m.e2, c);
        }
    }
    res.correspondences = matches.size();
    res.meanDistance = matches.empty() ? 0.0 : sumDist / matches.size();
    return matches.size() >= static_cast<std::size_t>(std::max(in.p.minCorrespondences, 6));
}

Eigen::Isometry3d Registration::Impl::solve(const Eigen::Isometry3d& T, const PriorCosts& priors,
                                            const ceres::Solver::Options& opts, bool planar)
{
    double x[7];
    const Eigen::Quaterniond q(T.linear());
    x[0] = T.translation().x();
    x[1] = T.translation().y();
    x[2] = T.translation().z();
    x[3] = q.x();
    x[4] = q.y();
    x[5] = q.z();
    x[6] = q.w();
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.enable_fast_removal = false;
    ceres::Problem problem(po);
    problem.AddResidualBlock(&cost, nullptr, x);
    if (priors.motion) problem.AddResidualBlock(priors.motion.get(), nullptr, x);
    if (priors.gravity) problem.AddResidualBlock(priors.gravity.get(), nullptr, x);
    problem.SetManifold(x, planar ? static_cast<ceres::Manifold*>(&planarManifold) : &manifold);
    ceres::Solver::Summary summary;
    ceres::Solve(opts, &problem, &summary);

    Eigen::Isometry3d Tn = Eigen::Isometry3d::Identity();
    Tn.linear() = Eigen::Quaterniond(x[6], x[3], x[4], x[5]).normalized().toRotationMatrix();
    Tn.translation() = Eigen::Vector3d(x[0], x[1], x[2]);
    return Tn;
}

void Registration::Impl::summarize(const AlignInputs& in, const RegistrationPriors& priors,
                                   RegistrationResult& res) const
{
    const RegistrationParams& p = in.p;
    const std::size_t n = in.source.size();
    const Eigen::Matrix3d R = res.T.linear();
    const Eigen::Vector3d tt = res.T.translation();
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 6> Hn = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    double sumE2 = 0, sumDist = 0;
    for (const std::uint32_t i : matches)
    {
        const Match& m = perPoint[i];
        const Eigen::Vector3d Ra = R * m.a;
        const Eigen::Vector3d r = m.b - Ra - tt;
        const Eigen::Vector3d Mr = m.M * r;
        sumE2 += r.dot(Mr);
        sumDist += r.norm();
        // Tangent Jacobian of r w.r.t. the manifold perturbation [rho, phi] (t + rho, Exp(phi) R):
        // J = [-I, [Ra]x], H += J^T M J.
        Eigen::Matrix<double, 3, 6> J;
        J.leftCols<3>() = -Eigen::Matrix3d::Identity();
        J.rightCols<3>() = skew(Ra);
        H.noalias() += J.transpose() * (m.M * J);
        // the same along the target normal only (its information n^T M n)
        const Eigen::Vector3d nb = in.target.normal(m.target);
        const Eigen::Matrix<double, 1, 6> Jn = nb.transpose() * J;
        Hn.noalias() += Jn.transpose() * (nb.dot(m.M * nb)) * Jn;
        scatter.noalias() += nb * nb.transpose();  // the matched target normals' scatter
    }
    if (p.planar)
    {
        // z, roll and pitch are held by the manifold: they carry no information (and get zero
        // covariance below), the planar directions keep theirs.
        for (const int k : {2, 3, 4})
        {
            H.row(k).setZero();
            H.col(k).setZero();
            Hn.row(k).setZero();
            Hn.col(k).setZero();
        }
    }
    const std::size_t m = matches.size();
    res.meanDistance = sumDist / double(m);
    res.finalCost = sumE2 / m;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> esN(scatter / double(m));
    res.normalScatterEigenvalues = esN.eigenvalues();
    res.normalScatterEigenvectors = esN.eigenvectors();
    res.inlierRatio = double(m) / n;
    res.hessian = H;
    res.planeHessian = Hn;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(H);
    res.hessianEigenvalues = es.eigenvalues();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> esT(H.topLeftCorner<3, 3>());
    res.translationEigenvalues = esT.eigenvalues();
    res.weakestTranslationDirection = esT.eigenvectors().col(0);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> esR(H.bottomRightCorner<3, 3>());
    res.rotationEigenvalues = esR.eigenvalues();
    if (p.planar)
    {
        // Degeneracy within the plane: the x-y block (z has no information by construction).
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> esXY(H.topLeftCorner<2, 2>());
        res.translationEigenvalues =
            Eigen::Vector3d(0, esXY.eigenvalues()(0), esXY.eigenvalues()(1));
        res.weakestTranslationDirection =
            Eigen::Vector3d(esXY.eigenvectors()(0, 0), esXY.eigenvectors()(1, 0), 0);
        res.conditionNumber = esXY.eigenvalues()(1) / std::max(esXY.eigenvalues()(0), 1e-12);
    }
    else
        res.conditionNumber =
            res.translationEigenvalues(2) / std::max(res.translationEigenvalues(0), 1e-12);
    const double dof = double(residualDimension(p)) * m - 6.0;
    const double sigma2 = dof > 0 ? sumE2 / dof : 1.0;
    res.residualVariance = sigma2;
    // With the motion prior the estimate is the maximum a posteriori of lidar information H (the
    // GICP model taken as calibrated, as in the optimisation) plus the prior's information (to
    // first order its Jacobian in the tangent [rho, phi] is diag(I / sigma_t, R_p^T / sigma_r)).
    // Without it, the Hessian is scaled by the residual variance.
    Eigen::Matrix<double, 6, 6> Hpost = H / sigma2;
    const bool withPrior =
        priors.motion && priors.motion->sigmaTranslation > 0 && priors.motion->sigmaRotation > 0;
    if (withPrior)
    {
        const double st = priors.motion->sigmaTranslation, sr = priors.motion->sigmaRotation;
        Hpost = H;
        Hpost.topLeftCorner<3, 3>() += Eigen::Matrix3d::Identity() / (st * st);
        Hpost.bottomRightCorner<3, 3>() += Eigen::Matrix3d::Identity() / (sr * sr);
    }
    if (p.planar)
        for (const int k : {2, 3, 4})
        {
            Hpost.row(k).setZero();
            Hpost.col(k).setZero();
        }
    res.covariance = Hpost.completeOrthogonalDecomposition().pseudoInverse();
}

namespace
{
/// The MAP pose's offset from the prior in the registration tangent (t + rho, Exp(phi) R) and the
/// plane information, both whitened by the prior sigmas w: z = w^-1 offset, G = w H_plane w.
struct WhitenedAgainstPrior
{
    Eigen::Matrix<double, 6, 1> w, z;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> planeInfo;
};

std::optional<WhitenedAgainstPrior> whitenedAgainstPrior(const RegistrationResult& r,
                                                         const PosePrior& prior)
{
    const double st = prior.sigmaTranslation, sr = prior.sigmaRotation;
    if (!(st > 0 && sr > 0) || !r.valid) return std::nullopt;
    WhitenedAgainstPrior out;
    out.w << st, st, st, sr, sr, sr;
    out.z = tangentOffset(r.T, prior.pose).cwiseQuotient(out.w);
    out.planeInfo.compute(out.w.asDiagonal() * r.planeHessian * out.w.asDiagonal());
    return out;
}
}  // namespace

PriorInnovation priorInnovation(const RegistrationResult& r, const PosePrior& prior, bool lidarOnly)
{
    PriorInnovation out;
    const auto wp = whitenedAgainstPrior(r, prior);
    if (!wp) return out;
    const auto& es = wp->planeInfo;
    const double s2 = r.residualVariance;
    for (int i = 0; i < 6; i++)
    {
        const double g = es.eigenvalues()(i);
        if (!(g >= 1.0)) continue;
        const double zi = es.eigenvectors().col(i).dot(wp->z);
        const double k = lidarOnly ? 1.0 : 1.0 + 1.0 / g;
        out.d2 += k * k * zi * zi / (1.0 + s2 / g);
        out.dof++;
    }
    // chi-square 99.9 % quantiles, 1..6 degrees of freedom
    static constexpr double kChi2[7] = {0, 10.828, 13.816, 16.266, 18.467, 20.515, 22.458};
    out.consistent = out.d2 <= kChi2[out.dof];
    return out;
}

int holdUnobservedDirections(RegistrationResult& r, const PosePrior& prior)
{
    const auto wp = whitenedAgainstPrior(r, prior);
    if (!wp) return 0;
    const auto& es = wp->planeInfo;
    int held = 0;
    Eigen::Matrix<double, 6, 1> zk = Eigen::Matrix<double, 6, 1>::Zero();
    for (int i = 0; i < 6; i++)
    {
        const Eigen::Matrix<double, 6, 1> u = es.eigenvectors().col(i);
        const double g = std::max(0.0, es.eigenvalues()(i));
        if (g < 1.0) held++;
        zk += std::min(1.0, g) * u.dot(wp->z) * u;
    }
    if (!held) return 0;
    r.T = applyTangentOffset(prior.pose, wp->w.asDiagonal() * zk);
    return held;
}

AlignmentScore Registration::score(const RegistrationSource& source,
                                   const RegistrationTarget& target, const Eigen::Isometry3d& T,
                                   const RegistrationParams& p, std::size_t stride) const
{
    AlignmentScore out;
    const PointCloud& cloud = source.cloud();
    if (cloud.empty() || target.size() == 0) return out;
    stride = std::max<std::size_t>(1, stride);
    const double gate2 = p.maxCorrespondenceDistance * p.maxCorrespondenceDistance;
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    double sum = 0;
    for (std::size_t i = 0; i < cloud.size(); i += stride)
    {
        out.tested++;
        const Eigen::Vector3d q = R * cloud.pointd(i) + t;
        const float qf[3] = {float(q.x()), float(q.y()), float(q.z())};
        std::uint32_t idx;
        float d2;
        if (!target.nearest(qf, float(gate2), idx, d2))
        {
            sum += 1.0;
            continue;
        }
        out.matched++;
        const double dn = target.normal(idx).dot(target.point(idx) - q);
        sum += std::min(dn * dn, gate2) / gate2;
    }
    out.cost = sum / double(out.tested);
    return out;
}

namespace
{
/// Mean of nearby poses [first, last) in the registration tangent around the first one
/// (TangentOffset.h): translations averaged, rotations averaged in the tangent.
template <class It>
Eigen::Isometry3d meanPose(It first, It last)
{
    const Eigen::Isometry3d P = *first;
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    double n = 0;
    for (It i = first; i != last; ++i, n += 1) d += tangentOffset(*i, P);
    return applyTangentOffset(P, d / n);
}
}  // namespace

Registration::Registration(int threads) : pool_(threads), impl_(std::make_unique<Impl>()) {}
Registration::~Registration() = default;

RegistrationResult Registration::align(const RegistrationSource& source,
                                       const RegistrationTarget& target,
                                       const Eigen::Isometry3d& guess, const RegistrationParams& p,
                                       const RegistrationPriors& priors)
{
    const auto t0 = std::chrono::steady_clock::now();
    RegistrationResult res;
    res.T = p.planar ? levelled(guess) : guess;
    const PointCloud& cloud = source.cloud();
    const std::size_t n = cloud.size();
    if (p.residual == ResidualType::NormalGicp && !cloud.hasNormals())
        throw Error("Registration: NormalGicp needs source normals");
    const std::vector<Eigen::Matrix3d>* covs = nullptr;
    if (p.residual == ResidualType::ClassicGicp)
    {
        covs = &source.covariances(p.classicNeighbours, p.covarianceEpsilon, pool_);
        if (covs->size() != n)
            throw Error("Registration: ClassicGicp needs one covariance per source point");
    }
    if (n == 0 || target.size() == 0) return res;
    impl_->corr.resize(n);
    impl_->perPoint.resize(n);
    const AlignInputs in{cloud, covs, target, p};

    ceres::Solver::Options opts;
    opts.linear_solver_type = ceres::DENSE_QR;
    opts.function_tolerance = 1e-12;
    opts.parameter_tolerance = 1e-12;
    opts.max_num_iterations = p.solverIterations;
    opts.logging_type = ceres::SILENT;
    opts.minimizer_progress_to_stdout = false;
    opts.num_threads = 1;  // the O(n) work is in accumulateQuadraticForm (deterministic threads)
    const PriorCosts priorCosts(priors);

    Eigen::Isometry3d T = res.T;
    // Per iteration: the pose associated and a hash of its correspondence set (cycle detection).
    auto& visited = impl_->visited;
    auto& associations = impl_->associations;
    visited.clear();
    associations.clear();
    bool cycled = false;
    for (int it = 0; it < p.maxIterations; it++)
    {
        if (!impl_->associate(in, T, it > 0, pool_, res)) break;
        res.valid = true;
        // A cycle: this pose is back (within transformation_epsilon, the convergence test) at the
        // pose of an earlier iteration and found exactly its correspondences, though not those of
        // the previous iteration (that would be ordinary convergence). The frozen problem is then
        // the one solved then, and the iteration repeats the same poses (typically two
        // correspondence sets a step apart, each solving to the other's pose) until
        // max_iterations. The poses since that iteration are equally fixed points of the cycle:
        // the estimate is their mean, associated again below.
        const std::uint64_t h = p.stopOnCycle ? impl_->correspondenceHash() : 0;
        if (p.stopOnCycle && !associations.empty() && h != associations.back())
        {
            auto j = associations.end() - 1;
            for (auto k = associations.begin(); k != associations.end() - 1; ++k)
            {
                if (*k != h) continue;
                const Eigen::Isometry3d d =
                    visited[std::size_t(k - associations.begin())].inverse() * T;
                if (d.translation().norm() < p.transformationEpsilon &&
                    rotationAngle(d.linear()) < p.transformationEpsilon)
                {
                    j = k;
                    break;
                }
            }
            if (j != associations.end() - 1)
            {
                visited.push_back(T);
                T = meanPose(visited.begin() + (j - associations.begin()) + 1, visited.end());
                cycled = true;
                break;
            }
        }
        if (p.stopOnCycle)
        {
            visited.push_back(T);
            associations.push_back(h);
        }
        Mat13 Q;
        accumulateQuadraticForm(impl_->perPoint, impl_->matches, pool_, impl_->partial, Q);
        // Q = U^T U from the symmetric eigen-decomposition (Q is PSD; round-off negatives -> 0).
        Eigen::SelfAdjointEigenSolver<Mat13> esQ(Q);
        impl_->cost.U = esQ.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
                        esQ.eigenvectors().transpose();
        const Eigen::Isometry3d Tn = impl_->solve(T, priorCosts, opts, p.planar);
        const Eigen::Isometry3d step = T.inverse() * Tn;
        T = Tn;
        res.iterations = it + 1;
        if (step.translation().norm() < p.transformationEpsilon &&
            rotationAngle(step.linear()) < p.transformationEpsilon)
        {
            res.converged = true;
            break;
        }
    }
    res.T = T;
    res.cycled = cycled;
    if (!p.summarize)
    {
        res.elapsedMs = elapsedMsSince(t0);
        return res;
    }
    // Cost, Hessian, degeneracy and covariance at the solution. After convergence the last step
    // was below transformation_epsilon, so the correspondences of the last iteration (found one
    // step earlier) are kept instead of searching again; otherwise associate at the final pose.
    if (res.valid && !res.converged && !impl_->associate(in, T, true, pool_, res))
        res.valid = false;
    if (res.valid) impl_->summarize(in, priors, res);
    res.elapsedMs = elapsedMsSince(t0);
    return res;
}

}  // namespace locus
