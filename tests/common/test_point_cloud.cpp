#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/common/PointCloud.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

TEST(PointCloud, TransformMovesPointsAndRotatesNormals)
{
    locus::PointCloud c;
    c.push_back(1, 0, 0);
    c.nx = {0};
    c.ny = {0};
    c.nz = {1};
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    locus::PointCloud out;
    locus::transformCloud(c, R, Eigen::Vector3d(0, 0, 5), out);
    EXPECT_NEAR(out.x[0], 1.0, 1e-6);
    EXPECT_NEAR(out.z[0], 5.0, 1e-6);
    // normal +z rotated 90 deg about x becomes -y (and is NOT translated)
    EXPECT_NEAR(out.ny[0], -1.0, 1e-6);
    EXPECT_NEAR(out.nz[0], 0.0, 1e-6);
}

TEST(PointCloud, InconsistentChannelsAreReported)
{
    locus::PointCloud c;
    c.push_back(1, 2, 3);
    c.push_back(1, 2, 3);
    c.intensity = {1.0f};
    EXPECT_THROW(c.checkConsistent(), locus::Error);
    c.intensity.push_back(2.0f);
    EXPECT_NO_THROW(c.checkConsistent());
}

TEST(PointCloud, SupportRadiusTravelsWithTheNormalsAndNeedsThem)
{
    locus::PointCloud c;
    c.push_back(1, 2, 3);
    c.push_back(4, 5, 6);
    c.support = {0.5f, 0.25f};
    try
    {
        c.checkConsistent();
        FAIL() << "a support channel without normals must be an error";
    }
    catch (const locus::Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("'support'"), std::string::npos) << e.what();
    }
    c.nx = {0, 0};
    c.ny = {0, 0};
    c.nz = {1, 1};
    EXPECT_NO_THROW(c.checkConsistent());
    c.support.push_back(1.0f);
    EXPECT_THROW(c.checkConsistent(), locus::Error);  // 3 radii for 2 points
    c.support.pop_back();

    locus::PointCloud out;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    locus::transformCloud(c, R, Eigen::Vector3d(10, 0, 0), out);
    EXPECT_EQ(out.support, c.support);  // a length: unchanged by a rigid motion
    out.resize(1);
    EXPECT_EQ(out.support, std::vector<float>{0.5f});
    out.clear();
    EXPECT_TRUE(out.support.empty());
}

#include <locus/common/KdTree.h>

#include <nanoflann.hpp>
#include <random>

TEST(KdTree, MatchesBruteForceNearestNeighbours)
{
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> U(-10, 10);
    locus::PointCloud c;
    for (int i = 0; i < 2000; i++) c.push_back(U(rng), U(rng), U(rng));
    locus::KdTree tree(&c);
    for (int q = 0; q < 100; q++)
    {
        const float p[3] = {U(rng), U(rng), U(rng)};
        std::uint32_t idx[5];
        float d2[5];
        ASSERT_EQ(tree.knn(p, 5, idx, d2), 5u);
        std::vector<std::pair<float, std::uint32_t>> all;
        for (std::uint32_t i = 0; i < c.size(); i++)
        {
            const float dx = c.x[i] - p[0], dy = c.y[i] - p[1], dz = c.z[i] - p[2];
            all.emplace_back(dx * dx + dy * dy + dz * dz, i);
        }
        std::sort(all.begin(), all.end());
        for (int k = 0; k < 5; k++) EXPECT_EQ(idx[k], all[k].second);
        std::vector<std::pair<std::uint32_t, float>> rad;
        const float r = std::sqrt(all[9].first) + 1e-4f;
        EXPECT_EQ(tree.radius(p, r, rad), 10u);
    }
}

// nanoflann's own k-d tree and KNNResultSet over a cloud: the reference answer of KdTree::knn
// (the same tree, built the same way; its own result set).
struct ReferenceAdaptor
{
    const locus::PointCloud* c;
    std::size_t kdtree_get_point_count() const { return c->size(); }
    float kdtree_get_pt(std::size_t i, std::size_t d) const
    {
        return d == 0 ? c->x[i] : (d == 1 ? c->y[i] : c->z[i]);
    }
    template <class B>
    bool kdtree_get_bbox(B&) const
    {
        return false;
    }
};
using ReferenceTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<float, ReferenceAdaptor, float, std::uint32_t>, ReferenceAdaptor,
    3, std::uint32_t>;

TEST(KdTree, ChainedBoundedKnnAnswersExactlyAsUnboundedSearch)
{
    // Random points, a 0.1 m grid (many exactly equal distances: the order of ties matters) and
    // duplicated points (zero distances), queried in the tree's leaf order as NormalEstimator does.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> U(-5, 5);
    locus::PointCloud c;
    for (int i = 0; i < 1500; i++) c.push_back(U(rng), U(rng), U(rng));
    for (int i = 0; i < 10; i++)
        for (int j = 0; j < 10; j++)
            for (int l = 0; l < 5; l++)
                c.push_back(0.1f * float(i), 0.1f * float(j), 0.1f * float(l));
    for (int i = 0; i < 40; i++)
        c.push_back(c.x[std::size_t(i)], c.y[std::size_t(i)], c.z[std::size_t(i)]);
    for (const std::size_t leaf : {std::size_t(3), std::size_t(20)})
    {
        locus::KdTree tree(&c, leaf);
        ASSERT_EQ(tree.leafOrder().size(), c.size());
        const ReferenceAdaptor adaptor{&c};
        ReferenceTree reference(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(leaf));
        for (const std::size_t k : {std::size_t(1), std::size_t(8), std::size_t(20)})
        {
            locus::KnnChain chain;
            std::vector<std::uint32_t> a(k), b(k);
            std::vector<float> da(k), db(k);
            std::size_t tighter = 0;
            for (const std::uint32_t i : tree.leafOrder())
            {
                const float q[3] = {c.x[i], c.y[i], c.z[i]};
                const float bound2 = chain.bound2(q);
                nanoflann::KNNResultSet<float, std::uint32_t> rs(k);
                rs.init(a.data(), da.data());
                reference.findNeighbors(rs, q, nanoflann::SearchParams());
                const std::size_t na = rs.size();
                const std::size_t nb = tree.knn(q, k, bound2, b.data(), db.data());
                ASSERT_EQ(na, k);
                ASSERT_EQ(nb, na);
                for (std::size_t j = 0; j < k; j++)
                {
                    ASSERT_EQ(a[j], b[j]) << "query " << i << " k " << k << " rank " << j;
                    ASSERT_EQ(da[j], db[j]);
                }
                // the unbounded query: the same answer
                std::vector<std::uint32_t> u(k);
                std::vector<float> du(k);
                ASSERT_EQ(tree.knn(q, k, u.data(), du.data()), k);
                ASSERT_EQ(u, a);
                ASSERT_EQ(du, da);
                ASSERT_GT(bound2, da[k - 1]);
                if (std::isfinite(bound2)) tighter++;
                chain.record(q, nb, k, db.data());
            }
            EXPECT_EQ(tighter, c.size() - 1);  // every query but the first had a bound
        }
    }
    // A bound below the k-th distance: only the neighbours inside it, nearest first.
    locus::KdTree tree(&c);
    const float q[3] = {2.0f, 2.0f, 2.0f};
    std::uint32_t idx[20], idx2[20];
    float d2[20], d22[20];
    ASSERT_EQ(tree.knn(q, 20, idx, d2), 20u);
    const std::size_t n = tree.knn(q, 20, d2[9], idx2, d22);
    ASSERT_EQ(n, 9u);
    for (std::size_t j = 0; j < n; j++) EXPECT_EQ(idx2[j], idx[j]);
}

TEST(KdTree, AMovedTreeReboundToTheSwappedCloudAnswersAsAFreshBuild)
{
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> U(-5, 5);
    locus::PointCloud a, other;
    for (int i = 0; i < 3000; i++) a.push_back(U(rng), U(rng), U(rng));
    for (int i = 0; i < 10; i++) other.push_back(U(rng), U(rng), U(rng));
    locus::KdTree built(&a);
    // The points go to another object (as the odometry swaps a scan into its previous-scan
    // buffer) and the tree moves with them: no rebuild.
    locus::PointCloud kept;
    std::swap(kept, a);
    locus::KdTree moved = std::move(built);
    moved.rebind(&kept);
    EXPECT_EQ(moved.cloud(), &kept);
    EXPECT_EQ(moved.indexedPoints(), kept.size());
    const locus::KdTree fresh(&kept);
    EXPECT_EQ(moved.leafOrder(), fresh.leafOrder());
    for (int q = 0; q < 200; q++)
    {
        const float p[3] = {U(rng), U(rng), U(rng)};
        std::uint32_t i1[20], i2[20], n1 = 0, n2 = 0;
        float d1[20], d2[20], e1 = 0, e2 = 0;
        ASSERT_EQ(moved.knn(p, 20, i1, d1), 20u);
        ASSERT_EQ(fresh.knn(p, 20, i2, d2), 20u);
        for (int j = 0; j < 20; j++)
        {
            EXPECT_EQ(i1[j], i2[j]);
            EXPECT_EQ(d1[j], d2[j]);
        }
        ASSERT_EQ(moved.nearest(p, 0.25f, n1, e1), fresh.nearest(p, 0.25f, n2, e2));
        EXPECT_EQ(n1, n2);
        EXPECT_EQ(e1, e2);
    }
    // A cloud with another point count, or a tree never built: refused with the counts named.
    EXPECT_THROW(moved.rebind(&other), locus::Error);
    EXPECT_THROW(moved.rebind(nullptr), locus::Error);
    locus::KdTree empty;
    EXPECT_EQ(empty.indexedPoints(), 0u);
    EXPECT_THROW(empty.rebind(&kept), locus::Error);
    EXPECT_EQ(moved.cloud(), &kept);  // a refused rebind leaves the tree as it was
}

#include <locus/common/ThreadPool.h>

TEST(ThreadPool, CoversEveryIndexOnceForAnyThreadCount)
{
    for (int threads : {1, 2, 3})
    {
        locus::ThreadPool pool(threads);
        for (std::size_t n : {0u, 10u, 1000u, 12345u})
        {
            std::vector<int> hits(n, 0);
            pool.parallelFor(n,
                             [&](std::size_t b, std::size_t e)
                             {
                                 for (std::size_t i = b; i < e; i++) hits[i]++;
                             });
            EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), static_cast<long>(n));
        }
    }
}

#include <atomic>
#include <chrono>
#include <condition_variable>

TEST(ThreadPool, AStalledThreadsRemainingWorkIsTakenByTheOthers)
{
    // The thread that runs the first block waits (bounded) until every other block is done. With
    // one fixed share per thread this never happens (the stalled thread's share waits for it);
    // with blocks taken in turn the other thread runs all the rest.
    locus::ThreadPool pool(2);
    const std::size_t n = 10000;
    std::vector<int> hits(n, 0);
    std::mutex m;
    std::condition_variable cv;
    std::size_t others = 0, covered = 0;
    bool timedOut = false;
    pool.parallelFor(n,
                     [&](std::size_t b, std::size_t e)
                     {
                         for (std::size_t i = b; i < e; i++) hits[i]++;
                         std::unique_lock<std::mutex> lk(m);
                         if (b == 0)
                         {
                             covered += e - b;
                             timedOut = !cv.wait_for(lk, std::chrono::seconds(20),
                                                     [&] { return covered == n; });
                         }
                         else
                         {
                             others++;
                             covered += e - b;
                             cv.notify_all();
                         }
                     });
    EXPECT_FALSE(timedOut);
    EXPECT_GE(others, 2u);  // several blocks besides the first one
    EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), static_cast<long>(n));
}
