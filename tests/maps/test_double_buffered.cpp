// Double-buffered map specifics: de-duplication semantics (first point per voxel, as the
// original's octree map), replay of points inserted during a rebuild, real-time mode.
#include <locus/maps/DoubleBufferedMap.h>

#include <cmath>
#include <set>

#include "maps_test_util.h"

namespace locus::test
{
namespace
{
TEST(DoubleBufferedMap, DeduplicationKeepsTheFirstPointOfEachVoxel)
{
    LocalMapParams p = exactParams("double_buffered");
    p.voxelLeaf = 0.25;
    p.deterministic = false;  // batches merge differently; the result must not depend on it
    DoubleBufferedMap map(p);
    std::mt19937 rng(12);
    std::set<std::tuple<long, long, long>> seen;
    std::vector<P3> expect;
    for (int batch = 0; batch < 12; batch++)
    {
        const PointCloud c = randomCloud(4000, rng, Eigen::Vector3f::Zero(), 3.0f);
        map.insert(c);
        for (std::size_t i = 0; i < c.size(); i++)
        {
            const std::tuple<long, long, long> k{long(std::floor(c.x[i] * 4.0)),
                                                 long(std::floor(c.y[i] * 4.0)),
                                                 long(std::floor(c.z[i] * 4.0))};
            if (seen.insert(k).second) expect.push_back({c.x[i], c.y[i], c.z[i]});
        }
    }
    map.sync();
    std::sort(expect.begin(), expect.end());
    PointCloud out;
    map.exportPoints(out);
    EXPECT_EQ(sortedPoints(out), expect);
    EXPECT_GT(expect.size(), 12000u);  // up to 24^3 voxels, most of them hit
    EXPECT_LT(expect.size(), 13825u);
    EXPECT_GE(map.rebuilds(), 1u);
    auto q = randomQueries(40, rng, Eigen::Vector3f::Zero(), 3.5f);
    expectExactSearches(map, expect, q);
}

TEST(DoubleBufferedMap, RealTimeModeServesTheLastFinishedSnapshot)
{
    LocalMapParams p = exactParams("double_buffered");
    p.deterministic = false;
    DoubleBufferedMap map(p);
    std::mt19937 rng(13);
    map.insert(randomCloud(50000, rng, Eigen::Vector3f::Zero(), 10.0f));
    map.sync();
    auto before = map.snapshot();
    ASSERT_EQ(before->size(), 50000u);
    map.insert(randomCloud(50000, rng, Eigen::Vector3f::Zero(), 10.0f));
    // Whatever the timing, the target is a complete snapshot: the old one or the new one.
    const std::size_t n = map.target()->size();
    EXPECT_TRUE(n == 50000u || n == 100000u) << n;
    map.sync();
    EXPECT_EQ(map.target()->size(), 100000u);
    EXPECT_EQ(before->size(), 50000u);  // a held snapshot is immutable
    EXPECT_FALSE(map.rebuilding());
}
}  // namespace
}  // namespace locus::test
