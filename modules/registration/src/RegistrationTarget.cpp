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

void CloudTarget::reset(const PointCloud& cloud, KdTree tree)
{
    if (tree.indexedPoints() == 0)
    {
        reset(cloud);
        return;
    }
    if (!cloud.hasNormals() && !cloud.empty())
        throw Error(
            "CloudTarget: the target cloud has no normals (compute them once per scan first)");
    tree.rebind(&cloud);  // throws on a different point count
    cloud_ = &cloud;
    tree_ = std::move(tree);
    covs_.clear();
}

}  // namespace locus
