#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/preprocess/BodyFilter.h>
#include <locus/preprocess/CloudMerger.h>
#include <locus/preprocess/MotionCompensation.h>

#include <cmath>

namespace
{
locus::PointCloud cloudOf(int n, float x)
{
    locus::PointCloud c;
    for (int i = 0; i < n; i++) c.push_back(x, float(i), 0);
    return c;
}
}  // namespace

TEST(BodyFilter, DropsExactlyThePointsInsideTheYawedBox)
{
    locus::BodyFilterParams p;
    p.enabled = true;
    p.minX = -1;
    p.maxX = 1;
    p.minY = -0.25;
    p.maxY = 0.25;
    p.minZ = -1;
    p.maxZ = 1;
    p.yaw = M_PI / 2;  // the long side now along body y
    locus::PointCloud c;
    c.push_back(0, 0.9f, 0);         // inside (long side along y)
    c.push_back(0.9f, 0, 0);         // outside (short side along x)
    c.push_back(0, 0, 1.5f);         // outside (z)
    c.push_back(0.2f, -0.5f, 0.5f);  // inside
    c.intensity = {1, 2, 3, 4};
    EXPECT_EQ(locus::BodyFilter(p).filter(c), 2u);
    ASSERT_EQ(c.size(), 2u);
    EXPECT_FLOAT_EQ(c.x[0], 0.9f);
    EXPECT_FLOAT_EQ(c.intensity[0], 2.f);
    EXPECT_FLOAT_EQ(c.z[1], 1.5f);
    EXPECT_FLOAT_EQ(c.intensity[1], 3.f);
    p.minX = 2;
    EXPECT_THROW(locus::BodyFilter{p}, locus::Error);
}

TEST(CloudMerger, OneLidarGivesAScanPerCloud)
{
    locus::CloudMerger m;
    locus::MergedScan out;
    for (int k = 0; k < 5; k++)
    {
        ASSERT_TRUE(m.add("top", 0.1 * k, cloudOf(10, 1), Eigen::Vector3f::Zero(), out));
        EXPECT_DOUBLE_EQ(out.stamp, 0.1 * k);
        EXPECT_EQ(out.body.size(), 10u);
    }
}

TEST(CloudMerger, ThreeLidarsMergeWithTimeOffsetsAndSurviveDropouts)
{
    locus::CloudMergerParams p;
    p.syncTolerance = 0.05;
    p.healthTimeout = 1.0;
    p.expectedLidars = {"top", "front", "rear"};
    locus::CloudMerger m(p);
    locus::MergedScan out;
    int scans = 0;
    std::size_t minLidars = 99, maxLidars = 0;
    // 10 Hz for 6 s; "rear" is silent between t = 2 s and t = 4 s.
    for (int k = 0; k < 60; k++)
    {
        const double t = 0.1 * k;
        const bool rearOn = t < 2.0 || t >= 4.0;
        const char* labels[] = {"top", "front", "rear"};
        for (int l = 0; l < 3; l++)
        {
            if (l == 2 && !rearOn) continue;
            if (m.add(labels[l], t + 0.01 * l, cloudOf(10 + l, float(l)), Eigen::Vector3f::Zero(),
                      out))
            {
                scans++;
                minLidars = std::min(minLidars, out.lidars.size());
                maxLidars = std::max(maxLidars, out.lidars.size());
                ASSERT_TRUE(out.body.hasTime());
                if (out.lidars.size() == 3)
                {
                    EXPECT_EQ(out.body.size(), 33u);
                    EXPECT_NEAR(out.body.time.back(), 0.02, 1e-6);  // rear's offset from the cycle
                }
            }
        }
    }
    EXPECT_GE(scans, 59);  // one scan per cycle, none lost (the first late rear cloud is dropped)
    EXPECT_EQ(m.lateDropped(), 1u);
    EXPECT_EQ(maxLidars, 3u);
    EXPECT_EQ(minLidars, 2u);
    ASSERT_EQ(m.events().size(), 2u);
    EXPECT_EQ(m.events()[0].label, "rear");
    EXPECT_FALSE(m.events()[0].alive);
    EXPECT_GT(m.events()[0].stamp, 2.9);  // dropped after the 1 s timeout
    EXPECT_TRUE(m.events()[1].alive);
    EXPECT_NEAR(m.events()[1].stamp, 4.02, 1e-9);
}

TEST(MotionCompensation, UndoesAConstantYawRateExactly)
{
    // A sensor turning at 1 rad/s sees a fixed world point at (10, 0, 0) rotating backwards over
    // the sweep; compensation brings every sample back onto the point seen at t = 0.
    const Eigen::Vector3d w(0, 0, 1.0), v(2.0, 0, 0);
    locus::PointCloud c;
    for (int i = 0; i <= 100; i++)
    {
        const double t = 0.001 * i;
        const Eigen::Vector3d p =
            locus::MotionCompensation::constantTwist(v, w, t).inverse() * Eigen::Vector3d(10, 0, 0);
        c.push_back(float(p.x()), float(p.y()), float(p.z()));
        c.time.push_back(float(t));
    }
    locus::MotionCompensation mc(1000);
    ASSERT_TRUE(
        mc.apply(c, [&](double t) { return locus::MotionCompensation::constantTwist(v, w, t); }));
    for (std::size_t i = 0; i < c.size(); i++)
    {
        EXPECT_NEAR(c.x[i], 10.0, 2e-3) << i;
        EXPECT_NEAR(c.y[i], 0.0, 2e-3) << i;
    }
    locus::PointCloud noTime = cloudOf(3, 1);
    EXPECT_FALSE(mc.apply(noTime, [](double) { return Eigen::Isometry3d::Identity(); }));
}
