#pragma once
#include <locus/common/EnumNames.h>
#include <locus/common/PointCloud.h>
#include <locus/common/ThreadPool.h>
#include <locus/registration/RegistrationTarget.h>

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace locus
{
enum class ResidualType
{
    NormalGicp,    ///< LOCUS 2.0: covariances from the normals, C = I - (1-eps) n n^T
    ClassicGicp,   ///< Segal et al.: covariances from k neighbours, eigenvalues -> (eps, 1, 1)
    PointToPlane,  ///< (n_b . (b - T a))^2
};
/// Names of the residual types (parameter files, reports): kResidualTypeNames.parse("gicp").
inline constexpr auto kResidualTypeNames =
    makeEnumNames<ResidualType>("residual type", {{ResidualType::NormalGicp, "normal_gicp"},
                                                  {ResidualType::ClassicGicp, "gicp"},
                                                  {ResidualType::PointToPlane, "point_to_plane"}});
inline const char* toString(ResidualType t)
{
    return kResidualTypeNames.name(t);
}

enum class RobustLoss
{
    None,
    Huber,
    Cauchy,
    GemanMcClure,
};
inline constexpr auto kRobustLossNames =
    makeEnumNames<RobustLoss>("robust loss", {{RobustLoss::None, "none"},
                                              {RobustLoss::Huber, "huber"},
                                              {RobustLoss::Cauchy, "cauchy"},
                                              {RobustLoss::GemanMcClure, "geman_mcclure"}});

/// Settings of one ICP-like registration (defaults: the original's scan-to-scan step).
struct RegistrationParams
{
    ResidualType residual = ResidualType::NormalGicp;
    double maxCorrespondenceDistance = 1.0;  ///< m
    int maxIterations = 20;                  ///< outer iterations (correspondence updates)
    int solverIterations = 10;               ///< Ceres Levenberg-Marquardt iterations per outer one
    double transformationEpsilon = 1e-3;     ///< stop when the step is below this (m and rad)
    double covarianceEpsilon = 1e-3;         ///< eps of the GICP covariances (paper: 0.001)
    RobustLoss robustLoss = RobustLoss::None;
    double robustScale = 1.0;  ///< in units of the whitened residual
    /// The kernel's scale follows the residuals (issue 14, item 3): at every association it is
    /// robustScale times the robust residual sigma of the matches, sqrt(median(e^2) / 2.366)
    /// (2.366: the median of a chi-square with 3 degrees of freedom; 0.455, that of 1, for
    /// residuals along a normal: point_to_plane, normalDistanceOnly; e^2 = r^T M r), so the
    /// kernel widens with a noisy scan and narrows with a clean one instead of being one number.
    bool robustScaleFromResiduals = false;
    /// A gate that grows with the source point's range |a|: gate(a)^2 =
    /// maxCorrespondenceDistance^2 + (gateRangeGain |a|)^2, the displacement a rotation error of
    /// gateRangeGain rad causes at that range (the adaptive gate; 0 = one gate for every point).
    double gateRangeGain = 0;
    /// Upper bound of that growing gate (m); 0 = none.
    double gateMax = 0;
    /// NormalGicp: the normals' tilt variance (PointCloud::tilt of the source,
    /// RegistrationTarget::normalTilt of the target) widens each covariance along its normal to
    /// eps + tilt |d|^2, with d the match's offset: a normal off by an angle th changes the
    /// plane's distance to the other point by at most th |d| (C = I - (1 - eps') n n^T, capped
    /// at 1 = isotropic). A normal fitted to a single ring then no longer pins the pose across the
    /// ring. Off, or without tilts: the LOCUS 2.0 covariances.
    bool normalTilt = false;
    /// NormalGicp: keep only each match's distance along the target's normal, whitened by its
    /// marginal variance n^T S n under both covariances (S = C_b + R C_a R^T, tilts included),
    /// instead of the whole 3D residual r^T S^-1 r. The in-plane offset of a nearest-neighbour
    /// pair is not a measurement of the motion: on a self-similar surface it points from the
    /// scan's samples to the map's and drags the pose towards the map (along a tunnel's axis,
    /// against the direction of travel). Marginalising it out leaves the distance to the plane,
    /// a 1-degree-of-freedom residual. Off: GICP from normals (LOCUS 2.0).
    bool normalDistanceOnly = false;
    /// Stop when the iteration has entered a cycle: back within transformationEpsilon at the
    /// pose of an earlier iteration (not the previous one) with exactly its correspondences, so
    /// it would repeat the same poses until maxIterations; the result is then the mean of the
    /// cycle's poses (RegistrationResult::cycled). Off: iterate to maxIterations (LOCUS 2.0).
    bool stopOnCycle = false;
    int minCorrespondences = 20;
    /// ClassicGicp: neighbours of each point's covariance (the odometry uses its normals' k).
    int classicNeighbours = 20;
    /// Registration in SE(2): x, y and yaw only (PlanarSe3Manifold); the guess is levelled first
    /// (its roll and pitch dropped, its z kept) and z, roll and pitch have no information and
    /// zero covariance in the result. For 2D lasers and robots on a flat floor.
    bool planar = false;
    /// Cost, inlier ratio, Hessian, degeneracy and covariance at the solution (RegistrationResult).
    /// Off: only T, iterations, converged, cycled, and valid / correspondences / meanDistance as
    /// of the last association are set, and the solution is not associated once more: a caller
    /// that scores T itself (the odometry's recovery hypotheses) does not pay for an association
    /// and a summary it throws away.
    bool summarize = true;
};

/// Soft motion prior (maximum a posteriori instead of pure registration): adds
/// |t - t_prior|^2 / sigma_t^2 + |2 vec(q_prior^-1 q)|^2 / sigma_r^2 to the cost. Where the
/// geometry constrains the pose (Hessian >> 1/sigma^2) the lidar decides; along weak directions
/// (tunnel axis, and the yaw coupled to it in bends) the prior holds the pose instead of letting it
/// slide. Ignored when a sigma is <= 0.
struct PosePrior
{
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< T_target_source prior
    double sigmaTranslation = 0;                             ///< m
    double sigmaRotation = 0;                                ///< rad
};

/// Gravity prior (IMU roll/pitch): the unit "up" direction known in the target frame (upTarget)
/// and measured in the source frame (upSource) must agree, R^T upTarget = upSource, with sigma
/// (rad). Pins roll and pitch where the geometry leaves them weak (circular tunnels). Ignored when
/// sigma <= 0.
struct GravityPrior
{
    Eigen::Vector3d upTarget = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d upSource = Eigen::Vector3d::UnitZ();
    double sigma = 0;  ///< rad
};

/// The optional priors of one registration call (inputs of that call, not settings).
struct RegistrationPriors
{
    std::optional<PosePrior> motion;
    std::optional<GravityPrior> gravity;
};

/// A source scan as registration reads it: points with normals and, for classic GICP (Segal et
/// al.), one covariance per point from its k nearest neighbours — computed on first use and kept,
/// so the stages and hypotheses that register the same scan share them (what GICP-from-normals
/// avoids altogether, LOCUS 2.0 Sec. III-B). Implicitly built from a cloud for one-off calls.
class RegistrationSource
{
   public:
    RegistrationSource(const PointCloud& cloud) : cloud_(&cloud) {}  // NOLINT: implicit on purpose
    /// With covariances given by the caller (one per point; e.g. exact ones in tests).
    RegistrationSource(const PointCloud& cloud, std::vector<Eigen::Matrix3d> covariances);
    const PointCloud& cloud() const { return *cloud_; }
    /// The classic-GICP covariances: computed from `k` neighbours and regularised to (eps, 1, 1)
    /// the first time (on `pool`), then the same vector (whatever k and eps of later calls).
    const std::vector<Eigen::Matrix3d>& covariances(int k, double eps, ThreadPool& pool) const;
    bool hasCovariances() const { return haveCovariances_; }
    /// Hands the covariances over (e.g. to the scan-to-scan target of the next scan).
    std::vector<Eigen::Matrix3d> releaseCovariances();

   private:
    const PointCloud* cloud_;
    mutable std::vector<Eigen::Matrix3d> covariances_;
    mutable bool haveCovariances_ = false;
};

/// Classic GICP against a target that changes (a map snapshot): the covariances of the target's
/// points from their neighbourhoods in the target, recomputed only when the target object changes
/// (as a GICP whose target is replaced does). Targets that do not expose their cloud keep the
/// covariances from their normals.
class NeighbourhoodCovarianceCache
{
   public:
    /// `threads` (>= 1): the workers of the cache's own pool, kept across calls (made again
    /// only when the count changes).
    std::shared_ptr<const RegistrationTarget> withCovariances(
        const std::shared_ptr<const RegistrationTarget>& target, int k, double eps, int threads);

   private:
    std::shared_ptr<const RegistrationTarget> base_, withCovariances_;
    std::unique_ptr<ThreadPool> pool_;
};

/// Everything a caller needs to judge a registration.
struct RegistrationResult
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  ///< T_target_source
    /// Covariance of T in the tangent [tx ty tz rx ry rz] of Se3Manifold (t + rho, Exp(phi) R),
    /// from the Gauss-Newton Hessian scaled by the residual variance.
    Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::Matrix<double, 6, 6> hessian = Eigen::Matrix<double, 6, 6>::Zero();
    /// The part of `hessian` the surfaces observe: each match's information along its target
    /// normal only, sum J^T n (n^T M n) n^T J. GICP's in-plane terms (information ~1/2 per point
    /// and direction, from nearest-neighbour association, not from geometry) are left out: in a
    /// featureless tunnel they pull the pose towards the previous scan's ring pattern.
    Eigen::Matrix<double, 6, 6> planeHessian = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> hessianEigenvalues = Eigen::Matrix<double, 6, 1>::Zero();
    Eigen::Vector3d translationEigenvalues =
        Eigen::Vector3d::Zero();  ///< of the 3x3 translation block
    Eigen::Vector3d rotationEigenvalues = Eigen::Vector3d::Zero();  ///< of the 3x3 rotation block
    /// Direction (in translation) least constrained by the geometry (tunnels: the tunnel axis).
    Eigen::Vector3d weakestTranslationDirection = Eigen::Vector3d::UnitX();
    double conditionNumber = 0;  ///< lambda_max / lambda_min of the translation block (degeneracy)
    /// Eigen-decomposition of the mean target-normal scatter (1/m) sum n n^T over the final
    /// correspondences: the point-to-plane observability of translation, free of the GICP in-plane
    /// terms (which give a featureless tunnel a fake axial constraint). Ascending.
    Eigen::Vector3d normalScatterEigenvalues = Eigen::Vector3d::Zero();
    Eigen::Matrix3d normalScatterEigenvectors = Eigen::Matrix3d::Identity();
    int iterations = 0;
    bool converged = false;
    /// RegistrationParams::stopOnCycle: the iteration came back to a pose and correspondence set
    /// it had visited (a cycle, which only maxIterations would end): T is the mean of its poses.
    bool cycled = false;
    bool valid = false;  ///< false: too few correspondences (T is then the initial guess)
    std::size_t correspondences = 0;
    double inlierRatio = 0;  ///< correspondences / source points
    double finalCost = 0;    ///< mean squared whitened residual per correspondence
    /// Residual variance per residual dimension (sum r^T M r / (dims * m - 6)): the scale of the
    /// GICP information as the data show it.
    double residualVariance = 1;
    double meanDistance = 0;  ///< mean point distance of the correspondences (m)
    double elapsedMs = 0;
};

/// How well a pose explains a scan without optimising it: one association pass over every
/// stride-th source point (a cheap hypothesis score).
struct AlignmentScore
{
    std::size_t tested = 0, matched = 0;
    /// Mean over the tested points of min(d^2, gate^2) / gate^2, d the point-to-plane distance of
    /// a matched point (unmatched: 1). Lower is better, in [0, 1].
    double cost = 1;
};

/// The innovation of a maximum a posteriori result against its motion prior (issue 14): is the
/// registered pose consistent with the prediction, given both uncertainties?
struct PriorInnovation
{
    /// Mahalanobis distance^2 of the lidar-only step against the prior, over the directions where
    /// the lidar is at least as informative as the prior (elsewhere the test has no power).
    double d2 = 0;
    int dof = 0;             ///< directions tested (0..6)
    bool consistent = true;  ///< d2 below the chi-square 99.9 % quantile for dof
};

/// The innovation uses the plane information (planeHessian), the part that the geometry observes.
/// With the MAP optimum x of lidar information H (unscaled, as optimised) and prior information
/// P^-1 = diag(I/st^2, I/sr^2) around the prior x_p, the lidar alone would have reached
/// x_l = x + H^-1 P^-1 (x - x_p) (the optimality condition of the sum of both quadratics). In the
/// prior-whitened basis where H has eigenvalues g_i, the component i of the innovation x_l - x_p
/// is (1 + 1/g_i) z_i (z = whitened x - x_p), with variance 1 + s2/g_i (prior plus lidar, s2 the
/// residual variance): d2 = sum (1 + 1/g_i)^2 z_i^2 / (1 + s2/g_i) over g_i >= 1.
/// `lidarOnly`: the result was registered without the prior; its pose is then x_l itself and
/// d2 = sum z_i^2 / (1 + s2/g_i) over the same directions.
PriorInnovation priorInnovation(const RegistrationResult& result, const PosePrior& prior,
                                bool lidarOnly = false);

/// Where the surfaces observe the pose less than the prior does (prior-whitened plane information
/// below 1), the MAP pose takes the prior's value: the smooth, threshold-free form of solution
/// remapping (Zhang, Kaess & Singh 2016) with the prior's own information as the yardstick, so a
/// feature-rich scan is never touched and a tunnel axis follows the prediction instead of GICP's
/// in-plane association terms. Component i of the offset from the prior is scaled by min(1, g_i).
/// Returns the number of directions with g_i < 1.
int holdUnobservedDirections(RegistrationResult& result, const PosePrior& prior);

/// ICP-like registration (think mrpt::slam::CICP, but GICP on Ceres): aligns a source scan with
/// normals to a target from an initial guess. Correspondences: nearest target point within the
/// maximum distance (k-d tree), recomputed every outer iteration; residuals whitened by
/// M_i = (C_b + R C_a R^T)^-1 (GICP cost, Segal et al. eq. 2) and minimised over SE(3) with Ceres
/// and analytic Jacobians. Multi-threaded correspondence search and residual evaluation over fixed
/// chunks: the result is bit-identical for any thread count.
class Registration
{
   public:
    explicit Registration(int threads = 1);
    ~Registration();

    /// T_target_source from `guess`, as a maximum a posteriori estimate when `priors` are given.
    RegistrationResult align(const RegistrationSource& source, const RegistrationTarget& target,
                             const Eigen::Isometry3d& guess, const RegistrationParams& params,
                             const RegistrationPriors& priors = {});

    /// Scores pose T without optimising (one nearest-neighbour pass over every stride-th point,
    /// gate params.maxCorrespondenceDistance).
    AlignmentScore score(const RegistrationSource& source, const RegistrationTarget& target,
                         const Eigen::Isometry3d& T, const RegistrationParams& params,
                         std::size_t stride) const;

    int threads() const { return pool_.threads(); }

   private:
    struct Impl;
    ThreadPool pool_;
    std::unique_ptr<Impl> impl_;
};

}  // namespace locus
