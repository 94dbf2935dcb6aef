#include <locus/common/Error.h>
#include <locus/registration/RegistrationTarget.h>

namespace locus
{
void CloudTarget::reset(const PointCloud& cloud)
{
    if (!cloud.hasNormals() && !cloud.empty())
        throw Error(
            "CloudTarget: the target cloud has no normals (compute them once per scan first)");
    cloud_ = &cloud;
    tree_.build(&cloud);
    covs_.clear();
}

}  // namespace locus
