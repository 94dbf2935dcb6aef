// Exact-answer tests of every map type against brute force: random clouds and a real scan,
// before and after deletions (which trigger the ikd-tree's partial rebuilds).
#include <locus/maps/IncrementalKdTreeMap.h>
#include <locus/maps/MapAdapter.h>

#include "locus_test_data.h"
#include "maps_test_util.h"

namespace locus::test
{
namespace
{
class ExactSearch : public ::testing::TestWithParam<std::string>
{
};

TEST_P(ExactSearch, RandomCloudMatchesBruteForce)
{
    auto map = makeInspectableMap(exactParams(GetParam()));
    ReferenceMap ref(1e4, 1e4);
    std::mt19937 rng(7);
    for (int batch = 0; batch < 8; batch++)
    {
        const PointCloud c = randomCloud(2500, rng, Eigen::Vector3f::Zero(), 20.0f);
        map->insert(c);
        ref.insert(c);
        if (batch % 3 != 2) continue;
        map->sync();
        const auto q = randomQueries(60, rng, Eigen::Vector3f::Zero(), 22.0f);
        ASSERT_EQ(map->size(), ref.points().size());
        expectExactSearches(*map, ref.sorted(), q);
    }
}

TEST_P(ExactSearch, ExactAfterDeletionsAndReinsertion)
{
    // The ikd-tree map is built as its own type, so that its tree can be checked at the end.
    std::unique_ptr<InspectableMap> map;
    const IncrementalKdTree* ikdTree = nullptr;
    if (GetParam() == IncrementalKdTreeMap::kTypeName)
    {
        auto ikd = std::make_unique<MapAdapter<IncrementalKdTreeMap>>(exactParams(GetParam()));
        ikdTree = &ikd->map().tree();
        map = std::move(ikd);
    }
    else
        map = makeInspectableMap(exactParams(GetParam()));
    ReferenceMap ref(1e4, 1e4);
    std::mt19937 rng(11);
    const PointCloud c = randomCloud(20000, rng, Eigen::Vector3f::Zero(), 20.0f);
    map->insert(c);
    ref.insert(c);
    // Boxes (one covering a whole octant, one thin slab) and balls.
    const Eigen::AlignedBox3d boxes[] = {
        {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(25, 25, 25)},
        {Eigen::Vector3d(-30, -3, -30), Eigen::Vector3d(30, -2.5, 30)},
        {Eigen::Vector3d(-12, -12, -12), Eigen::Vector3d(-4, -4, -4)}};
    for (const auto& b : boxes)
    {
        map->removeBox(b);
        ref.removeBox(b);
    }
    map->removeRadius(Eigen::Vector3d(-10, 10, 0), 6.0);
    ref.removeRadius(Eigen::Vector3d(-10, 10, 0), 6.0);
    map->removeRadius(Eigen::Vector3d(10, -10, 5), 0.5);
    ref.removeRadius(Eigen::Vector3d(10, -10, 5), 0.5);
    map->sync();
    ASSERT_EQ(map->size(), ref.points().size());
    ASSERT_LT(ref.points().size(), 17500u);  // the deletions removed thousands of points
    auto q = randomQueries(80, rng, Eigen::Vector3f::Zero(), 22.0f);
    expectExactSearches(*map, ref.sorted(), q);

    // Re-insert into the deleted regions (the ikd-tree pushes its lazy labels down).
    const PointCloud c2 = randomCloud(6000, rng, Eigen::Vector3f(8, 8, 8), 8.0f);
    map->insert(c2);
    ref.insert(c2);
    map->removeBox({Eigen::Vector3d(5, 5, 5), Eigen::Vector3d(9, 9, 9)});
    ref.removeBox({Eigen::Vector3d(5, 5, 5), Eigen::Vector3d(9, 9, 9)});
    map->sync();
    ASSERT_EQ(map->size(), ref.points().size());
    q = randomQueries(80, rng, Eigen::Vector3f(8, 8, 8), 10.0f);
    expectExactSearches(*map, ref.sorted(), q);
    PointCloud out;
    map->exportPoints(out);
    EXPECT_EQ(sortedPoints(out), ref.sorted());

    if (ikdTree)
    {
        EXPECT_GT(ikdTree->rebuilds(), 0u) << "the deletions must trigger partial rebuilds";
        EXPECT_TRUE(ikdTree->checkInvariants());
    }
}

TEST_P(ExactSearch, RealScanMatchesBruteForce)
{
    LOCUS_REQUIRE_DATA("balm_os0_indoor/scans/000000.bin");
    const PointCloud scan = readKittiBinWithNormals(dataPath("balm_os0_indoor/scans/000000.bin"));
    ASSERT_GT(scan.size(), 60000u);
    auto map = makeInspectableMap(exactParams(GetParam()));
    ReferenceMap ref(1e4, 1e4);
    map->insert(scan);
    ref.insert(scan);
    map->sync();
    ASSERT_EQ(map->size(), scan.size());
    // Queries at scan points (many exact ties and duplicates nearby) and around them.
    std::mt19937 rng(3);
    std::vector<Eigen::Vector3f> q;
    std::uniform_int_distribution<std::size_t> pick(0, scan.size() - 1);
    std::normal_distribution<float> jitter(0.0f, 0.3f);
    for (int i = 0; i < 40; i++)
    {
        const std::size_t j = pick(rng);
        q.push_back(scan.point(j));
        q.push_back(scan.point(j) + Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng)));
    }
    const auto sorted = ref.sorted();
    expectExactSearches(*map, sorted, q);

    // Deletions around the sensor and of a wall slab, then the same checks.
    map->removeRadius(Eigen::Vector3d::Zero(), 4.0);
    ref.removeRadius(Eigen::Vector3d::Zero(), 4.0);
    map->removeBox({Eigen::Vector3d(5, -50, -10), Eigen::Vector3d(50, 0, 10)});
    ref.removeBox({Eigen::Vector3d(5, -50, -10), Eigen::Vector3d(50, 0, 10)});
    map->sync();
    ASSERT_EQ(map->size(), ref.points().size());
    expectExactSearches(*map, ref.sorted(), q);
}

INSTANTIATE_TEST_SUITE_P(AllMaps, ExactSearch,
                         ::testing::Values("double_buffered", "ikd_tree", "voxel_hash"),
                         mapTypeName);
}  // namespace
}  // namespace locus::test
