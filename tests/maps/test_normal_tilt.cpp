// The normals' tilt variance (PointCloud::tilt) travels with each point into every map type and
// comes back through the registration target, exported points and removals.
#include "maps_test_util.h"

namespace locus::test
{
namespace
{
class MapTilt : public ::testing::TestWithParam<std::string>
{
};

/// A tilt that is an exact float function of the point (so a mix-up between points shows).
float tiltOf(float x, float y, float z)
{
    return 0.001f * (x + 2.0f * y + 4.0f * z + 200.0f);
}

PointCloud withTilts(PointCloud c)
{
    c.tilt.resize(c.size());
    for (std::size_t i = 0; i < c.size(); i++) c.tilt[i] = tiltOf(c.x[i], c.y[i], c.z[i]);
    return c;
}

TEST_P(MapTilt, EveryPointKeepsItsTiltAndPointsWithoutOneGetZero)
{
    auto map = makeInspectableMap(exactParams(GetParam()));
    std::mt19937 rng(3);
    const PointCloud a = withTilts(randomCloud(3000, rng, Eigen::Vector3f(-10, 0, 0), 5.0f));
    const PointCloud b = randomCloud(2000, rng, Eigen::Vector3f(10, 0, 0), 5.0f);  // no tilts
    map->insert(b);
    map->insert(a);
    map->removeBox({Eigen::Vector3d(-12, -10, -10), Eigen::Vector3d(-10, 10, 10)});
    map->sync();
    const auto target = map->target();
    std::size_t tilted = 0, untilted = 0;
    for (const PointCloud* c : {&a, &b})
        for (std::size_t i = 0; i < c->size(); i++)
        {
            if (c == &a && c->x[i] >= -12 && c->x[i] <= -10) continue;  // removed
            const float q[3] = {c->x[i], c->y[i], c->z[i]};
            std::uint32_t idx;
            float d2;
            ASSERT_TRUE(target->nearest(q, 1e-12f, idx, d2));
            const double expected = c == &a ? double(c->tilt[i]) : 0.0;
            ASSERT_EQ(target->normalTilt(idx), expected) << "point " << i;
            (c == &a ? tilted : untilted)++;
        }
    EXPECT_GT(tilted, 2000u);
    EXPECT_EQ(untilted, 2000u);
    PointCloud out;
    map->exportPoints(out);
    ASSERT_TRUE(out.hasTilt());
    for (std::size_t i = 0; i < out.size(); i++)
    {
        const bool fromA = out.x[i] < 0;
        ASSERT_EQ(out.tilt[i], fromA ? tiltOf(out.x[i], out.y[i], out.z[i]) : 0.0f);
    }
}

TEST_P(MapTilt, MapsOfCloudsWithoutTiltsHaveNone)
{
    auto map = makeInspectableMap(exactParams(GetParam()));
    std::mt19937 rng(5);
    map->insert(randomCloud(1000, rng, Eigen::Vector3f::Zero(), 5.0f));
    map->sync();
    PointCloud out;
    map->exportPoints(out);
    EXPECT_EQ(out.size(), 1000u);
    EXPECT_TRUE(out.tilt.empty());
    const float q[3] = {out.x[0], out.y[0], out.z[0]};
    std::uint32_t idx;
    float d2;
    ASSERT_TRUE(map->target()->nearest(q, 1e-12f, idx, d2));
    EXPECT_EQ(map->target()->normalTilt(idx), 0.0);
}

INSTANTIATE_TEST_SUITE_P(AllMaps, MapTilt,
                         ::testing::Values("double_buffered", "ikd_tree", "voxel_hash"),
                         mapTypeName);
}  // namespace
}  // namespace locus::test
