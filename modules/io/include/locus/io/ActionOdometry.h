#pragma once
// Odometry stored as actions in the sensory-frame rawlog layout, as odometry observations.
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CObservation.h>
#include <mrpt/poses/CPose3D.h>

#include <cstddef>
#include <string>

namespace locus
{
/// In the action / sensory-frame rawlog layout (carmen2rawlog, rawlog-grabber, older MRPT tools)
/// the odometry is not an observation: each frame is preceded by an action collection whose
/// CActionRobotMovement2D / 3D holds the motion since the previous frame. This class integrates
/// those increments and turns each new action collection into the odometry observation the
/// pipeline reads (CObservationOdometry for 2D movements, CObservationRobotPose for 3D), so the
/// motion prior uses it like any other wheel odometry.
class ActionOdometry
{
   public:
    explicit ActionOdometry(std::string label = "ACTION_ODOMETRY") : label_(std::move(label)) {}

    /// `actions`: the reader's lastActions() after it returned `next`. Returns the odometry
    /// observation to process before `next` when `actions` is a collection not seen before and
    /// holds a movement; nullptr otherwise. Its stamp is the action's own when valid, else
    /// `next`'s (the frame's first observation).
    mrpt::obs::CObservation::Ptr update(const mrpt::obs::CActionCollection::Ptr& actions,
                                        const mrpt::obs::CObservation& next);
    /// Odometry observations made so far.
    std::size_t count() const { return count_; }
    /// The integrated pose (the start of the log is the origin).
    const mrpt::poses::CPose3D& pose() const { return pose_; }

   private:
    std::string label_;
    mrpt::obs::CActionCollection::Ptr last_;  // kept alive: a freed address could be reused
    mrpt::poses::CPose3D pose_;
    std::size_t count_ = 0;
};

}  // namespace locus
