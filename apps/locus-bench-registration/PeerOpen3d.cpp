// Open3D's generalized ICP as a benchmark peer (built only when Open3D is found; the library never
// links it). Defaults kept except the shared limits: TransformationEstimationForGeneralizedICP
// (epsilon 1e-3, L2 loss), ICPConvergenceCriteria relative fitness / RMSE 1e-6.
#include <omp.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/GeneralizedICP.h>

#include "RegistrationMethod.h"

namespace locus::bench
{
namespace
{
class Open3dGicp final : public RegistrationMethod
{
   public:
    Open3dGicp(const PairInput& in, const SharedLimits& lim, int threads, bool giveNormals)
        : lim_(lim), guess_(in.guess), threads_(threads), giveNormals_(giveNormals)
    {
        convert(*in.source, src_);
        convert(*in.target, tgt_);
    }
    std::string family() const override { return "open3d"; }
    std::string variant() const override
    {
        return giveNormals_ ? "gicp (our normals)" : "gicp (own normals)";
    }
    int threads() const override { return threads_; }

    MethodRun run() override
    {
        namespace reg = open3d::pipelines::registration;
        omp_set_num_threads(threads_);
        // Without normals Open3D estimates them (20-NN PCA) for both clouds inside this call,
        // then builds the normal-based covariances and the target k-d tree.
        const reg::RegistrationResult r = reg::RegistrationGeneralizedICP(
            src_, tgt_, lim_.maxCorrespondenceDistance, guess_.matrix(),
            reg::TransformationEstimationForGeneralizedICP(),
            reg::ICPConvergenceCriteria(1e-6, 1e-6, lim_.maxIterations));
        MethodRun out;
        out.T = Eigen::Isometry3d(r.transformation_);
        return out;
    }

   private:
    void convert(const PointCloud& c, open3d::geometry::PointCloud& o) const
    {
        o.points_.resize(c.size());
        for (std::size_t i = 0; i < c.size(); i++) o.points_[i] = c.pointd(i);
        if (giveNormals_)
        {
            o.normals_.resize(c.size());
            for (std::size_t i = 0; i < c.size(); i++) o.normals_[i] = c.normald(i);
        }
    }

    open3d::geometry::PointCloud src_, tgt_;
    SharedLimits lim_;
    Eigen::Isometry3d guess_;
    int threads_;
    bool giveNormals_;
};
}  // namespace

std::unique_ptr<RegistrationMethod> makeOpen3dGicp(const PairInput& in, const SharedLimits& lim,
                                                   int threads, bool giveNormals)
{
    return std::make_unique<Open3dGicp>(in, lim, threads, giveNormals);
}

}  // namespace locus::bench
