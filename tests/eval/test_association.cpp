#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/eval/Association.h>

#include <algorithm>

#include "eval_test_util.h"

using locus::test::straightLine;

TEST(EvalAssociation, IdenticalStampsMatchOneToOne)
{
    const auto gt = straightLine(20, 0.5);
    const auto pairs = locus::associate(gt, gt);
    ASSERT_EQ(pairs.size(), 20u);
    for (std::size_t i = 0; i < pairs.size(); i++)
    {
        EXPECT_EQ(pairs[i].gt.t, gt[i].t);
        EXPECT_EQ(pairs[i].est.t, gt[i].t);
    }
}

TEST(EvalAssociation, EachGtPoseUsedOnceAndNearestWins)
{
    // gt at 10 Hz; est at 0.1k + 0.004 and 0.1k + 0.012 (both within max-dt 0.02 of gt k).
    // The first takes gt k (nearer); the second may not reuse it and gt k+1 is 0.088 s away.
    const auto gt = straightLine(10, 1.0, 0.0);
    locus::Trajectory est;
    for (int k = 0; k < 10; k++)
    {
        est.push_back(locus::test::pose(0.1 * k + 0.004, Eigen::Vector3d::Zero()));
        est.push_back(locus::test::pose(0.1 * k + 0.012, Eigen::Vector3d::Zero()));
    }
    const auto pairs = locus::associate(gt, est, 0.02);
    ASSERT_EQ(pairs.size(), 10u);
    for (int k = 0; k < 10; k++)
    {
        EXPECT_DOUBLE_EQ(pairs[k].gt.t, 0.1 * k);
        EXPECT_DOUBLE_EQ(pairs[k].est.t, 0.1 * k + 0.004);
    }

    // Nearest of two candidates: est 0.04 lies 0.01 from gt 0.03 and 0.02 from gt 0.06.
    locus::Trajectory g2{locus::test::pose(0.0, {0, 0, 0}), locus::test::pose(0.03, {1, 0, 0}),
                         locus::test::pose(0.06, {2, 0, 0})};
    locus::Trajectory e2{locus::test::pose(0.0, {0, 0, 0}), locus::test::pose(0.04, {0, 0, 0})};
    const auto p2 = locus::associate(g2, e2, 0.05);
    ASSERT_EQ(p2.size(), 2u);
    EXPECT_DOUBLE_EQ(p2[1].gt.t, 0.03);
}

TEST(EvalAssociation, UnsortedInputIsSorted)
{
    auto gt = straightLine(8, 1.0);
    auto est = gt;
    std::reverse(est.begin(), est.end());
    std::swap(gt[2], gt[5]);
    const auto pairs = locus::associate(gt, est);
    ASSERT_EQ(pairs.size(), 8u);
    for (std::size_t i = 0; i < pairs.size(); i++)
    {
        EXPECT_EQ(pairs[i].gt.t, pairs[i].est.t);
        EXPECT_EQ(pairs[i].gt.T.translation().x(), static_cast<double>(i));
        if (i)
        {
            EXPECT_GT(pairs[i].gt.t, pairs[i - 1].gt.t);
        }
    }
}

TEST(EvalAssociation, ClockOffsetLargerThanMaxDtThrows)
{
    const auto gt = straightLine(30, 1.0, 1630577758.5);  // UNIX time
    // 0.05 s offset > max-dt 0.02: nothing matches.
    auto est = straightLine(30, 1.0, 1630577758.55);
    EXPECT_THROW(locus::associate(gt, est, 0.02), locus::Error);
    // ... but it does within max-dt 0.06.
    EXPECT_EQ(locus::associate(gt, est, 0.06).size(), 30u);

    // Dataset time vs UNIX time: the message shows counts and both time ranges.
    est = straightLine(25, 1.0, 0.0);
    try
    {
        locus::associate(gt, est, 0.02);
        FAIL() << "expected locus::Error";
    }
    catch (const locus::Error& e)
    {
        const std::string m = e.what();
        EXPECT_NE(m.find("only 0 pose(s) matched"), std::string::npos) << m;
        EXPECT_NE(m.find("estimate has 25 poses"), std::string::npos) << m;
        EXPECT_NE(m.find("ground truth has 30 poses"), std::string::npos) << m;
        EXPECT_NE(m.find("1630577758.500"), std::string::npos) << m;
        EXPECT_NE(m.find("t 0.000 .. 2.400 s"), std::string::npos) << m;
    }
    // A single match is not enough either.
    locus::Trajectory one{gt[0]};
    EXPECT_THROW(locus::associate(gt, one), locus::Error);
    EXPECT_THROW(locus::associate(gt, gt, -1.0), locus::Error);
}
