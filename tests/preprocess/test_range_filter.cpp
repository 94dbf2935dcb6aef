#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/preprocess/RangeFilter.h>

#include <cmath>
#include <limits>

TEST(RangeFilter, DropsNonFiniteTooCloseAndTooFarExactly)
{
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    locus::PointCloud c;
    // kept: ranges 1, 119, 0.31, 50
    // near: 0, 0.2, 0.29 ; far: 200, 121.2 ; invalid: NaN, +Inf, -Inf
    const float pts[][3] = {{0, 0, 0},    {1, 0, 0},    {nan, 0, 0},   {0, 119, 0},
                            {0.2f, 0, 0}, {200, 0, 0},  {0, inf, 0},   {0, 0, 0.31f},
                            {70, 70, 70}, {0, 0, -inf}, {0.29f, 0, 0}, {30, 40, 0}};
    for (const auto& p : pts) c.push_back(p[0], p[1], p[2]);
    for (std::size_t i = 0; i < c.size(); i++)
    {
        c.intensity.push_back(float(i));
        c.time.push_back(0.01f * float(i));
    }
    locus::RangeFilter f({0.3, 120.0});
    EXPECT_EQ(f.filter(c), 4u);
    EXPECT_EQ(f.lastDroppedInvalid(), 3u);
    EXPECT_EQ(f.lastDroppedNear(), 3u);
    EXPECT_EQ(f.lastDroppedFar(), 2u);
    EXPECT_EQ(f.lastDropped(), 8u);
    ASSERT_EQ(c.size(), 4u);
    ASSERT_EQ(c.intensity.size(), 4u);
    ASSERT_EQ(c.time.size(), 4u);
    // Order preserved, channels compacted together.
    const float keptIdx[] = {1, 3, 7, 11};
    for (int i = 0; i < 4; i++)
    {
        EXPECT_EQ(c.intensity[i], keptIdx[i]);
        EXPECT_FLOAT_EQ(c.time[i], 0.01f * keptIdx[i]);
    }
    EXPECT_EQ(c.y[1], 119.0f);
    EXPECT_EQ(c.z[2], 0.31f);
    EXPECT_EQ(c.x[3], 30.0f);
}

TEST(RangeFilter, CompactsNormalsAndHandlesEmptyClouds)
{
    locus::PointCloud c;
    c.push_back(0.1f, 0, 0);
    c.push_back(5, 0, 0);
    c.nx = {1, 2};
    c.ny = {0, 0};
    c.nz = {0, 0};
    locus::RangeFilter f;
    EXPECT_EQ(f.filter(c), 1u);
    EXPECT_EQ(c.nx.size(), 1u);
    EXPECT_EQ(c.nx[0], 2.0f);
    locus::PointCloud empty;
    EXPECT_EQ(f.filter(empty), 0u);
    EXPECT_EQ(f.lastDropped(), 0u);
}

TEST(RangeFilter, RejectsInvalidParameters)
{
    EXPECT_THROW(locus::RangeFilter({-1.0, 10.0}), locus::Error);
    EXPECT_THROW(locus::RangeFilter({5.0, 5.0}), locus::Error);
    EXPECT_THROW(locus::RangeFilter({std::nan(""), 10.0}), locus::Error);
    EXPECT_NO_THROW(locus::RangeFilter({0.0, std::numeric_limits<double>::infinity()}));
}
