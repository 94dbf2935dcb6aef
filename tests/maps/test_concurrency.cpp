// Concurrency: the double-buffered map serves searches from other threads while one thread
// inserts, slides and deletes and the background thread rebuilds (run it under ThreadSanitizer:
// build-maps-tsan); the single-threaded maps answer concurrent const searches between
// modifications.
#include <locus/maps/DoubleBufferedMap.h>

#include <atomic>
#include <thread>

#include "maps_test_util.h"

namespace locus::test
{
namespace
{
TEST(DoubleBufferedMap, ConcurrentInsertSearchDuringBackgroundRebuilds)
{
    LocalMapParams p = exactParams("double_buffered");
    p.windowHalfSize = 15.0;
    p.recenterDistance = 5.0;
    p.deterministic = false;  // searches must never wait
    DoubleBufferedMap map(p);
    ReferenceMap ref(p.windowHalfSize, p.recenterDistance);

    std::atomic<bool> done{false};
    std::atomic<std::size_t> searches{0}, duringRebuild{0}, failures{0};
    auto reader = [&](unsigned seed)
    {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> u(-15.0f, 15.0f);
        std::vector<MapNeighbor> res;
        while (!done.load())
        {
            const bool rebuilding = map.rebuilding();
            const Eigen::Vector3d c = map.windowCenter();
            const Eigen::Vector3f q = c.cast<float>() + Eigen::Vector3f(u(rng), u(rng), u(rng));
            map.knn(q, 8, res);
            for (std::size_t j = 0; j < res.size(); j++)
            {
                const auto& m = res[j];
                const bool ok = m.normal == normalOf(m.point.x(), m.point.y(), m.point.z()) &&
                                m.dist2 == dist2(q, {m.point.x(), m.point.y(), m.point.z()}) &&
                                (j == 0 || res[j - 1].dist2 <= m.dist2);
                if (!ok) failures++;
            }
            auto t = map.target();
            std::uint32_t idx;
            float d2;
            if (t->nearest(q.data(), 4.0f, idx, d2))
            {
                const Eigen::Vector3f pt = t->point(idx).cast<float>();
                if (t->normal(idx).cast<float>() != normalOf(pt.x(), pt.y(), pt.z())) failures++;
            }
            searches++;
            if (rebuilding) duringRebuild++;
        }
    };
    std::thread r1(reader, 1u), r2(reader, 2u);

    std::mt19937 rng(21);
    for (int step = 0; step < 120; step++)
    {
        const Eigen::Vector3d robot(0.6 * step, 2.0 * std::sin(0.1 * step), 0);
        map.updateRobotPosition(robot);
        ref.update(robot);
        const PointCloud c = randomCloud(1500, rng, robot.cast<float>(), 18.0f);
        map.insert(c);
        ref.insert(c);
        if (step % 10 == 5)
        {
            const Eigen::AlignedBox3d b(robot - Eigen::Vector3d(2, 2, 2),
                                        robot + Eigen::Vector3d(2, 2, 2));
            map.removeBox(b);
            ref.removeBox(b);
            map.removeRadius(robot + Eigen::Vector3d(5, 0, 0), 1.5);
            ref.removeRadius(robot + Eigen::Vector3d(5, 0, 0), 1.5);
        }
        if (step % 30 == 29) map.sync();  // vary the interleaving
    }
    map.sync();
    done = true;
    r1.join();
    r2.join();

    EXPECT_EQ(failures.load(), 0u);
    EXPECT_GT(searches.load(), 0u);
    EXPECT_GE(map.rebuilds(), 4u);  // at least one per sync() group
    EXPECT_GT(duringRebuild.load(), 0u);
    // After all that, the map holds exactly the reference set.
    PointCloud out;
    map.exportPoints(out);
    EXPECT_EQ(sortedPoints(out), ref.sorted());
    std::printf("[ concurrency ] %zu searches, %zu started while a rebuild ran, %zu rebuilds\n",
                searches.load(), duringRebuild.load(), map.rebuilds());
}

class ConcurrentReaders : public ::testing::TestWithParam<std::string>
{
};

TEST_P(ConcurrentReaders, ConstSearchesBetweenModificationsAreThreadSafe)
{
    LocalMapParams p = exactParams(GetParam());
    p.windowHalfSize = 12.0;
    p.recenterDistance = 4.0;
    auto map = makeInspectableMap(p);
    ReferenceMap ref(p.windowHalfSize, p.recenterDistance);
    std::mt19937 rng(31);
    for (int step = 0; step < 6; step++)
    {
        const Eigen::Vector3d robot(3.0 * step, 0, 0);
        map->updateRobotPosition(robot);
        ref.update(robot);
        const PointCloud c = randomCloud(3000, rng, robot.cast<float>(), 12.0f);
        map->insert(c);
        ref.insert(c);
        map->removeRadius(robot, 2.0);
        ref.removeRadius(robot, 2.0);
        map->sync();
        const auto sorted = ref.sorted();
        const auto target = map->target();
        std::atomic<std::size_t> bad{0};
        auto reader = [&](unsigned seed)
        {
            std::mt19937 r(seed);
            const auto qs = randomQueries(150, r, robot.cast<float>(), 12.0f);
            std::vector<MapNeighbor> res;
            for (const auto& q : qs)
            {
                map->knn(q, 5, res);
                const auto expect = bruteKnn(sorted, q, 5);
                for (std::size_t j = 0; j < res.size(); j++) bad += res[j].dist2 != expect[j];
                map->radiusSearch(q, 1.0f, res);
                bad += res.size() != bruteRadius(sorted, q, 1.0f).size();
                std::uint32_t idx;
                float d2;
                if (target->nearest(q.data(), 1.0f, idx, d2)) bad += d2 != expect[0];
            }
        };
        std::thread a(reader, 100u + step), b(reader, 200u + step), c3(reader, 300u + step);
        a.join();
        b.join();
        c3.join();
        ASSERT_EQ(bad.load(), 0u) << "step " << step;
    }
}

INSTANTIATE_TEST_SUITE_P(AllMaps, ConcurrentReaders,
                         ::testing::Values("double_buffered", "ikd_tree", "voxel_hash"),
                         mapTypeName);
}  // namespace
}  // namespace locus::test
