#include <locus/common/Error.h>
#include <locus/registration/RegistrationTarget.h>

namespace locus
{
void CloudTarget::reset(const PointCloud& cloud)
{
    reset(cloud, KdTree());
}

void CloudTarget::reset(const PointCloud& cloud, KdTree tree)
{
    if (!cloud.hasNormals() && !cloud.empty())
        throw Error(
            "CloudTarget: the target cloud has no normals (compute them once per scan first)");
    if (tree.indexedPoints() == 0)
        tree.build(&cloud);
    else
        tree.rebind(&cloud);  // throws on a different point count
    cloud_ = &cloud;
    tree_ = std::move(tree);
    covs_.clear();
}

}  // namespace locus
