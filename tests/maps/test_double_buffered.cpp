// Double-buffered map specifics: de-duplication semantics (first point per voxel, as the
// original's octree map), replay of points inserted during a rebuild, real-time mode.
#include <locus/maps/DoubleBufferedMap.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <thread>

#include "maps_test_util.h"

namespace locus::test
{
namespace
{
/// One point with a normal, far from the others: inserting it makes the map rebuild, which
/// serves the normals refined after the previous rebuild. inPlane: at z = 0 with a normal in the
/// x-y plane, as a 2D laser's map point.
PointCloud farPoint(bool inPlane = false)
{
    PointCloud c;
    c.push_back(500.0f, 500.0f, inPlane ? 0.0f : 500.0f);
    c.nx = {inPlane ? 1.0f : 0.0f};
    c.ny = {0.0f};
    c.nz = {inPlane ? 0.0f : 1.0f};
    c.tilt = {1e-4f};
    return c;
}

/// A lidar ring on the floor z = 0 (a line of 30 points along x at y = 0.05) whose normals are
/// tilted by 10 deg about y with an unknown tilt (1 rad^2).
PointCloud tiltedRing()
{
    const float s10 = float(std::sin(10 * M_PI / 180)), c10 = float(std::cos(10 * M_PI / 180));
    PointCloud ring;
    for (int i = 0; i < 30; i++)
    {
        ring.push_back(0.1f * float(i) + 0.05f, 0.05f, 0.0f);
        ring.nx.push_back(s10);
        ring.ny.push_back(0.0f);
        ring.nz.push_back(c10);
        ring.tilt.push_back(1.0f);
    }
    return ring;
}

/// The floor around that ring: a 0.1 m grid of 40 x 10 points with exact normals, the ring's row
/// left out.
PointCloud floorAroundRing()
{
    PointCloud floor;
    for (int i = 0; i < 40; i++)
        for (int j = -5; j <= 5; j++)
        {
            if (j == 0) continue;  // the ring's row
            floor.push_back(0.1f * float(i), 0.1f * float(j), 0.0f);
            floor.nx.push_back(0.0f);
            floor.ny.push_back(0.0f);
            floor.nz.push_back(1.0f);
            floor.tilt.push_back(1e-4f);
        }
    return floor;
}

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

/// After `map` holds the ring: inserts the floor around it, then the far point, which serves the
/// refine made after the floor's rebuild; returns the map's points then.
PointCloud servedAfterFloor(DoubleBufferedMap& map, const PointCloud& floor)
{
    map.insert(floor);
    map.sync();
    map.insert(farPoint());
    PointCloud out;
    map.exportPoints(out);
    return out;
}

TEST(DoubleBufferedMap, RefineNormalsReestimatesThemFromTheMapsOwnNeighbourhoods)
{
    // A first scan sees the floor z = 0 only as one ring (a line of points: no normal of its
    // own, carried as tilted by 10 deg with an unknown tilt); a later scan fills the floor
    // around it. With refineNormalsK the ring's points get the floor's normal from the map;
    // without, they keep what they came with. The later scan's own (correct) normals stay.
    const float s10 = float(std::sin(10 * M_PI / 180));
    const PointCloud ring = tiltedRing(), floor = floorAroundRing();
    for (const int k : {0, 20})
    {
        LocalMapParams p = exactParams("double_buffered");
        p.refineNormalsK = k;
        DoubleBufferedMap map(p);
        map.insert(ring);
        map.sync();
        PointCloud first;
        map.exportPoints(first);
        ASSERT_EQ(first.size(), ring.size());
        for (std::size_t i = 0; i < first.size(); i++)  // a line: nothing to refine yet
            EXPECT_EQ(first.nx[i], s10) << k;
        map.insert(floor);
        PointCloud served;
        map.exportPoints(served);  // the refine after this rebuild is served by the next one
        for (std::size_t i = 0; i < served.size(); i++)
        {
            if (std::abs(served.y[i] - 0.05f) < 1e-6f)
            {
                EXPECT_EQ(served.nx[i], s10) << k << " " << i;
            }
        }
        map.insert(farPoint());
        PointCloud out;
        map.exportPoints(out);
        ASSERT_EQ(out.size(), ring.size() + floor.size() + 1);
        ASSERT_TRUE(out.hasTilt());
        std::size_t ringPoints = 0;
        for (std::size_t i = 0; i + 1 < out.size(); i++)  // the far point is last (no voxels)
        {
            const bool onRing = std::abs(out.y[i] - 0.05f) < 1e-6f;
            ringPoints += onRing;
            if (onRing && k == 0)
            {
                EXPECT_EQ(out.nx[i], s10);
                EXPECT_EQ(out.tilt[i], 1.0f);
            }
            else
            {
                EXPECT_NEAR(out.nx[i], 0.0f, 1e-6) << k << " " << i;
                EXPECT_NEAR(out.nz[i], 1.0f, 1e-6) << k << " " << i;
            }
            if (onRing && k > 0)
            {
                EXPECT_LT(out.tilt[i], 1e-6f);
            }
        }
        EXPECT_EQ(ringPoints, ring.size());
    }
}

TEST(DoubleBufferedMap, RefineNormalsWithRadiiReplacesOnlyWiderNeighbourhoods)
{
    // The ring of the test above, now with the radius of the neighbourhood each normal came from
    // (PointCloud::support): 5 m (a sparse far view) is replaced by the floor's normal from the
    // map's k = 20 neighbourhood (< 0.3 m); 0.05 m (denser data than the map holds) is kept. The
    // radii travel into the map's snapshot; the floor's points, inserted without radii (+inf,
    // unknown), all get the radius of the map neighbourhood that refined them (< 0.45 m).
    const float s10 = float(std::sin(10 * M_PI / 180));
    const PointCloud floor = floorAroundRing();
    for (const float radius : {5.0f, 0.05f})
    {
        PointCloud ring = tiltedRing();
        ring.support.assign(ring.size(), radius);
        LocalMapParams p = exactParams("double_buffered");
        p.refineNormalsK = 20;
        DoubleBufferedMap map(p);
        map.insert(ring);
        map.sync();
        PointCloud first;
        map.exportPoints(first);
        ASSERT_TRUE(first.hasSupport());
        EXPECT_EQ(first.support, ring.support);  // a line: nothing refined yet
        const PointCloud out = servedAfterFloor(map, floor);
        ASSERT_EQ(out.size(), ring.size() + floor.size() + 1);
        ASSERT_TRUE(out.hasSupport());
        EXPECT_TRUE(std::isinf(out.support.back()));  // the far point came without a radius
        std::size_t ringPoints = 0;
        for (std::size_t i = 0; i + 1 < out.size(); i++)
        {
            const bool onRing = std::abs(out.y[i] - 0.05f) < 1e-6f;
            ringPoints += onRing;
            if (!onRing)
            {
                EXPECT_LT(out.support[i], 0.45f) << i;  // 20 nearest on a 0.1 m grid's corner
                continue;
            }
            if (radius > 1.0f)
            {
                EXPECT_NEAR(out.nz[i], 1.0f, 1e-6) << i;
                EXPECT_LT(out.support[i], 0.3f) << i;
            }
            else
            {
                EXPECT_EQ(out.nx[i], s10) << i;
                EXPECT_EQ(out.support[i], radius) << i;
            }
        }
        EXPECT_EQ(ringPoints, ring.size());
    }
}

TEST(DoubleBufferedMap, RefineBudgetReestimatesTheWidestNeighbourhoodsFirst)
{
    // The ring of the tests above: its first 15 points came from a 5 m neighbourhood, the other
    // 15 from a 1 m one; the floor (400 added points, map neighbourhoods < 0.3 m) refines all 30
    // without a budget. A budget of 14.5 / 400 per added point (15 estimates) re-estimates
    // exactly the 15 widest; the others keep their normals and radii.
    const float s10 = float(std::sin(10 * M_PI / 180));
    const PointCloud floor = floorAroundRing();
    PointCloud ring = tiltedRing();
    ring.support.resize(ring.size());
    for (std::size_t i = 0; i < ring.size(); i++) ring.support[i] = i < 15 ? 5.0f : 1.0f;
    for (const double budget : {0.0, 14.5 / 400.0})
    {
        LocalMapParams p = exactParams("double_buffered");
        p.refineNormalsK = 20;
        p.refineBudget = budget;
        DoubleBufferedMap map(p);
        map.insert(ring);
        map.sync();
        const PointCloud out = servedAfterFloor(map, floor);
        ASSERT_EQ(out.size(), ring.size() + floor.size() + 1);
        std::size_t wide = 0, narrow = 0, refined = 0;
        for (std::size_t i = 0; i + 1 < out.size(); i++)
        {
            if (std::abs(out.y[i] - 0.05f) > 1e-6f) continue;
            const bool fromWide = out.x[i] < 0.1f * 15;  // the ring's x: 0.05 + 0.1 i
            wide += fromWide;
            narrow += !fromWide;
            const bool changed = out.nx[i] != s10;
            refined += changed;
            if (changed)
            {
                EXPECT_NEAR(out.nz[i], 1.0f, 1e-6) << budget << " " << i;
                EXPECT_LT(out.support[i], 0.3f) << budget << " " << i;
            }
            else
            {
                EXPECT_EQ(out.support[i], 1.0f) << budget << " " << i;  // only narrow ones wait
            }
            if (budget == 0.0 || fromWide)
            {
                EXPECT_TRUE(changed) << budget << " " << i;
            }
            else
            {
                EXPECT_FALSE(changed) << budget << " " << i;
            }
        }
        EXPECT_EQ(wide, 15u);
        EXPECT_EQ(narrow, 15u);
        EXPECT_EQ(refined, budget == 0.0 ? 30u : 15u);
    }
}

TEST(DoubleBufferedMap, RefineNormalsOfA2DLaserMapStayInThePlane)
{
    // A 2D laser's map: a circular wall of radius 1 m in z = 0, every normal in the x-y plane.
    // The first scan's points carry normals turned 10 deg from the radial direction (from a 5 m
    // wide neighbourhood); a second scan fills the gaps. Refined, they get the radial normal of
    // the 2D PCA, n_z exactly 0: the 3D PCA of points in one plane would give (0, 0, +-1).
    const double turn = 10 * M_PI / 180;
    PointCloud first, second;
    for (int i = 0; i < 200; i++)
    {
        const double a = 2 * M_PI * i / 200;
        PointCloud& c = i % 2 == 0 ? first : second;
        c.push_back(float(std::cos(a)), float(std::sin(a)), 0.0f);
        const double na = i % 2 == 0 ? a + turn : a;  // outward normals (viewpoint outside)
        c.nx.push_back(float(std::cos(na)));
        c.ny.push_back(float(std::sin(na)));
        c.nz.push_back(0.0f);
        c.tilt.push_back(i % 2 == 0 ? 1.0f : 1e-4f);
        c.support.push_back(i % 2 == 0 ? 5.0f : 0.5f);
    }
    LocalMapParams p = exactParams("double_buffered");
    p.refineNormalsK = 20;
    DoubleBufferedMap map(p);
    map.insert(first);
    map.sync();
    map.insert(second);
    map.sync();
    map.insert(farPoint(true));  // serves the refine made after the second rebuild
    PointCloud out;
    map.exportPoints(out);
    ASSERT_EQ(out.size(), 201u);
    for (std::size_t i = 0; i < first.size(); i++)  // the first scan's points come first
    {
        EXPECT_EQ(out.nz[i], 0.0f) << i;
        const double radial = std::atan2(double(out.y[i]), double(out.x[i]));
        const double normal = std::atan2(double(out.ny[i]), double(out.nx[i]));
        // Within half a point spacing (pi / 200): 20 neighbours are not symmetric about the point.
        EXPECT_NEAR(std::remainder(normal - radial, 2 * M_PI), 0.0, 0.017) << i;
        EXPECT_LT(out.support[i], 5.0f) << i;
    }
}

/// The sizes target() serves at calls 1..calls, with clouds of 10, 20, 30, .. points inserted
/// before call 1 (insert()) and after each call (insertLaggable(), but insert() after the calls
/// in `urgent`); `jitter`: a random pause (0-3 ms) around each call, so the worker is sometimes
/// done and sometimes not.
std::vector<std::size_t> servedSizes(const LocalMapParams& p, int calls, bool jitter,
                                     const std::set<int>& urgent = {})
{
    DoubleBufferedMap map(p);
    std::mt19937 rng(17);
    std::uniform_int_distribution<int> pause(0, 3000);
    std::vector<std::size_t> sizes;
    for (int t = 0; t <= calls; t++)
    {
        if (t > 0)
        {
            if (jitter) std::this_thread::sleep_for(std::chrono::microseconds(pause(rng)));
            sizes.push_back(map.target()->size());
        }
        const PointCloud c =
            randomCloud(std::size_t(10 * (t + 1)), rng, Eigen::Vector3f::Zero(), 5.0f);
        if (t == 0 || urgent.count(t))
            map.insert(c);
        else
            map.insertLaggable(c);
        if (jitter) std::this_thread::sleep_for(std::chrono::microseconds(pause(rng)));
    }
    return sizes;
}

TEST(DoubleBufferedMap, DeterministicLagServesTheMapOfLagCallsBefore)
{
    LocalMapParams p = exactParams("double_buffered");
    ASSERT_TRUE(p.deterministic);
    const int calls = 8;
    for (const int lag : {0, 1, 3})
    {
        p.deterministicLag = lag;
        // Call t sees the clouds inserted before call max(1, t - lag): clouds 0 .. that - 1.
        std::vector<std::size_t> expect;
        for (int t = 1; t <= calls; t++)
        {
            const int before = std::max(1, t - lag);
            expect.push_back(std::size_t(5 * before * (before + 1)));  // 10 + 20 + .. + 10 before
        }
        EXPECT_EQ(servedSizes(p, calls, false), expect) << "lag " << lag;
        EXPECT_EQ(servedSizes(p, calls, true), expect) << "lag " << lag << ", jittered";
    }
    // An insert() after call 4 is served from call 5 on, with everything inserted before it.
    p.deterministicLag = 3;
    const std::vector<std::size_t> expect{10, 10, 10, 10, 150, 150, 150, 150};
    EXPECT_EQ(servedSizes(p, calls, false, {4}), expect);
    EXPECT_EQ(servedSizes(p, calls, true, {4}), expect);
}

TEST(DoubleBufferedMap, DeterministicLagNeverServesAnOlderMapThanSyncDid)
{
    LocalMapParams p = exactParams("double_buffered");
    p.deterministicLag = 2;
    DoubleBufferedMap map(p);
    std::mt19937 rng(19);
    map.insert(randomCloud(100, rng, Eigen::Vector3f::Zero(), 5.0f));
    EXPECT_EQ(map.target()->size(), 100u);
    map.insertLaggable(randomCloud(100, rng, Eigen::Vector3f::Zero(), 5.0f));
    EXPECT_EQ(map.target()->size(), 100u);  // lagged
    map.sync();
    EXPECT_EQ(map.target()->size(), 200u);  // sync() made everything visible
    PointCloud out;
    map.exportPoints(out);
    EXPECT_EQ(out.size(), 200u);
}

TEST(DoubleBufferedMap, AWindowRecentreIsAppliedWithTheNextBatch)
{
    LocalMapParams p = exactParams("double_buffered");
    p.windowHalfSize = 10.0;
    p.recenterDistance = 5.0;
    DoubleBufferedMap map(p);
    map.updateRobotPosition(Eigen::Vector3d::Zero());
    PointCloud c;
    addPoint(c, -9.5f, 0, 0);  // outside the window centred at x = 5.5
    addPoint(c, 9.5f, 0, 0);
    map.insert(c);
    EXPECT_EQ(map.target()->size(), 2u);
    const std::size_t rebuilds = map.rebuilds();
    map.updateRobotPosition(Eigen::Vector3d(5.5, 0, 0));  // re-centred: no rebuild of its own
    EXPECT_EQ(map.target()->size(), 2u);
    EXPECT_EQ(map.rebuilds(), rebuilds);
    PointCloud next;
    addPoint(next, 12.0f, 0, 0);  // inside the new window only
    map.insert(next);
    const auto t = map.target();
    ASSERT_EQ(t->size(), 2u);  // the crop came with the insert: 9.5 and 12
    std::vector<double> xs{t->point(0).x(), t->point(1).x()};
    std::sort(xs.begin(), xs.end());
    EXPECT_EQ(xs, (std::vector<double>{9.5, 12.0}));
    EXPECT_EQ(map.rebuilds(), rebuilds + 1);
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
