// PointsMapIcp: CICP-shaped registration of MRPT point maps with the odometry's GICP.
#include <gtest/gtest.h>
#include <locus/common/Trajectory.h>
#include <locus/interop/PointsMapIcp.h>
#include <locus/io/RawlogReader.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/slam/CICP.h>

#include <cmath>
#include <vector>

#include "locus_test_data.h"

namespace
{
/// Walls, floor and ceiling of a 12 x 8 x 3 m room with a pillar and a shelf (no symmetry), 0.1 m
/// apart.
mrpt::maps::CSimplePointsMap room()
{
    mrpt::maps::CSimplePointsMap m;
    for (float a = -6; a <= 6; a += 0.1f)
        for (float z = 0; z <= 3; z += 0.1f)
        {
            m.insertPoint(a, -4, z);
            m.insertPoint(a, 4, z);
            if (std::abs(a) <= 4)
            {
                m.insertPoint(-6, a, z);
                m.insertPoint(6, a, z);
            }
        }
    for (float x = -6; x <= 6; x += 0.1f)
        for (float y = -4; y <= 4; y += 0.1f) m.insertPoint(x, y, 0);
    for (float t = 0; t < 6.283f; t += 0.05f)
        for (float z = 0; z <= 3; z += 0.1f)
            m.insertPoint(2 + 0.3f * std::cos(t), 1 + 0.3f * std::sin(t), z);
    for (float x = -5; x <= -3; x += 0.05f)
        for (float z = 0; z <= 1.2f; z += 0.05f)
        {
            m.insertPoint(x, 3.5f, z);
            m.insertPoint(x, 3.0f, z);
        }
    return m;
}

mrpt::maps::CSimplePointsMap moved(const mrpt::maps::CSimplePointsMap& m,
                                   const mrpt::poses::CPose3D& T_ref_src)
{
    // The source's points in its own frame: p_src = T^-1 p_ref.
    mrpt::maps::CSimplePointsMap out;
    const mrpt::poses::CPose3D inv = -T_ref_src;
    for (std::size_t i = 0; i < m.size(); i++)
    {
        float x, y, z;
        m.getPoint(i, x, y, z);
        const auto p = inv.composePoint(mrpt::math::TPoint3D(x, y, z));
        out.insertPoint(float(p.x), float(p.y), float(p.z));
    }
    return out;
}
}  // namespace

TEST(PointsMapIcp, RecoversAKnownPoseBetweenTwoMaps)
{
    const auto ref = room();
    const mrpt::poses::CPose3D truth(0.3, -0.2, 0.05, 0.12, 0.02, -0.01);
    const auto src = moved(ref, truth);
    locus::PointsMapIcp icp;
    const auto r = icp.align(ref, src, mrpt::poses::CPose3D());
    ASSERT_TRUE(r.valid);
    EXPECT_TRUE(r.converged);
    EXPECT_GT(r.goodness, 0.99);
    EXPECT_LT((r.pose.mean.asVectorVal() - truth.asVectorVal()).norm(), 1e-4)
        << r.pose.mean << " vs " << truth;
    for (int k = 0; k < 6; k++) EXPECT_GT(r.pose.cov(k, k), 0.0);
    EXPECT_GT(r.hessianEigenvalues.minCoeff(), 0.0);
}

TEST(PointsMapIcp, AGuessCovarianceHoldsTheDirectionACorridorLeavesOpen)
{
    // A corridor along x (two walls, floor, ceiling): registration cannot see x.
    mrpt::maps::CSimplePointsMap ref;
    for (float x = -10; x <= 10; x += 0.1f)
        for (float s = -1.5f; s <= 1.5f; s += 0.1f)
        {
            ref.insertPoint(x, -1.5f, s + 1.5f);
            ref.insertPoint(x, 1.5f, s + 1.5f);
            ref.insertPoint(x, s, 0);
            ref.insertPoint(x, s, 3);
        }
    const mrpt::poses::CPose3D truth(0.0, 0.1, 0.0, 0.02, 0, 0);
    const auto src = moved(ref, truth);
    locus::PointsMapIcp icp;
    // The guess says x = 0.4 with 1 cm of uncertainty: x stays there, y and yaw follow the walls.
    mrpt::poses::CPose3DPDFGaussian guess;
    guess.mean = mrpt::poses::CPose3D(0.4, 0, 0, 0, 0, 0);
    guess.cov.setIdentity();
    guess.cov *= 0.01 * 0.01;
    const auto r = icp.align(ref, src, guess);
    ASSERT_TRUE(r.valid);
    EXPECT_NEAR(r.pose.mean.x(), 0.4, 0.01);
    EXPECT_NEAR(r.pose.mean.y(), 0.1, 0.005);
    EXPECT_NEAR(r.pose.mean.yaw(), 0.02, 0.002);
    EXPECT_GT(std::abs(r.weakestDirection.x()), 0.99);  // the corridor's axis
    EXPECT_GT(r.conditionNumber, 100.0);
}

TEST(PointsMapIcp, RealScanPairAgreesWithTheGroundTruthAndBeatsCicp)
{
    // Scans 26 and 27 of the sample (real OS0-128 indoors, 0.5 s apart, 0.16 m and 9 deg):
    // PointsMapIcp against MRPT's own point-to-point CICP from the same identity guess.
    locus::RawlogReader reader(locus::test::sourcePath("sample/balm_os0_indoor_30.rawlog"));
    const auto gt = locus::readTum(locus::test::sourcePath("sample/balm_os0_indoor_30_gt.tum"));
    std::vector<mrpt::maps::CPointsMap::Ptr> scans;
    mrpt::obs::CObservation::Ptr obs;
    while (reader.next(obs) && scans.size() < 28)
        if (const auto pc = std::dynamic_pointer_cast<mrpt::obs::CObservationPointCloud>(obs))
            scans.push_back(pc->pointcloud);
    ASSERT_EQ(scans.size(), 28u);
    // Thin both to ~1/8 of the points (as a caller would pass a voxelised map).
    auto thin = [](const mrpt::maps::CPointsMap& m)
    {
        mrpt::maps::CSimplePointsMap out;
        for (std::size_t i = 0; i < m.size(); i += 8)
        {
            float x, y, z;
            m.getPoint(i, x, y, z);
            if (x * x + y * y + z * z > 0.25f) out.insertPoint(x, y, z);
        }
        return out;
    };
    const auto ref = thin(*scans[26]), src = thin(*scans[27]);
    const mrpt::poses::CPose3D truth = locus::toCPose3D(gt[26].T.inverse() * gt[27].T);
    locus::PointsMapIcp icp;
    const auto ours = icp.align(ref, src, mrpt::poses::CPose3D());
    ASSERT_TRUE(ours.valid);
    const double ourErr =
        (ours.pose.mean.asVectorVal().head<3>() - truth.asVectorVal().head<3>()).norm();
    EXPECT_LT(ourErr, 0.02) << ours.pose.mean << " vs " << truth;
    EXPECT_NEAR(ours.pose.mean.yaw(), truth.yaw(), 0.005);

    mrpt::slam::CICP cicp;
    cicp.options.maxIterations = 40;
    mrpt::slam::CICP::TReturnInfo info;
    const auto theirs = cicp.Align3D(&ref, &src, mrpt::poses::CPose3D(), info);
    const double theirErr =
        (theirs->getMeanVal().asVectorVal().head<3>() - truth.asVectorVal().head<3>()).norm();
    std::printf("[ result ] step %.3f m; PointsMapIcp error %.4f m, CICP error %.4f m\n",
                truth.asVectorVal().head<3>().norm(), ourErr, theirErr);
    EXPECT_LE(ourErr, theirErr);
}
