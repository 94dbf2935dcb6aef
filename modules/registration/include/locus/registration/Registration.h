#pragma once
#include <locus/common/EnumNames.h>
#include <locus/common/PointCloud.h>
#include <locus/common/ThreadPool.h>
#include <locus/registration/RegistrationTarget.h>

#include <Eigen/Geometry>
#include <memory>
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

/// Parameters of one ICP-like registration (defaults: the original's scan-to-scan step).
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
    int minCorrespondences = 20;
    /// Motion prior as a soft constraint (maximum a posteriori instead of pure registration):
    /// adds |t - t_prior|^2 / sigma_t^2 + |2 vec(q_prior^-1 q)|^2 / sigma_r^2 to the cost. Where
    /// the geometry constrains the pose (Hessian >> 1/sigma^2) the lidar decides; along weak
    /// directions (tunnel axis, and the yaw coupled to it in bends) the prior holds the pose
    /// instead of letting it slide. Off when hasPrior is false or a sigma is <= 0.
    bool hasPrior = false;
    Eigen::Isometry3d prior = Eigen::Isometry3d::Identity();  ///< T_target_source prior
    double priorSigmaTranslation = 0;                         ///< m
    double priorSigmaRotation = 0;                            ///< rad
    /// Gravity prior (IMU roll/pitch): the unit "up" direction known in the target frame
    /// (upTarget) and measured in the source frame (upSource) must agree, R^T upTarget = upSource,
    /// with sigma gravitySigma (rad). Pins roll and pitch where the geometry leaves them weak
    /// (circular tunnels). Off when hasGravity is false or gravitySigma <= 0.
    bool hasGravity = false;
    Eigen::Vector3d upTarget = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d upSource = Eigen::Vector3d::UnitZ();
    double gravitySigma = 0;  ///< rad
};

/// Everything a caller needs to judge a registration.
struct RegistrationResult
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  ///< T_target_source
    /// Covariance of T in the tangent [tx ty tz rx ry rz] of Se3Manifold (t + rho, Exp(phi) R),
    /// from the Gauss-Newton Hessian scaled by the residual variance.
    Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::Matrix<double, 6, 6> hessian = Eigen::Matrix<double, 6, 6>::Zero();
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
    bool valid = false;  ///< false: too few correspondences (T is then the initial guess)
    std::size_t correspondences = 0;
    double inlierRatio = 0;   ///< correspondences / source points
    double finalCost = 0;     ///< mean squared whitened residual per correspondence
    double meanDistance = 0;  ///< mean point distance of the correspondences (m)
    double elapsedMs = 0;
};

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

    /// `sourceCovariances` is required for ClassicGicp (one per source point), ignored otherwise.
    RegistrationResult align(const PointCloud& source, const RegistrationTarget& target,
                             const Eigen::Isometry3d& guess, const RegistrationParams& params,
                             const std::vector<Eigen::Matrix3d>* sourceCovariances = nullptr);

    int threads() const { return pool_.threads(); }

   private:
    struct Impl;
    ThreadPool pool_;
    std::unique_ptr<Impl> impl_;
};

}  // namespace locus
