// ActionOdometry: sensory-frame movement actions integrated into odometry observations.
#include <gtest/gtest.h>
#include <locus/io/ActionOdometry.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CActionRobotMovement3D.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/poses/CPosePDFGaussian.h>
#include <mrpt/system/datetime.h>

namespace
{
mrpt::obs::CActionCollection::Ptr move2d(double x, double y, double phi, double stamp)
{
    mrpt::obs::CActionRobotMovement2D m;
    m.poseChange = mrpt::poses::CPosePDFGaussian::Create(mrpt::poses::CPose2D(x, y, phi));
    m.timestamp = stamp > 0 ? mrpt::Clock::fromDouble(stamp) : INVALID_TIMESTAMP;
    auto acts = mrpt::obs::CActionCollection::Create();
    acts->insert(m);
    return acts;
}
}  // namespace

TEST(ActionOdometry, IntegratesPlanarIncrementsIntoOdometryObservations)
{
    locus::ActionOdometry ao;
    mrpt::obs::CObservationIMU next;
    next.timestamp = mrpt::Clock::fromDouble(100.5);
    const auto a1 = move2d(1.0, 0.0, M_PI / 2, 100.0);
    auto o = ao.update(a1, next);
    ASSERT_TRUE(o);
    EXPECT_EQ(o->sensorLabel, "ACTION_ODOMETRY");
    EXPECT_DOUBLE_EQ(mrpt::Clock::toDouble(o->timestamp), 100.0);  // the action's own stamp
    // The same collection again (the next observation of the same frame): nothing new.
    EXPECT_FALSE(ao.update(a1, next));
    // 1 m forward after turning left: +y. No stamp on the action: the frame's.
    o = ao.update(move2d(1.0, 0.0, 0.0, 0), next);
    ASSERT_TRUE(o);
    const auto od = std::dynamic_pointer_cast<mrpt::obs::CObservationOdometry>(o);
    ASSERT_TRUE(od);
    EXPECT_NEAR(od->odometry.x(), 1.0, 1e-12);
    EXPECT_NEAR(od->odometry.y(), 1.0, 1e-12);
    EXPECT_NEAR(od->odometry.phi(), M_PI / 2, 1e-12);
    EXPECT_DOUBLE_EQ(mrpt::Clock::toDouble(o->timestamp), 100.5);
    EXPECT_EQ(ao.count(), 2u);
    // No collection, or one without a movement: nothing.
    EXPECT_FALSE(ao.update(nullptr, next));
    EXPECT_FALSE(ao.update(mrpt::obs::CActionCollection::Create(), next));
}

TEST(ActionOdometry, SixDofIncrementsBecomeRobotPoses)
{
    locus::ActionOdometry ao("WHEELS");
    mrpt::obs::CObservationIMU next;
    next.timestamp = mrpt::Clock::fromDouble(5.0);
    mrpt::obs::CActionRobotMovement3D m;
    m.poseChange.mean = mrpt::poses::CPose3D(0.5, 0, 0.1, 0, 0.2, 0);
    auto acts = mrpt::obs::CActionCollection::Create();
    acts->insert(m);
    ASSERT_TRUE(ao.update(acts, next));
    auto acts2 = mrpt::obs::CActionCollection::Create();
    acts2->insert(m);
    const auto o = ao.update(acts2, next);
    const auto rp = std::dynamic_pointer_cast<mrpt::obs::CObservationRobotPose>(o);
    ASSERT_TRUE(rp);
    EXPECT_EQ(rp->sensorLabel, "WHEELS");
    const mrpt::poses::CPose3D expected = m.poseChange.mean + m.poseChange.mean;
    EXPECT_NEAR((rp->pose.mean.asVectorVal() - expected.asVectorVal()).norm(), 0.0, 1e-12);
}
