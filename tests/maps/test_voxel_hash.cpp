// Voxel hash map: the KISS-ICP insertion rule (N points per voxel, minimum spacing) against a
// sequential model, exact k-NN when neighbours lie beyond the adjacent voxels, voxel removal.
#include <locus/maps/VoxelHashMap.h>

#include <cmath>
#include <map>
#include <set>

#include "maps_test_util.h"

namespace locus::test
{
namespace
{
TEST(VoxelHashMap, InsertionRuleMatchesSequentialModel)
{
    LocalMapParams p = exactParams("voxel_hash");
    p.voxelSize = 1.0;
    p.voxelMaxPoints = 5;
    p.voxelLeaf = 0.2;
    VoxelHashMap map(p);
    std::mt19937 rng(4);
    std::map<std::tuple<int, int, int>, std::vector<P3>> model;
    std::vector<P3> expect;
    for (int batch = 0; batch < 5; batch++)
    {
        const PointCloud c = randomCloud(3000, rng, Eigen::Vector3f(0.5f, 0.5f, 0.5f), 6.0f);
        map.insert(c);
        for (std::size_t i = 0; i < c.size(); i++)
        {
            const std::tuple<int, int, int> k{int(std::floor(c.x[i])), int(std::floor(c.y[i])),
                                              int(std::floor(c.z[i]))};
            auto& v = model[k];
            if (v.size() >= 5) continue;
            const Eigen::Vector3f q = c.point(i);
            bool near = false;
            for (const auto& e : v) near = near || dist2(q, e) < 0.2f * 0.2f;
            if (near) continue;
            v.push_back({c.x[i], c.y[i], c.z[i]});
            expect.push_back(v.back());
        }
    }
    std::sort(expect.begin(), expect.end());
    PointCloud out;
    map.exportPoints(out);
    EXPECT_EQ(sortedPoints(out), expect);
    EXPECT_EQ(map.size(), expect.size());
    EXPECT_EQ(map.voxelCount(), model.size());
    // Full voxels exist (the cap is active) and the rest of the searches see exactly this set.
    std::size_t full = 0;
    for (const auto& [k, v] : model) full += v.size() == 5;
    EXPECT_GT(full, 100u);
    auto q = randomQueries(50, rng, Eigen::Vector3f::Zero(), 7.0f);
    expectExactSearches(map, expect, q);
}

TEST(VoxelHashMap, KnnIsExactBeyondTheAdjacentVoxels)
{
    // Tiny voxels and a sparse cloud: most k-NN answers lie many shells away, and far queries
    // fall back to the full scan.
    LocalMapParams p = exactParams("voxel_hash");
    p.voxelSize = 0.1;
    VoxelHashMap map(p);
    std::mt19937 rng(8);
    const PointCloud c = randomCloud(3000, rng, Eigen::Vector3f::Zero(), 10.0f);
    map.insert(c);
    const auto sorted = sortedPoints(c);
    std::vector<MapNeighbor> res;
    auto q = randomQueries(100, rng, Eigen::Vector3f::Zero(), 12.0f);
    q.push_back(Eigen::Vector3f(200, -300, 50));  // far away from everything
    for (const auto& qq : q)
    {
        map.knn(qq, 10, res);
        const auto expect = bruteKnn(sorted, qq, 10);
        ASSERT_EQ(res.size(), 10u);
        expectWellFormed(res, qq, sorted, "knn");
        for (std::size_t j = 0; j < res.size(); j++) ASSERT_EQ(res[j].dist2, expect[j]);
        // The 10th neighbour is typically farther than one voxel (the KISS-ICP 27-voxel search
        // would miss it).
    }
    map.knn(Eigen::Vector3f::Zero(), 10, res);
    EXPECT_GT(res.back().dist2, 0.1f * 0.1f);
    // k larger than the map: everything, sorted.
    EXPECT_EQ(map.knn(Eigen::Vector3f::Zero(), 5000, res), 3000u);
}

TEST(VoxelHashMap, RemovalErasesEmptyVoxelsAndReusesStorage)
{
    LocalMapParams p = exactParams("voxel_hash");
    p.voxelSize = 1.0;
    VoxelHashMap map(p);
    std::mt19937 rng(6);
    const PointCloud c = randomCloud(20000, rng, Eigen::Vector3f::Zero(), 10.0f);
    map.insert(c);
    std::set<std::tuple<int, int, int>> cells;
    for (std::size_t i = 0; i < c.size(); i++)
        cells.insert({int(std::floor(c.x[i])), int(std::floor(c.y[i])), int(std::floor(c.z[i]))});
    const std::size_t voxels = map.voxelCount();
    EXPECT_EQ(voxels, cells.size());
    map.removeBox({Eigen::Vector3d::Constant(-10.5), Eigen::Vector3d::Constant(10.5)});
    EXPECT_EQ(map.size(), 0u);
    EXPECT_EQ(map.voxelCount(), 0u);
    const std::size_t bytes = map.memory().total();
    map.insert(c);
    EXPECT_EQ(map.memory().total(), bytes);  // pool and table reused
    EXPECT_EQ(map.voxelCount(), voxels);
    // A ball removal leaves exactly the points outside it.
    map.removeRadius(Eigen::Vector3d(1, 2, 3), 4.5);
    std::size_t outside = 0;
    for (std::size_t i = 0; i < c.size(); i++)
        outside += !pointInBall(c.x[i], c.y[i], c.z[i], Eigen::Vector3d(1, 2, 3), 4.5 * 4.5);
    EXPECT_EQ(map.size(), outside);
}
}  // namespace
}  // namespace locus::test
