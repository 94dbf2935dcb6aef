#pragma once
#include <locus/common/PointCloud.h>
#include <locus/maps/LocalMap.h>
#include <locus/odometry/OdometryParams.h>

#include <Eigen/Geometry>
#include <memory>

namespace locus
{
/// The keyframe decision and the sliding-window local map (LOCUS 2.0 step 9, Sec. III-D): a scan
/// enters the map when the robot moved or turned far enough since the last keyframe; the window
/// follows the robot.
class KeyframeMap
{
   public:
    KeyframeMap(const LocalMapParams& map, const KeyframeParams& keyframes);

    /// The first scan: it defines the world frame and always enters the map.
    void start(const PointCloud& bodyScan, const Eigen::Isometry3d& T_world_body);
    /// Slides the window to the robot and inserts the scan if it is a keyframe and `insertable`
    /// (a scan whose scan-to-submap registration failed must not poison the map). Returns true if
    /// it was inserted.
    bool update(const PointCloud& bodyScan, const Eigen::Isometry3d& T_world_body, bool insertable);
    /// The registration target of the next scan-to-submap stage.
    std::shared_ptr<const RegistrationTarget> target() { return map_->target(); }
    std::size_t size() const { return map_->size(); }
    LocalMap& map() { return *map_; }

   private:
    void insert(const PointCloud& bodyScan, const Eigen::Isometry3d& T_world_body, bool laggable);

    KeyframeParams keyframes_;
    std::unique_ptr<LocalMap> map_;
    Eigen::Isometry3d lastKeyframe_ = Eigen::Isometry3d::Identity();
    PointCloud worldScan_;
};

}  // namespace locus
