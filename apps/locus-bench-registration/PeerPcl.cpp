// PCL's generalized ICP as a benchmark peer (built only when PCL is found; the library never links
// PCL). Defaults kept except the shared limits: k_correspondences 20, gicp epsilon 1e-3,
// transformation epsilon 5e-4, rotation epsilon 2e-3, 20 inner BFGS iterations. A second, info-only
// variant ("gicp converged") sets both epsilons to 1e-12, so that it stops only at the iteration
// limit or a fixed point: PCL's defaults stop once an outer step moves < 2.2 cm (squared 5e-4) and
// turns by less than acos(1 - 2e-3) = 3.6 deg, i.e. possibly before the cost's minimum.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>

#include "RegistrationMethod.h"

namespace locus::bench
{
namespace
{
pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const PointCloud& c)
{
    auto out = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    out->resize(c.size());
    for (std::size_t i = 0; i < c.size(); i++) (*out)[i] = pcl::PointXYZ(c.x[i], c.y[i], c.z[i]);
    return out;
}

/// Exposes the iteration count (PCL sets converged = true also when it hits the iteration limit).
struct CountingGicp : pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>
{
    int iterations() const { return nr_iterations_; }
};

class PclGicp final : public RegistrationMethod
{
   public:
    PclGicp(const PairInput& in, const SharedLimits& lim, bool converged)
        : src_(toPcl(*in.source)),
          tgt_(toPcl(*in.target)),
          lim_(lim),
          guess_(in.guess),
          converged_(converged)
    {
    }
    std::string family() const override { return "pcl"; }
    std::string variant() const override { return converged_ ? "gicp converged" : "gicp"; }
    int threads() const override { return 1; }

    MethodRun run() override
    {
        // A fresh object per registration, as a user would: it builds both k-d trees and the
        // k-neighbour covariances of both clouds inside align().
        CountingGicp gicp;
        gicp.setInputSource(src_);
        gicp.setInputTarget(tgt_);
        gicp.setMaxCorrespondenceDistance(lim_.maxCorrespondenceDistance);
        gicp.setMaximumIterations(lim_.maxIterations);
        gicp.setCorrespondenceRandomness(lim_.neighbours);
        if (converged_)
        {
            gicp.setTransformationEpsilon(1e-12);
            gicp.setRotationEpsilon(1e-12);
        }
        gicp.align(aligned_, guess_.matrix().cast<float>());
        MethodRun out;
        out.T = Eigen::Isometry3d(gicp.getFinalTransformation().cast<double>());
        out.iterations = gicp.iterations();
        out.converged = out.iterations < lim_.maxIterations ? 1 : 0;
        return out;
    }

   private:
    pcl::PointCloud<pcl::PointXYZ>::Ptr src_, tgt_;
    pcl::PointCloud<pcl::PointXYZ> aligned_;
    SharedLimits lim_;
    Eigen::Isometry3d guess_;
    bool converged_;
};
}  // namespace

std::unique_ptr<RegistrationMethod> makePclGicp(const PairInput& in, const SharedLimits& lim,
                                                bool converged)
{
    return std::make_unique<PclGicp>(in, lim, converged);
}

}  // namespace locus::bench
