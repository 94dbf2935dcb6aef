#include <locus/io/ActionOdometry.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CActionRobotMovement3D.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/poses/CPose2D.h>

namespace locus
{
mrpt::obs::CObservation::Ptr ActionOdometry::update(
    const mrpt::obs::CActionCollection::Ptr& actions, const mrpt::obs::CObservation& next)
{
    if (!actions || actions == last_) return nullptr;
    last_ = actions;
    mrpt::obs::CObservation::Ptr out;
    mrpt::system::TTimeStamp stamp = INVALID_TIMESTAMP;
    if (const auto m3 = actions->getActionByClass<mrpt::obs::CActionRobotMovement3D>())
    {
        pose_ = pose_ + m3->poseChange.mean;
        auto rp = mrpt::obs::CObservationRobotPose::Create();
        rp->pose.mean = pose_;
        out = rp;
        stamp = m3->timestamp;
    }
    else if (const auto m2 = actions->getActionByClass<mrpt::obs::CActionRobotMovement2D>())
    {
        if (!m2->poseChange) return nullptr;
        pose_ = pose_ + mrpt::poses::CPose3D(m2->poseChange->getMeanVal());
        auto od = mrpt::obs::CObservationOdometry::Create();
        od->odometry = mrpt::poses::CPose2D(pose_);
        out = od;
        stamp = m2->timestamp;
    }
    else
        return nullptr;
    out->sensorLabel = label_;
    out->timestamp = stamp != INVALID_TIMESTAMP ? stamp : next.timestamp;
    count_++;
    return out;
}

}  // namespace locus
