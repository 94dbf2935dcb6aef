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
    insert(bodyScan, T_world_body, false);
}

bool KeyframeMap::update(const PointCloud& bodyScan, const Eigen::Isometry3d& T_world_body,
                         bool insertable)
{
    const Eigen::Isometry3d sinceKeyframe = lastKeyframe_.inverse() * T_world_body;
    map_->updateRobotPosition(T_world_body.translation());
    const bool turned = Eigen::AngleAxisd(sinceKeyframe.linear()).angle() > keyframes_.rotation;
    const bool moved = sinceKeyframe.translation().norm() > keyframes_.translation || turned;
    if (!insertable || !moved) return false;
    // A keyframe made for a turn shows what the next scans see and the map does not yet (a
    // handheld sensor at 1 Hz turns up to 70 deg per scan): it is needed at once. One made for
    // the distance mostly re-observes the map: it may come map.deterministic_lag scans late.
    insert(bodyScan, T_world_body, !turned);
    return true;
}

void KeyframeMap::insert(const PointCloud& bodyScan, const Eigen::Isometry3d& T_world_body,
                         bool laggable)
{
    transformCloud(bodyScan, T_world_body.linear(), T_world_body.translation(), worldScan_);
    if (laggable)
        map_->insertLaggable(worldScan_);
    else
        map_->insert(worldScan_);
    lastKeyframe_ = T_world_body;
}

}  // namespace locus
