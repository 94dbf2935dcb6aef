// Memory accounting: LocalMap::memory() (sums of vector capacities and nanoflann's pool count)
// against what the allocator actually holds. Ground truth: glibc's mallinfo2() (bytes in use in
// the heap plus mmapped chunks, chunk overhead included), with one malloc arena so that the
// rebuild thread's allocations are counted too. Skipped under sanitizers (their own allocator).
#include <malloc.h>

#include "maps_test_util.h"

namespace locus::test
{
namespace
{
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// Before any thread exists: all threads share the main arena, which mallinfo2() reports.
const int kOneArena = mallopt(M_ARENA_MAX, 1);

std::size_t heapInUse()
{
    const struct mallinfo2 mi = mallinfo2();
    return mi.uordblks + mi.hblkhd;
}

class MemoryAccounting : public ::testing::TestWithParam<std::string>
{
};

TEST_P(MemoryAccounting, ReportWithinTenPercentOfAllocation)
{
    if (kSanitized) GTEST_SKIP() << "allocator replaced by a sanitizer";
    ASSERT_EQ(kOneArena, 1);
    std::mt19937 rng(17);
    // Input clouds prepared before the measurement starts.
    std::vector<PointCloud> scans;
    for (int i = 0; i < 40; i++)
        scans.push_back(randomCloud(5000, rng, Eigen::Vector3f(2.0f * i, 0, 0), 15.0f));

    LocalMapParams p;
    p.type = GetParam();
    p.windowHalfSize = 30.0;
    p.recenterDistance = 10.0;
    p.voxelLeaf = 0.1;
    const std::size_t before = heapInUse();
    auto map = makeInspectableMap(p);
    for (int i = 0; i < 40; i++)
    {
        map->updateRobotPosition(Eigen::Vector3d(2.0 * i, 0, 0));
        map->insert(scans[i]);
        if (i % 10 == 9)
        {
            map->sync();
            const double actual = double(heapInUse() - before);
            const double reported = double(map->memoryBytes());
            EXPECT_NEAR(reported / actual, 1.0, 0.10)
                << "scan " << i << ": reported " << reported << " B, allocated " << actual << " B";
            std::printf(
                "[ memory ] %s after %d scans: %zu points, reported %.2f MB, allocated %.2f MB\n",
                map->typeName(), i + 1, map->size(), reported / 1e6, actual / 1e6);
        }
    }
    ASSERT_GT(map->size(), 50000u);
}

INSTANTIATE_TEST_SUITE_P(AllMaps, MemoryAccounting,
                         ::testing::Values("double_buffered", "ikd_tree", "voxel_hash"),
                         mapTypeName);
}  // namespace
}  // namespace locus::test
