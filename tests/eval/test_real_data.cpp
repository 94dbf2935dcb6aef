#include <gtest/gtest.h>
#include <locus/eval/Evaluate.h>

#include "eval_test_util.h"
#include "locus_test_data.h"

namespace
{
const char* kBalm = "balm_os0_indoor/poses_tum.txt";

/// A large rigid change of world frame: 35 deg yaw, 8 deg roll, -5 deg pitch, t = (12.5, -7, 3).
Eigen::Isometry3d bigRigid()
{
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = (Eigen::AngleAxisd(locus::test::deg2rad(35), Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(locus::test::deg2rad(8), Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(locus::test::deg2rad(-5), Eigen::Vector3d::UnitY()))
                     .toRotationMatrix();
    X.translation() = Eigen::Vector3d(12.5, -7.0, 3.0);
    return X;
}
}  // namespace

TEST(EvalRealData, BalmReferenceAgainstItselfIsZero)
{
    LOCUS_REQUIRE_DATA(kBalm);
    const auto gt = locus::readTum(locus::test::dataPath(kBalm));
    ASSERT_EQ(gt.size(), 80u);
    for (auto a : {locus::Alignment::None, locus::Alignment::Origin, locus::Alignment::SE3,
                   locus::Alignment::Sim3})
    {
        locus::EvalOptions o;
        o.alignment = a;
        const auto r = locus::evaluate(gt, gt, o);
        EXPECT_EQ(r.matched, 80u);
        EXPECT_LT(r.ape.transRmse, 1e-12) << locus::alignmentName(a);
        EXPECT_LT(r.ape.rotMaxDeg, 1e-10) << locus::alignmentName(a);
        ASSERT_EQ(r.relative.size(), 3u) << "path " << r.gtPathLength << " m";
        for (const auto& s : r.relative) EXPECT_LT(s.transPercent, 1e-10);
        if (a == locus::Alignment::None)
        {
            EXPECT_EQ(r.ape.transMax, 0.0);
        }
    }
}

TEST(EvalRealData, BalmRigidlyShiftedRecoveredBySe3)
{
    LOCUS_REQUIRE_DATA(kBalm);
    const auto gt = locus::readTum(locus::test::dataPath(kBalm));
    const auto est = locus::test::transformed(gt, bigRigid());
    locus::EvalOptions o;
    o.alignment = locus::Alignment::None;
    const auto none = locus::evaluate(gt, est, o);
    EXPECT_GT(none.ape.transRmse, 1.0);  // the shift is visible without alignment
    o.alignment = locus::Alignment::SE3;
    const auto r = locus::evaluate(gt, est, o);
    EXPECT_FALSE(r.alignDegenerate);
    EXPECT_LT(r.ape.transRmse, 1e-9);
    EXPECT_LT(r.ape.transMax, 1e-9);
    EXPECT_LT(r.ape.rotMaxDeg, 1e-9);
    // The fitted transform is the inverse of the applied one.
    const Eigen::Isometry3d Xinv = bigRigid().inverse();
    EXPECT_LT((r.alignTransform.R - Xinv.linear()).norm(), 1e-9);
    EXPECT_LT((r.alignTransform.t - Xinv.translation()).norm(), 1e-9);
    for (const auto& s : r.relative)
    {
        EXPECT_GT(s.segments, 10u);
        EXPECT_LT(s.transPercent, 1e-9);
    }
}
