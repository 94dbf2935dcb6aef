#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/eval/Evaluate.h>

#include <cmath>

#include "eval_test_util.h"

using locus::Alignment;
using locus::test::deg2rad;
using locus::test::pose;
using locus::test::rotZ;

namespace
{
locus::EvalResult eval(const locus::Trajectory& gt, const locus::Trajectory& est, Alignment a,
                       std::vector<double> lengths = {1, 5, 10})
{
    locus::EvalOptions o;
    o.alignment = a;
    o.segmentLengths = std::move(lengths);
    return locus::evaluate(gt, est, o);
}

/// A non-planar trajectory with varied orientations (used by several tests).
locus::Trajectory wiggly()
{
    locus::Trajectory tr;
    for (int k = 0; k < 60; k++)
    {
        const double a = 0.1 * k;
        const Eigen::Matrix3d R = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(0.2 * std::sin(a), Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
        tr.push_back(pose(
            10.0 + 0.1 * k,
            Eigen::Vector3d(4 * std::cos(a) + 0.5 * k, 3 * std::sin(a), 0.3 * std::sin(2 * a)), R));
    }
    return tr;
}
}  // namespace

TEST(EvalMetrics, TrajectoryAgainstItselfIsZero)
{
    const auto gt = wiggly();
    for (Alignment a : {Alignment::None, Alignment::Origin, Alignment::SE3, Alignment::Sim3})
    {
        const auto r = eval(gt, gt, a);
        EXPECT_EQ(r.matched, gt.size());
        EXPECT_LT(r.ape.transRmse, 1e-12) << locus::alignmentName(a);
        EXPECT_LT(r.ape.transMax, 1e-12);
        EXPECT_LT(r.ape.rotMaxDeg, 1e-12);
        ASSERT_EQ(r.relative.size(), 3u);
        for (const auto& s : r.relative)
        {
            EXPECT_GT(s.segments, 0u);
            EXPECT_LT(s.transPercent, 1e-12);
            EXPECT_LT(s.rotDegPerM, 1e-12);
        }
        if (a == Alignment::None)
        {
            EXPECT_EQ(r.ape.transRmse, 0.0);
            EXPECT_EQ(r.ape.rotMaxDeg, 0.0);
        }
    }
}

TEST(EvalMetrics, ConstantTranslationOffset)
{
    // est = gt + (0.3, -0.4, 0): every error is |(0.3, -0.4, 0)| = 0.5 (3-4-5 triangle).
    const auto gt = wiggly();
    auto est = gt;
    for (auto& p : est) p.T.translation() += Eigen::Vector3d(0.3, -0.4, 0.0);
    const auto none = eval(gt, est, Alignment::None);
    EXPECT_NEAR(none.ape.transRmse, 0.5, 1e-12);
    EXPECT_NEAR(none.ape.transMean, 0.5, 1e-12);
    EXPECT_NEAR(none.ape.transMedian, 0.5, 1e-12);
    EXPECT_NEAR(none.ape.transMax, 0.5, 1e-12);
    EXPECT_NEAR(none.ape.transStd, 0.0, 1e-7);  // sqrt of a rounding-level variance
    EXPECT_EQ(none.ape.rotMaxDeg, 0.0);
    // A world-frame translation cancels in est_i^-1 est_j: no relative error.
    for (const auto& s : none.relative) EXPECT_LT(s.transPercent, 1e-12);
    const auto origin = eval(gt, est, Alignment::Origin);
    EXPECT_LT(origin.ape.transRmse, 1e-12);
    EXPECT_LT(origin.ape.transMax, 1e-12);
    EXPECT_LT((origin.alignTransform.t - Eigen::Vector3d(-0.3, 0.4, 0.0)).norm(), 1e-12);
}

TEST(EvalMetrics, YawRotationAboutOrigin)
{
    // est_k = Rz(10 deg) * gt_k. Rotating p about z moves it by |p - Rz p| = 2 r sin(5 deg), where
    // r = |p_xy| (z is unchanged). Radii: (3,4,.5) -> 5, (0,2,1) -> 2, (-1,0,2) -> 1, (0,-1,-1) ->
    // 1, (2,2,0) -> sqrt(8). Hand computation:
    //   mean r^2 = (25 + 4 + 1 + 1 + 8) / 5 = 7.8
    //   RMSE = 2 sin(5 deg) sqrt(7.8) = 2 * 0.0871557427 * 2.7928480087 = 0.4868254852
    //   mean = 2 sin(5 deg) (5 + 2 + 1 + 1 + 2.8284271247) / 5 = 0.4123661406, max = 10 sin(5 deg)
    // Rotation error: R_gt^T Rz R_gt is a rotation by 10 deg for every pose.
    const Eigen::Vector3d P[5] = {{3, 4, 0.5}, {0, 2, 1}, {-1, 0, 2}, {0, -1, -1}, {2, 2, 0}};
    locus::Trajectory gt, est;
    for (int k = 0; k < 5; k++)
    {
        const Eigen::Matrix3d R =
            (Eigen::AngleAxisd(0.7 * k, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
        gt.push_back(pose(k, P[k], R));
        est.push_back(pose(k, rotZ(deg2rad(10)) * P[k], rotZ(deg2rad(10)) * R));
    }
    const auto none = eval(gt, est, Alignment::None);
    EXPECT_NEAR(none.ape.transRmse, 2 * std::sin(deg2rad(5)) * std::sqrt(7.8), 1e-12);
    EXPECT_NEAR(none.ape.transRmse, 0.4868254852, 1e-10);
    EXPECT_NEAR(none.ape.transMean, 0.4123661406, 1e-10);
    EXPECT_NEAR(none.ape.transMax, 10 * std::sin(deg2rad(5)), 1e-12);
    EXPECT_NEAR(none.ape.transMedian, 2 * 2 * std::sin(deg2rad(5)), 1e-12);  // r = 2
    EXPECT_NEAR(none.ape.rotMeanDeg, 10.0, 1e-10);
    EXPECT_NEAR(none.ape.rotMaxDeg, 10.0, 1e-10);

    const auto se3 = eval(gt, est, Alignment::SE3);
    EXPECT_FALSE(se3.alignDegenerate);
    EXPECT_LT(se3.ape.transRmse, 1e-12);
    EXPECT_LT(se3.ape.rotMaxDeg, 1e-10);
    EXPECT_NEAR(locus::rotationAngleDeg(se3.alignTransform.R), 10.0, 1e-10);
}

TEST(EvalMetrics, BodyFrameSplitsAlongTrackHeightAndPitch)
{
    // A reference heading along world +y (yaw 90 deg: body x = world y), 1 m per pose. The
    // estimate over-travels 1 % (world +y), climbs 2 mm per metre (world z) and is pitched by
    // 1 deg: in the reference's body frame the error at pose k is (0.01 k, 0, 0.002 k) and the
    // rotation error the rotation vector (0, 1 deg, 0).
    const int n = 11;
    const double pitch = deg2rad(1.0);
    locus::Trajectory gt, est;
    for (int k = 0; k < n; k++)
    {
        const Eigen::Matrix3d R = rotZ(deg2rad(90));
        gt.push_back(pose(k, Eigen::Vector3d(0, k, 0), R));
        est.push_back(
            pose(k, Eigen::Vector3d(0, 1.01 * k, 0.002 * k),
                 R * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix()));
    }
    const auto r = eval(gt, est, Alignment::None);
    double sumK2 = 0;
    for (int k = 0; k < n; k++) sumK2 += double(k * k);
    const double rmsK = std::sqrt(sumK2 / n);  // sqrt(35)
    EXPECT_NEAR(r.ape.bodyTrans[0].rmse, 0.01 * rmsK, 1e-12);
    EXPECT_NEAR(r.ape.bodyTrans[0].maxAbs, 0.01 * (n - 1), 1e-12);
    EXPECT_LT(r.ape.bodyTrans[1].maxAbs, 1e-12);
    EXPECT_NEAR(r.ape.bodyTrans[2].rmse, 0.002 * rmsK, 1e-12);
    EXPECT_NEAR(r.ape.bodyTrans[2].maxAbs, 0.002 * (n - 1), 1e-12);
    // the components make up the APE: rmse^2 summed over the axes is the APE rmse^2
    EXPECT_NEAR(std::hypot(r.ape.bodyTrans[0].rmse, r.ape.bodyTrans[2].rmse), r.ape.transRmse,
                1e-12);
    EXPECT_NEAR(r.ape.bodyRotDeg[1].rmse, 1.0, 1e-9);
    EXPECT_NEAR(r.ape.bodyRotDeg[1].maxAbs, 1.0, 1e-9);
    EXPECT_LT(r.ape.bodyRotDeg[0].maxAbs + r.ape.bodyRotDeg[2].maxAbs, 1e-9);
    // the largest error is the last pose's, 10 m along the reference
    EXPECT_NEAR(r.ape.maxAtDistance, double(n - 1), 1e-12);
    EXPECT_NEAR(r.ape.maxBody.x(), 0.01 * (n - 1), 1e-12);
    EXPECT_NEAR(r.ape.maxBody.y(), 0.0, 1e-12);
    EXPECT_NEAR(r.ape.maxBody.z(), 0.002 * (n - 1), 1e-12);
    // a sign: an estimate that falls behind has a negative along-track error
    auto behind = gt;
    for (auto& p : behind) p.T.translation() *= 0.98;
    const auto b = eval(gt, behind, Alignment::None);
    EXPECT_NEAR(b.ape.maxBody.x(), -0.02 * (n - 1), 1e-12);
}

TEST(EvalMetrics, AlternatingLateralOffsetGivesRmseD)
{
    // est_k = gt_k + (-1)^k d * (body y axis of gt_k): every error is exactly d, so RMSE = mean =
    // median = max = d and std = 0.
    const double d = 0.05;
    const auto gt = locus::test::circle(40, 5.0);
    auto est = gt;
    for (std::size_t k = 0; k < est.size(); k++)
        est[k].T.translation() += (k % 2 ? -d : d) * gt[k].T.linear().col(1);
    const auto r = eval(gt, est, Alignment::None);
    EXPECT_NEAR(r.ape.transRmse, d, 1e-14);
    EXPECT_NEAR(r.ape.transMean, d, 1e-14);
    EXPECT_NEAR(r.ape.transMedian, d, 1e-14);
    EXPECT_NEAR(r.ape.transMax, d, 1e-14);
    EXPECT_NEAR(r.ape.transStd, 0.0, 1e-7);
    EXPECT_EQ(r.ape.rotMaxDeg, 0.0);
    // Origin alignment shifts every est pose by -d n_0 (n_k = lateral unit vector of pose k), so
    // e_k^2 = d^2 |(-1)^k n_k - n_0|^2 = d^2 (2 - 2 (-1)^k cos(2 pi k / 40)); the alternating
    // cosine sum over k = 0..39 is 0, hence RMSE = d sqrt(2) exactly.
    const auto o = eval(gt, est, Alignment::Origin);
    EXPECT_NEAR(o.ape.transRmse, d * std::sqrt(2.0), 1e-14);
}

TEST(EvalMetrics, ScaledStraightLineGivesOnePercentDrift)
{
    // gt every 0.25 m along x (exact in binary, so travelled distances are exact), est scaled
    // by 1.01. For a segment of length L: gt rel = (L, 0, 0), est rel = (1.01 L, 0, 0), E = (0.01
    // L, 0, 0)
    // -> 1 % for every segment. Starts with a full L ahead on 20 m (81 poses): L = 1 -> i <= 76
    // (77 segments), L = 5 -> 61, L = 10 -> 41. L = 50 is longer than the path: skipped.
    const auto gt = locus::test::straightLine(81, 0.25);
    auto est = gt;
    for (auto& p : est) p.T.translation() *= 1.01;
    const auto r = eval(gt, est, Alignment::Origin, {1, 5, 10, 50});
    EXPECT_DOUBLE_EQ(r.gtPathLength, 20.0);
    ASSERT_EQ(r.relative.size(), 3u);
    const std::size_t expectSegs[3] = {77, 61, 41};
    for (int i = 0; i < 3; i++)
    {
        EXPECT_EQ(r.relative[i].segments, expectSegs[i]) << "L " << r.relative[i].length;
        EXPECT_NEAR(r.relative[i].transPercent, 1.0, 1e-12);
        EXPECT_EQ(r.relative[i].rotDegPerM, 0.0);
    }
    ASSERT_EQ(r.skippedLengths.size(), 1u);
    EXPECT_EQ(r.skippedLengths[0], 50.0);
    // Collinear positions: se3 flags the rotation about the line as unobservable.
    EXPECT_TRUE(eval(gt, est, Alignment::SE3).alignDegenerate);
    // sim3 removes the scale: scale 1/1.01, no drift left.
    const auto s = eval(gt, est, Alignment::Sim3);
    EXPECT_NEAR(s.alignTransform.s, 1.0 / 1.01, 1e-12);
    EXPECT_LT(s.ape.transMax, 1e-12);
    EXPECT_LT(s.relative[0].transPercent, 1e-10);
}

TEST(EvalMetrics, HandComputedApeAndRelativeError)
{
    // Independent hand computation (cos 6 deg = 0.9945218954, sin 6 deg = 0.1045284633):
    //   gt  : (0,0,0), (1,0,0), (2,0,0), identity rotations.
    //   est0 = I; est1 = [Rz(6 deg) | (1, 0.1, 0)]; est2 = est1 * [I | (1,0,0)]
    //        = [Rz(6 deg) | (1 + cos6, 0.1 + sin6, 0)] = (1.9945218954, 0.2045284633, 0).
    // APE (origin alignment is the identity here since est0 = gt0):
    //   e = 0, 0.1, sqrt(0.0054781046^2 + 0.2045284633^2) = 0.2046018131
    //   RMSE = sqrt((0 + 0.01 + 0.0418619019) / 3) = 0.1314811798, mean = 0.1015339377,
    //   median = 0.1, max = 0.2046018131, std = sqrt(mean(e^2) - mean^2) = 0.0835353825;
    //   rotation 0, 6, 6 deg -> mean 4, max 6.
    // Relative, L = 1: (i=0, j=1): E = [I|(-1,0,0)] est1 = [Rz6 | (0, 0.1, 0)] -> 10 %, 6 deg/m;
    //   (i=1, j=2): est1^-1 est2 = [I|(1,0,0)] = gt rel -> 0. Means: 5 %, 3 deg/m, 2 segments.
    // Relative, L = 2: (0, 2): E = [Rz6 | (cos6 - 1, 0.1 + sin6, 0)] -> 0.2046018131 / 2
    // = 10.2300907 %,
    //   6 / 2 = 3 deg/m, 1 segment.
    const double a = deg2rad(6);
    const locus::Trajectory gt{pose(0, {0, 0, 0}), pose(1, {1, 0, 0}), pose(2, {2, 0, 0})};
    locus::Trajectory est{pose(0, {0, 0, 0}), pose(1, {1, 0.1, 0}, rotZ(a))};
    est.push_back(pose(2, est[1].T * Eigen::Vector3d(1, 0, 0), rotZ(a)));
    const auto r = eval(gt, est, Alignment::Origin, {1, 2, 5});
    EXPECT_EQ(r.matched, 3u);
    EXPECT_NEAR(r.ape.transRmse, 0.1314811798, 1e-10);
    EXPECT_NEAR(r.ape.transMean, 0.1015339377, 1e-10);
    EXPECT_NEAR(r.ape.transMedian, 0.1, 1e-14);
    EXPECT_NEAR(r.ape.transMax, 0.2046018131, 1e-10);
    EXPECT_NEAR(r.ape.transStd, 0.0835353825, 1e-10);
    EXPECT_NEAR(r.ape.rotMeanDeg, 4.0, 1e-12);
    EXPECT_NEAR(r.ape.rotMaxDeg, 6.0, 1e-12);
    ASSERT_EQ(r.relative.size(), 2u);
    EXPECT_EQ(r.relative[0].segments, 2u);
    EXPECT_NEAR(r.relative[0].transPercent, 5.0, 1e-12);
    EXPECT_NEAR(r.relative[0].rotDegPerM, 3.0, 1e-12);
    EXPECT_EQ(r.relative[1].segments, 1u);
    EXPECT_NEAR(r.relative[1].transPercent, 10.2300907, 1e-7);
    EXPECT_NEAR(r.relative[1].rotDegPerM, 3.0, 1e-12);
    ASSERT_EQ(r.skippedLengths.size(), 1u);
    EXPECT_EQ(r.skippedLengths[0], 5.0);
}

TEST(EvalMetrics, MedianOfEvenCountAndBadOptions)
{
    // Errors 1, 2, 3, 4 (offsets along x on separate poses): median 2.5.
    locus::Trajectory gt, est;
    for (int k = 0; k < 4; k++)
    {
        gt.push_back(pose(k, Eigen::Vector3d(10.0 * k, 0, 0)));
        est.push_back(pose(k, Eigen::Vector3d(10.0 * k + (k == 0   ? 3
                                                          : k == 1 ? 1
                                                          : k == 2 ? 4
                                                                   : 2),
                                              0, 0)));
    }
    const auto r = eval(gt, est, Alignment::None);
    EXPECT_DOUBLE_EQ(r.ape.transMedian, 2.5);
    EXPECT_DOUBLE_EQ(r.ape.transMean, 2.5);
    EXPECT_DOUBLE_EQ(r.ape.transRmse, std::sqrt(30.0 / 4));
    EXPECT_DOUBLE_EQ(r.ape.transStd, std::sqrt(1.25));
    EXPECT_THROW(eval(gt, est, Alignment::None, {1, -2}), locus::Error);
    EXPECT_THROW(locus::parseAlignment("se2"), locus::Error);
    EXPECT_EQ(locus::parseAlignment("sim3"), Alignment::Sim3);
}
