#include <locus/common/Error.h>
#include <locus/maps/IncrementalKdTreeMap.h>

#include "InputCheck.h"

namespace locus
{
IncrementalKdTree::Params IncrementalKdTreeMap::treeParams(const LocalMapParams& p)
{
    IncrementalKdTree::Params t;
    t.deleteRatio = p.ikdDeleteRatio;
    t.balanceRatio = p.ikdBalanceRatio;
    t.downsampleLeaf = p.voxelLeaf;
    if (p.ikdBackgroundRebuildSize < 0)
        throw Error("IncrementalKdTreeMap: ikdBackgroundRebuildSize must be >= 0");
    t.backgroundRebuildSize = static_cast<std::uint32_t>(p.ikdBackgroundRebuildSize);
    return t;
}

IncrementalKdTreeMap::IncrementalKdTreeMap(const LocalMapParams& params)
    : params_(params),
      window_(params.windowHalfSize, params.recenterDistance),
      tree_(treeParams(params)),
      view_(tree_)
{
}

void IncrementalKdTreeMap::insert(const PointCloud& pts)
{
    if (pts.empty()) return;
    detail::requireNormals(pts, "IncrementalKdTreeMap::insert");
    tree_.settle();  // a rebuild started by an earlier modification (see the class comment)
    window_.ensureCentered();
    const bool withTilt = pts.hasTilt();
    for (std::size_t i = 0; i < pts.size(); i++)
    {
        if (!window_.contains(pts.x[i], pts.y[i], pts.z[i])) continue;
        const float p[3] = {pts.x[i], pts.y[i], pts.z[i]};
        const float n[3] = {pts.nx[i], pts.ny[i], pts.nz[i]};
        tree_.insert(p, n, withTilt ? pts.tilt[i] : 0.0f);
    }
}

void IncrementalKdTreeMap::updateRobotPosition(const Eigen::Vector3d& p)
{
    if (!window_.update(p)) return;
    tree_.settle();
    tree_.removeOutside(window_.box());
}

std::shared_ptr<const RegistrationTarget> IncrementalKdTreeMap::target()
{
    // Non-owning: the view lives as long as the map.
    return std::shared_ptr<const RegistrationTarget>(std::shared_ptr<const void>(), &view_);
}

void IncrementalKdTreeMap::exportPoints(PointCloud& out)
{
    out.clear();
    out.reserve(tree_.size());
    for (auto* v : {&out.nx, &out.ny, &out.nz}) v->reserve(tree_.size());
    tree_.exportPoints(out);
}

}  // namespace locus
