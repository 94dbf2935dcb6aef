#pragma once
// An ICP-like registration module over MRPT point maps (the design card's "ICP-like registration
// module using MRPT point maps"), shaped like mrpt::slam::CICP::Align3DPDF.
#include <locus/preprocess/NormalEstimator.h>
#include <locus/registration/Registration.h>
#include <mrpt/maps/CPointsMap.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>

#include <Eigen/Core>

namespace locus
{
struct PointsMapIcpParams
{
    RegistrationParams registration;  ///< residual, gate, iterations (defaults: GICP-from-normals)
    NormalEstimatorParams normals;    ///< normals of both maps, computed once per call
    int threads = 1;                  ///< results are bit-identical for any count
};

/// The result of PointsMapIcp::align, in MRPT's terms.
struct PointsMapIcpResult
{
    /// The pose of the source map in the reference map's frame (as CICP's Align3DPDF), with its
    /// covariance (MRPT order x y z yaw pitch roll) from the Gauss-Newton Hessian.
    mrpt::poses::CPose3DPDFGaussian pose;
    /// CICP's "goodness": the fraction of source points with a correspondence at the end.
    double goodness = 0;
    int iterations = 0;
    bool converged = false;
    /// false: too few correspondences; `pose` is then the initial guess.
    bool valid = false;
    /// Eigenvalues of the 6x6 Hessian [tx ty tz rx ry rz] (ascending) and the translation
    /// block's condition number: degeneracy (a tunnel's axis has a small eigenvalue).
    Eigen::Matrix<double, 6, 1> hessianEigenvalues = Eigen::Matrix<double, 6, 1>::Zero();
    double conditionNumber = 0;
    /// Translation direction the geometry constrains least (reference frame).
    Eigen::Vector3d weakestDirection = Eigen::Vector3d::UnitX();
    double finalCost = 0;  ///< mean squared whitened residual per correspondence
};

/// Registers two MRPT point maps of any CPointsMap subclass with the odometry's GICP (normals
/// from PCA, covariances from the normals, Ceres on SE(3); LOCUS 2.0 Sec. III-B). MRPT 2.5.8's
/// CICP is point-to-point only in 3D; this class is a drop-in for its Align3D / Align3DPDF calls.
/// Not thread-safe (one instance per thread); the maps are only read.
class PointsMapIcp
{
   public:
    explicit PointsMapIcp(const PointsMapIcpParams& params = {});

    /// `source` relative to `reference` from `initialGuess` (CICP::Align3D).
    PointsMapIcpResult align(const mrpt::maps::CPointsMap& reference,
                             const mrpt::maps::CPointsMap& source,
                             const mrpt::poses::CPose3D& initialGuess);
    /// The same with an uncertain guess (CICP::Align3DPDF): its covariance becomes a soft prior
    /// (maximum a posteriori), isotropic per block with the mean variance of x y z and of
    /// yaw pitch roll, and directions the surfaces observe less than the guess keep its value
    /// (holdUnobservedDirections); a zero covariance means no prior.
    PointsMapIcpResult align(const mrpt::maps::CPointsMap& reference,
                             const mrpt::maps::CPointsMap& source,
                             const mrpt::poses::CPose3DPDFGaussian& initialGuess);

    const PointsMapIcpParams& params() const { return params_; }

   private:
    PointsMapIcpResult run(const mrpt::maps::CPointsMap& reference,
                           const mrpt::maps::CPointsMap& source, const mrpt::poses::CPose3D& guess,
                           const RegistrationPriors& priors);

    PointsMapIcpParams params_;
    NormalEstimator normals_;
    Registration registration_;
    PointCloud ref_, src_;  // reused buffers
};

}  // namespace locus
