// Our three residuals as benchmark methods (locus::Registration on a CloudTarget).
#include <locus/common/KdTree.h>
#include <locus/preprocess/NormalEstimator.h>
#include <locus/registration/GicpCovariance.h>
#include <locus/registration/Registration.h>
#include <locus/registration/RegistrationTarget.h>

#include "RegistrationMethod.h"

namespace locus::bench
{
namespace
{
/// x, y, z only (what a raw voxelized scan holds before its normals are computed).
void copyXyz(const PointCloud& in, PointCloud& out)
{
    out.clear();
    out.x = in.x;
    out.y = in.y;
    out.z = in.z;
}

class OursMethod final : public RegistrationMethod
{
   public:
    OursMethod(OursVariant v, const PairInput& in, const SharedLimits& lim, int threads,
               double epsilon, int solverIterations)
        : variant_(v),
          in_(in),
          lim_(lim),
          reg_(threads),
          normals_(NormalEstimatorParams{lim.neighbours, 0.0, threads, false}),
          threads_(threads)
    {
        params_.residual = v == OursVariant::ClassicGicp    ? ResidualType::ClassicGicp
                           : v == OursVariant::PointToPlane ? ResidualType::PointToPlane
                                                            : ResidualType::NormalGicp;
        params_.maxCorrespondenceDistance = lim.maxCorrespondenceDistance;
        params_.maxIterations = lim.maxIterations;
        if (epsilon > 0) params_.transformationEpsilon = epsilon;
        if (solverIterations > 0) params_.solverIterations = solverIterations;
        if (v == OursVariant::NormalGicpWithNormals)
        {
            copyXyz(*in.source, srcWork_);
            copyXyz(*in.target, tgtWork_);
            srcXyz_ = srcWork_;
            tgtXyz_ = tgtWork_;
        }
    }

    std::string family() const override { return "ours"; }
    std::string variant() const override
    {
        switch (variant_)
        {
            case OursVariant::NormalGicp:
                return "normal_gicp";
            case OursVariant::NormalGicpWithNormals:
                return "normal_gicp +normals";
            case OursVariant::ClassicGicp:
                return "gicp (k-NN covs)";
            case OursVariant::PointToPlane:
                return "point_to_plane";
        }
        return "?";
    }
    int threads() const override { return threads_; }

    MethodRun run() override
    {
        const PointCloud* src = in_.source;
        const PointCloud* tgt = in_.target;
        const std::vector<Eigen::Matrix3d>* srcCovs = nullptr;
        if (variant_ == OursVariant::NormalGicpWithNormals)
        {
            // As the pipeline does once per scan: PCA normals (own k-d tree) of both clouds.
            srcWork_.x = srcXyz_.x;
            srcWork_.y = srcXyz_.y;
            srcWork_.z = srcXyz_.z;
            tgtWork_.x = tgtXyz_.x;
            tgtWork_.y = tgtXyz_.y;
            tgtWork_.z = tgtXyz_.z;
            normals_.compute(srcWork_, Eigen::Vector3f::Zero());
            normals_.compute(tgtWork_, Eigen::Vector3f::Zero());
            src = &srcWork_;
            tgt = &tgtWork_;
        }
        target_.reset(*tgt);  // the target's k-d tree is part of every registration
        if (variant_ == OursVariant::ClassicGicp)
        {
            // Classic GICP (Segal et al.): covariances of the k nearest neighbours of every point
            // of both clouds, recomputed for each registration, eigenvalues -> (eps, 1, 1).
            srcTree_.build(src);
            computeNeighbourhoodCovariances(*src, srcTree_, lim_.neighbours, srcCovs_, threads_);
            for (auto& C : srcCovs_) C = regularizeCovariance(C, params_.covarianceEpsilon);
            computeNeighbourhoodCovariances(*tgt, target_.tree(), lim_.neighbours, tgtCovs_,
                                            threads_);
            for (auto& C : tgtCovs_) C = regularizeCovariance(C, params_.covarianceEpsilon);
            target_.setCovariances(std::move(tgtCovs_));
            tgtCovs_ = {};
            srcCovs = &srcCovs_;
        }
        const RegistrationResult r =
            srcCovs ? reg_.align(RegistrationSource(*src, *srcCovs), target_, in_.guess, params_)
                    : reg_.align(*src, target_, in_.guess, params_);
        MethodRun out;
        out.T = r.T;
        out.iterations = r.iterations;
        out.converged = r.converged && r.valid ? 1 : 0;
        return out;
    }

   private:
    OursVariant variant_;
    PairInput in_;
    SharedLimits lim_;
    RegistrationParams params_;
    Registration reg_;
    NormalEstimator normals_;
    int threads_;
    CloudTarget target_;
    KdTree srcTree_;
    std::vector<Eigen::Matrix3d> srcCovs_, tgtCovs_;
    PointCloud srcXyz_, tgtXyz_, srcWork_, tgtWork_;
};
}  // namespace

std::unique_ptr<RegistrationMethod> makeOurs(OursVariant v, const PairInput& in,
                                             const SharedLimits& lim, int threads,
                                             double ourEpsilon, int solverIterations)
{
    return std::make_unique<OursMethod>(v, in, lim, threads, ourEpsilon, solverIterations);
}

}  // namespace locus::bench
