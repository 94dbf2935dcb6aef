#pragma once
// The 3D objects of the live viewer: the local map (coloured by height), the current scan, the
// trajectory and the robot frame. Plain setters, so the window loop stays thin.
#include <locus/common/PointCloud.h>
#include <mrpt/opengl/COpenGLScene.h>
#include <mrpt/opengl/CPointCloud.h>
#include <mrpt/opengl/CPointCloudColoured.h>
#include <mrpt/opengl/CSetOfLines.h>
#include <mrpt/opengl/CSetOfObjects.h>

#include <Eigen/Geometry>

namespace locus
{
/// Which layers are drawn (keys 1-3 toggle them).
struct ViewerLayers
{
    bool scan = true, map = true, trajectory = true;
};

class ViewerScene
{
   public:
    /// Inserts the viewer's objects into `scene` (call with the scene locked).
    explicit ViewerScene(mrpt::opengl::COpenGLScene& scene);

    /// The current scan (body frame) drawn at `pose`.
    void setScan(const PointCloud& body, const Eigen::Isometry3d& pose);
    /// Replaces the map layer (world frame), coloured by height (2nd-98th percentile range).
    void setMap(const PointCloud& world);
    /// Appends a pose to the trajectory and moves the robot frame there.
    void addPose(const Eigen::Isometry3d& pose);
    void setLayers(const ViewerLayers& layers);

   private:
    mrpt::opengl::CPointCloud::Ptr scan_;
    mrpt::opengl::CPointCloudColoured::Ptr map_;
    mrpt::opengl::CSetOfLines::Ptr path_;
    mrpt::opengl::CSetOfObjects::Ptr robot_;
    bool havePose_ = false;
    Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
    std::vector<float> scratch_;
};

}  // namespace locus
