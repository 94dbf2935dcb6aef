// Incremental k-d tree internals: invariants through insertions, lazy deletions and partial
// rebuilds; balance under adversarial (sorted) insertion; on-tree downsampling.
#include <locus/common/Error.h>
#include <locus/maps/IncrementalKdTree.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "maps_test_util.h"

namespace locus::test
{
namespace
{
void insertCloud(IncrementalKdTree& t, const PointCloud& c)
{
    for (std::size_t i = 0; i < c.size(); i++)
    {
        const float p[3] = {c.x[i], c.y[i], c.z[i]};
        const float n[3] = {c.nx[i], c.ny[i], c.nz[i]};
        t.insert(p, n);
    }
}

TEST(IncrementalKdTree, InvariantsHoldThroughInsertDeleteRebuild)
{
    IncrementalKdTree t({});
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-20, 20);
    std::size_t expected = 0;
    PointCloud all;
    for (int round = 0; round < 30; round++)
    {
        const PointCloud c = randomCloud(500, rng, Eigen::Vector3f::Zero(), 20.0f);
        insertCloud(t, c);
        expected += c.size();
        for (std::size_t i = 0; i < c.size(); i++) addPoint(all, c.x[i], c.y[i], c.z[i]);
        ASSERT_TRUE(t.checkInvariants()) << "after insert, round " << round;
        const Eigen::Vector3d a(u(rng), u(rng), u(rng));
        const Eigen::AlignedBox3d box(a, a + Eigen::Vector3d(8, 8, 8));
        std::size_t inBox = 0;
        PointCloud keep;
        for (std::size_t i = 0; i < all.size(); i++)
            if (pointInBox(all.x[i], all.y[i], all.z[i], box))
                inBox++;
            else
                addPoint(keep, all.x[i], all.y[i], all.z[i]);
        all = keep;
        ASSERT_EQ(t.removeBox(box), inBox);
        expected -= inBox;
        ASSERT_EQ(t.size(), expected);
        ASSERT_TRUE(t.checkInvariants()) << "after delete, round " << round;
    }
    EXPECT_GT(t.rebuilds(), 0u);
    // Deleted nodes are reclaimed: at most deleteRatio of the nodes (plus small subtrees) are dead.
    EXPECT_LT(double(t.nodeCount() - t.size()), 0.5 * double(t.nodeCount()) + 50);
}

TEST(IncrementalKdTree, SortedInsertionStaysBalanced)
{
    // Inserting along a line is the worst case of a plain k-d tree (height = n); the alpha-balance
    // criterion keeps the height logarithmic.
    IncrementalKdTree t({});
    const float n[3] = {0, 0, 1};
    const int N = 20000;
    for (int i = 0; i < N; i++)
    {
        const float p[3] = {0.01f * i, 0.0f, 0.0f};
        t.insert(p, n);
    }
    EXPECT_EQ(t.size(), std::size_t(N));
    EXPECT_TRUE(t.checkInvariants());
    EXPECT_GT(t.rebuilds(), 10u);
    // log_{1/0.6}(20000) = 19.4, plus the unchecked subtrees of < 10 nodes.
    EXPECT_LE(t.height(), 32);
    std::vector<MapNeighbor> res;
    const float q[3] = {50.004f, 0, 0};
    ASSERT_EQ(t.knn(q, 2, res), 2u);
    EXPECT_EQ(res[0].point.x(), 0.01f * 5000);
}

TEST(IncrementalKdTree, WholeTreeDeletionAndReuseOfSlots)
{
    IncrementalKdTree t({});
    std::mt19937 rng(2);
    const PointCloud c = randomCloud(5000, rng, Eigen::Vector3f::Zero(), 5.0f);
    insertCloud(t, c);
    EXPECT_EQ(t.removeBox({Eigen::Vector3d::Constant(-6), Eigen::Vector3d::Constant(6)}), 5000u);
    EXPECT_EQ(t.size(), 0u);
    EXPECT_EQ(t.nodeCount(), 0u);  // the dead tree was freed
    const std::size_t bytes = t.memory().total();
    insertCloud(t, c);  // slots reused: no growth
    EXPECT_EQ(t.memory().total(), bytes);
    EXPECT_EQ(t.size(), 5000u);
    EXPECT_TRUE(t.checkInvariants());
    // An outside crop keeps exactly the box.
    const Eigen::AlignedBox3d keep(Eigen::Vector3d(-1, -2, -3), Eigen::Vector3d(2, 2, 2));
    std::size_t inside = 0;
    for (std::size_t i = 0; i < c.size(); i++) inside += pointInBox(c.x[i], c.y[i], c.z[i], keep);
    EXPECT_EQ(t.removeOutside(keep), 5000u - inside);
    EXPECT_EQ(t.size(), inside);
    EXPECT_TRUE(t.checkInvariants());
}

TEST(IncrementalKdTree, OnTreeDownsamplingKeepsPointNearestVoxelCentre)
{
    IncrementalKdTree::Params prm;
    prm.downsampleLeaf = 0.5;
    IncrementalKdTree t(prm);
    std::mt19937 rng(9);
    const PointCloud c = randomCloud(20000, rng, Eigen::Vector3f(0.3f, -0.2f, 0.1f), 3.0f);
    insertCloud(t, c);
    // Expected: per voxel, the first inserted point among those nearest the voxel centre.
    std::map<std::tuple<long, long, long>, std::pair<double, std::size_t>> best;
    for (std::size_t i = 0; i < c.size(); i++)
    {
        const double v = 0.5;
        const long kx = long(std::floor(double(c.x[i]) / v)),
                   ky = long(std::floor(double(c.y[i]) / v)),
                   kz = long(std::floor(double(c.z[i]) / v));
        const double dx = c.x[i] - (kx + 0.5) * v, dy = c.y[i] - (ky + 0.5) * v,
                     dz = c.z[i] - (kz + 0.5) * v;
        const double d = dx * dx + dy * dy + dz * dz;
        auto it = best.find({kx, ky, kz});
        if (it == best.end() || d < it->second.first) best[{kx, ky, kz}] = {d, i};
    }
    std::vector<P3> expect;
    for (const auto& [k, v] : best) expect.push_back({c.x[v.second], c.y[v.second], c.z[v.second]});
    std::sort(expect.begin(), expect.end());
    PointCloud out;
    t.exportPoints(out);
    EXPECT_EQ(sortedPoints(out), expect);
    EXPECT_TRUE(t.checkInvariants());
}

/// The same operations on a tree that rebuilds everything on the calling thread and on one that
/// hands subtrees of >= 150 live points to the worker (settled every few rounds, as the map
/// settles at its next modification): same live set, the same exact answers before and after
/// each settle, and the invariants hold throughout.
TEST(IncrementalKdTreeThread, BackgroundRebuildsKeepTheLiveSetAndTheAnswers)
{
    IncrementalKdTree::Params sp;
    sp.downsampleLeaf = 0.3;
    IncrementalKdTree::Params bp = sp;
    bp.backgroundRebuildSize = 150;
    IncrementalKdTree sync(sp), bg(bp);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-15, 15);
    const auto sameAnswers = [&](const char* when, int round)
    {
        ASSERT_EQ(sync.size(), bg.size()) << when << ", round " << round;
        ASSERT_TRUE(bg.checkInvariants()) << when << ", round " << round;
        std::vector<MapNeighbor> a, b;
        for (int q = 0; q < 200; q++)
        {
            const float p[3] = {u(rng), u(rng), u(rng)};
            std::uint32_t ia = 0, ib = 0;
            float da = 0, db = 0;
            const bool fa = sync.nearest(p, 4.0f, ia, da), fb = bg.nearest(p, 4.0f, ib, db);
            ASSERT_EQ(fa, fb) << when << ", round " << round;
            if (fa)
            {
                ASSERT_EQ(da, db) << when << ", round " << round;
                for (int k = 0; k < 3; k++)
                {
                    ASSERT_EQ(sync.point(ia)[k], bg.point(ib)[k]);
                    ASSERT_EQ(sync.normal(ia)[k], bg.normal(ib)[k]);
                }
            }
            sync.knn(p, 5, a);
            bg.knn(p, 5, b);
            ASSERT_EQ(a.size(), b.size());
            for (std::size_t k = 0; k < a.size(); k++) ASSERT_EQ(a[k].dist2, b[k].dist2);
        }
    };
    bool sawPending = false;
    for (int round = 0; round < 40; round++)
    {
        // Sorted runs (a scan's order) unbalance the tree; the sliding box deletes a slab.
        PointCloud c = randomCloud(400, rng, Eigen::Vector3f(0.5f * float(round), 0, 0), 10.0f);
        std::vector<std::size_t> order(c.size());
        for (std::size_t i = 0; i < order.size(); i++) order[i] = i;
        std::sort(order.begin(), order.end(),
                  [&](std::size_t l, std::size_t r) { return c.x[l] < c.x[r]; });
        for (const std::size_t i : order)
        {
            const float p[3] = {c.x[i], c.y[i], c.z[i]};
            const float n[3] = {c.nx[i], c.ny[i], c.nz[i]};
            ASSERT_EQ(sync.insert(p, n, 0.01f), bg.insert(p, n, 0.01f));
        }
        sawPending = sawPending || bg.rebuildPending();
        const Eigen::Vector3d lo(0.5 * round - 8, -30, -30);
        ASSERT_EQ(sync.removeOutside(Eigen::AlignedBox3d(lo, lo + Eigen::Vector3d(40, 60, 60))),
                  bg.removeOutside(Eigen::AlignedBox3d(lo, lo + Eigen::Vector3d(40, 60, 60))));
        const Eigen::Vector3d ball(u(rng), u(rng), u(rng));
        ASSERT_EQ(sync.removeBall(ball, 3.0), bg.removeBall(ball, 3.0));
        sameAnswers("before settle", round);
        if (round % 3 == 2)
        {
            bg.settle();  // (the points carried over may start new ones)
            sameAnswers("after settle", round);
        }
    }
    bg.settle();
    sameAnswers("at the end", 40);
    EXPECT_TRUE(sawPending);
    EXPECT_GT(bg.backgroundRebuilds(), 0u);
    // The same live points and normals (tilts included).
    PointCloud ea, eb;
    sync.exportPoints(ea);
    bg.exportPoints(eb);
    ASSERT_EQ(ea.size(), eb.size());
    ASSERT_TRUE(eb.hasTilt());
    const auto key = [](const PointCloud& c)
    {
        std::vector<std::tuple<float, float, float, float, float>> k;
        for (std::size_t i = 0; i < c.size(); i++)
            k.emplace_back(c.x[i], c.y[i], c.z[i], c.nx[i], c.tilt[i]);
        std::sort(k.begin(), k.end());
        return k;
    };
    EXPECT_EQ(key(ea), key(eb));
}

TEST(IncrementalKdTreeThread, ClearAndDestructionWithARebuildUnderWay)
{
    IncrementalKdTree::Params bp;
    bp.backgroundRebuildSize = 50;
    std::mt19937 rng(3);
    for (int pass = 0; pass < 2; pass++)
    {
        IncrementalKdTree t(bp);
        PointCloud c = randomCloud(3000, rng, Eigen::Vector3f::Zero(), 10.0f);
        std::sort(c.x.begin(), c.x.end());  // sorted: rebuilds, some on the worker
        insertCloud(t, c);
        ASSERT_TRUE(t.rebuildPending());
        if (pass == 0)
        {
            t.clear();  // waits for the worker, drops its copies
            EXPECT_EQ(t.size(), 0u);
            EXPECT_FALSE(t.rebuildPending());
            insertCloud(t, c);
            t.settle();
            EXPECT_EQ(t.size(), c.size());
            EXPECT_TRUE(t.checkInvariants());
        }
        // pass 1: destroyed with the worker possibly still balancing (joined, no leak: ASan)
    }
}

TEST(IncrementalKdTree, RejectsInvalidParameters)
{
    IncrementalKdTree::Params p;
    p.deleteRatio = 1.0;
    EXPECT_THROW(IncrementalKdTree{p}, Error);
    p = {};
    p.balanceRatio = 0.4;
    EXPECT_THROW(IncrementalKdTree{p}, Error);
}
}  // namespace
}  // namespace locus::test
