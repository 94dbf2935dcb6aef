#include <locus/odometry/KeyframeMap.h>

namespace locus
{
KeyframeMap::KeyframeMap(const LocalMapParams& map, const KeyframeParams& keyframes)
    : keyframes_(keyframes), map_(makeLocalMap(map))
{
}

void KeyframeMap::start(const PointCloud& bodyScan, const Eigen::Isometry3d& T_world_body)
{
    map_->updateRobotPosition(T_world_body.translation());
    insert(bodyScan, T_world_body);
}

bool KeyframeMap::update(const PointCloud& bodyScan, const Eigen::Isometry3d& T_world_body,
                         bool insertable)
{
    const Eigen::Isometry3d sinceKeyframe = lastKeyframe_.inverse() * T_world_body;
    map_->updateRobotPosition(T_world_body.translation());
    const bool moved = sinceKeyframe.translation().norm() > keyframes_.translation ||
                       Eigen::AngleAxisd(sinceKeyframe.linear()).angle() > keyframes_.rotation;
    if (!insertable || !moved) return false;
    insert(bodyScan, T_world_body);
    return true;
}

void KeyframeMap::insert(const PointCloud& bodyScan, const Eigen::Isometry3d& T_world_body)
{
    transformCloud(bodyScan, T_world_body.linear(), T_world_body.translation(), worldScan_);
    map_->insert(worldScan_);
    lastKeyframe_ = T_world_body;
}

}  // namespace locus
