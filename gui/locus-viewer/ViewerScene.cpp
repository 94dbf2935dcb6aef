#include "ViewerScene.h"

#include <locus/common/Trajectory.h>
#include <locus/viz/Colormap.h>
#include <mrpt/opengl/CGridPlaneXY.h>
#include <mrpt/opengl/stock_objects.h>

#include <algorithm>
#include <cmath>

namespace locus
{
ViewerScene::ViewerScene(mrpt::opengl::COpenGLScene& scene)
    : scan_(mrpt::opengl::CPointCloud::Create()),
      map_(mrpt::opengl::CPointCloudColoured::Create()),
      path_(mrpt::opengl::CSetOfLines::Create()),
      robot_(mrpt::opengl::stock_objects::CornerXYZ(1.5f))
{
    scene.getViewport()->setCustomBackgroundColor(mrpt::img::TColorf(0.08f, 0.09f, 0.11f));
    auto grid = mrpt::opengl::CGridPlaneXY::Create(-100, 100, -100, 100, 0, 5);
    grid->setColor_u8(mrpt::img::TColor(70, 70, 80));
    scene.insert(grid);
    map_->setPointSize(2.0f);
    map_->enableVariablePointSize(false);
    scene.insert(map_);
    scan_->setPointSize(3.0f);
    scan_->enableVariablePointSize(false);
    scan_->setColor_u8(mrpt::img::TColor(255, 140, 0));
    scene.insert(scan_);
    path_->setLineWidth(3.0f);
    path_->setColor_u8(mrpt::img::TColor(255, 48, 48));
    scene.insert(path_);
    scene.insert(robot_);
}

void ViewerScene::setScan(const PointCloud& body, const Eigen::Isometry3d& pose)
{
    const Eigen::Matrix3f R = pose.linear().cast<float>();
    const Eigen::Vector3f t = pose.translation().cast<float>();
    scan_->resize(body.size());
    for (std::size_t i = 0; i < body.size(); i++)
    {
        const Eigen::Vector3f w = R * Eigen::Vector3f(body.x[i], body.y[i], body.z[i]) + t;
        scan_->setPoint_fast(i, w.x(), w.y(), w.z());
    }
}

void ViewerScene::setMap(const PointCloud& world)
{
    // Height colour range: 2nd-98th percentile of a sample.
    scratch_.clear();
    const std::size_t stride = std::max<std::size_t>(1, world.size() / 50000);
    for (std::size_t i = 0; i < world.size(); i += stride) scratch_.push_back(world.z[i]);
    float lo = 0, hi = 1;
    if (!scratch_.empty())
    {
        auto q = [&](double f)
        {
            const auto k = static_cast<std::size_t>(f * (scratch_.size() - 1));
            std::nth_element(scratch_.begin(), scratch_.begin() + k, scratch_.end());
            return scratch_[k];
        };
        lo = q(0.02);
        hi = q(0.98);
    }
    if (!(hi > lo)) hi = lo + 1;
    map_->resize(world.size());
    for (std::size_t i = 0; i < world.size(); i++)
    {
        const mrpt::img::TColor c = colormapMap((world.z[i] - lo) / (hi - lo));
        map_->setPoint_fast(i, mrpt::math::TPointXYZfRGBAu8(world.x[i], world.y[i], world.z[i], c.R,
                                                            c.G, c.B, 255));
    }
}

void ViewerScene::addPose(const Eigen::Isometry3d& pose)
{
    const Eigen::Vector3d p = pose.translation();
    if (havePose_) path_->appendLine(last_.x(), last_.y(), last_.z(), p.x(), p.y(), p.z());
    last_ = p;
    havePose_ = true;
    robot_->setPose(toCPose3D(pose));
}

void ViewerScene::setLayers(const ViewerLayers& l)
{
    scan_->setVisibility(l.scan);
    map_->setVisibility(l.map);
    path_->setVisibility(l.trajectory);
}

}  // namespace locus
