#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/preprocess/AdaptiveVoxelFilter.h>
#include <locus/preprocess/RangeFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "locus_test_data.h"
#include "scan_readers.h"

namespace
{
// 10 x 10 x 10 points spaced 0.1 m at 0.05 + 0.1 i (off the 0.2 m voxel boundaries).
locus::PointCloud grid10()
{
    locus::PointCloud c;
    for (int k = 0; k < 10; k++)
        for (int j = 0; j < 10; j++)
            for (int i = 0; i < 10; i++)
            {
                c.push_back(0.05f + 0.1f * i, 0.05f + 0.1f * j, 0.05f + 0.1f * k);
                c.intensity.push_back(float(i));
                c.time.push_back(0.001f * float(k));
            }
    return c;
}

locus::AdaptiveVoxelFilterParams fixedLeaf(double leaf)
{
    locus::AdaptiveVoxelFilterParams p;
    p.adaptive = false;
    p.initial_leaf = leaf;
    return p;
}
}  // namespace

TEST(AdaptiveVoxelFilter, GridOf1000PointsWithLeaf02GivesExactly125Centroids)
{
    const locus::PointCloud c = grid10();
    locus::AdaptiveVoxelFilter f(fixedLeaf(0.2));
    locus::PointCloud out;
    ASSERT_EQ(f.filter(c, out), 125u);
    EXPECT_EQ(f.lastPasses(), 1);
    EXPECT_DOUBLE_EQ(f.leafSize(), 0.2);
    EXPECT_DOUBLE_EQ(f.nextLeafSize(), 0.2);
    ASSERT_EQ(out.size(), 125u);
    ASSERT_TRUE(out.hasIntensity());
    ASSERT_TRUE(out.hasTime());
    EXPECT_FALSE(out.hasNormals());
    // Output sorted by voxel key: x cell fastest, then y, then z. Voxel (a, b, c) holds the
    // points 2a, 2a+1 (x) etc., so its centroid is 0.1 + 0.2 a, intensity 2a + 0.5.
    for (int cz = 0; cz < 5; cz++)
        for (int cy = 0; cy < 5; cy++)
            for (int cx = 0; cx < 5; cx++)
            {
                const std::size_t o = std::size_t(cx + 5 * (cy + 5 * cz));
                EXPECT_NEAR(out.x[o], 0.1 + 0.2 * cx, 1e-6) << o;
                EXPECT_NEAR(out.y[o], 0.1 + 0.2 * cy, 1e-6) << o;
                EXPECT_NEAR(out.z[o], 0.1 + 0.2 * cz, 1e-6) << o;
                EXPECT_NEAR(out.intensity[o], 2.0 * cx + 0.5, 1e-6) << o;
                EXPECT_NEAR(out.time[o], 0.001 * (2 * cz + 0.5), 1e-7) << o;
            }
}

TEST(AdaptiveVoxelFilter, FixedLeafCountsOnTheGrid)
{
    const locus::PointCloud c = grid10();
    locus::AdaptiveVoxelFilter f;
    locus::PointCloud out;
    EXPECT_EQ(f.voxelize(c, 0.1, out), 1000u);  // every point in its own voxel
    EXPECT_EQ(f.voxelize(c, 0.4, out), 27u);    // cells [0,.4) [.4,.8) [.8,1.2): 4+4+2 per axis
    EXPECT_EQ(f.voxelize(c, 1.0, out), 1u);
    EXPECT_NEAR(out.x[0], 0.5, 1e-6);
    // voxelize() does not touch the controller.
    EXPECT_DOUBLE_EQ(f.leafSize(), 0.25);
    EXPECT_DOUBLE_EQ(f.nextLeafSize(), 0.25);
    EXPECT_THROW(f.voxelize(c, 0.0, out), locus::Error);
}

TEST(AdaptiveVoxelFilter, IgnoresNonFinitePointsAndAllowsAliasing)
{
    locus::PointCloud c = grid10();
    c.push_back(std::numeric_limits<float>::quiet_NaN(), 0, 0);
    c.intensity.push_back(1e6f);
    c.time.push_back(0);
    c.push_back(0, std::numeric_limits<float>::infinity(), 0);
    c.intensity.push_back(1e6f);
    c.time.push_back(0);
    locus::AdaptiveVoxelFilter f(fixedLeaf(0.2));
    ASSERT_EQ(f.filter(c, c), 125u);  // in == out
    EXPECT_EQ(c.size(), 125u);
    EXPECT_NEAR(c.intensity[0], 0.5, 1e-6);
    EXPECT_NEAR(c.x[124], 0.9, 1e-6);
}

TEST(AdaptiveVoxelFilter, HugeExtentFallsBackToTripleSortWithSameResult)
{
    const locus::PointCloud c = grid10();
    locus::PointCloud far = c;
    far.push_back(3e7f, -3e7f, 3e7f);  // 6e9 cells per axis at 1 cm: no 62-bit linear key
    far.intensity.push_back(7);
    far.time.push_back(0);
    locus::AdaptiveVoxelFilter f;
    locus::PointCloud a, b;
    ASSERT_EQ(f.voxelize(c, 0.01, a), 1000u);
    ASSERT_EQ(f.voxelize(far, 0.01, b), 1001u);
    // Same order (sorted by z, y, x cell): the outlier has the largest z and comes last.
    for (std::size_t i = 0; i < 1000; i++)
    {
        EXPECT_EQ(a.x[i], b.x[i]);
        EXPECT_EQ(a.y[i], b.y[i]);
        EXPECT_EQ(a.z[i], b.z[i]);
    }
    EXPECT_EQ(b.x[1000], 3e7f);
    EXPECT_EQ(b.intensity[1000], 7.0f);
}

TEST(AdaptiveVoxelFilter, ControlLawAndClamping)
{
    locus::AdaptiveVoxelFilterParams p;
    p.n_desired = 1000;
    p.gain = 0.5;
    locus::AdaptiveVoxelFilter half(p);
    EXPECT_DOUBLE_EQ(half.updatedLeaf(1.0, 4000), 2.0);  // sqrt(4)
    EXPECT_DOUBLE_EQ(half.updatedLeaf(1.0, 250), 0.5);
    EXPECT_DOUBLE_EQ(half.updatedLeaf(1.0, 0), 1.0);       // nothing measured: keep
    EXPECT_DOUBLE_EQ(half.updatedLeaf(4.0, 100000), 5.0);  // clamped to max_leaf
    EXPECT_DOUBLE_EQ(half.updatedLeaf(0.02, 1), 0.01);     // clamped to min_leaf
    p.gain = 1.0;
    locus::AdaptiveVoxelFilter paper(p);
    EXPECT_DOUBLE_EQ(paper.updatedLeaf(1.0, 4000), 4.0);  // d N / N_desired
    EXPECT_DOUBLE_EQ(paper.updatedLeaf(0.5, 1500), 0.75);
}

TEST(AdaptiveVoxelFilter, EmptyScanKeepsTheLeaf)
{
    locus::AdaptiveVoxelFilter f;
    locus::PointCloud empty, out;
    out.push_back(1, 2, 3);
    EXPECT_EQ(f.filter(empty, out), 0u);
    EXPECT_TRUE(out.empty());
    EXPECT_EQ(f.lastPasses(), 0);
    EXPECT_DOUBLE_EQ(f.nextLeafSize(), 0.25);
}

TEST(AdaptiveVoxelFilter, RejectsInvalidParameters)
{
    auto bad = [](auto mutate)
    {
        locus::AdaptiveVoxelFilterParams p;
        mutate(p);
        EXPECT_THROW(locus::AdaptiveVoxelFilter{p}, locus::Error);
    };
    bad([](auto& p) { p.n_desired = 0; });
    bad([](auto& p) { p.min_leaf = 0; });
    bad([](auto& p) { p.max_leaf = 0.001; });
    bad([](auto& p) { p.initial_leaf = 10; });
    bad([](auto& p) { p.gain = 0; });
    bad([](auto& p) { p.max_passes = 0; });
    bad([](auto& p) { p.tolerance = -1; });
    bad([](auto& p) { p.threads = 0; });
}

// A dense plane has N(d) ~ c d^-2 (alpha = 2): the paper's law (gain 1) then keeps
// d_{t+1} d_t = const and oscillates, while gain 0.5 is dead-beat.
TEST(AdaptiveVoxelFilter, PaperLawOscillatesOnAPlaneWhileHalfGainConverges)
{
    locus::PointCloud plane;
    for (int j = 0; j < 300; j++)
        for (int i = 0; i < 300; i++) plane.push_back(0.05f + 0.1f * i, 0.05f + 0.1f * j, 0.0f);
    auto run = [&](double gain, std::vector<double>& leaves, std::vector<std::size_t>& counts)
    {
        locus::AdaptiveVoxelFilterParams p;
        p.n_desired = 1000;
        p.gain = gain;
        p.max_passes = 1;  // pure scan-to-scan law
        locus::AdaptiveVoxelFilter f(p);
        locus::PointCloud out;
        for (int t = 0; t < 10; t++)
        {
            counts.push_back(f.filter(plane, out));
            leaves.push_back(f.leafSize());
        }
    };
    std::vector<double> l1, l05;
    std::vector<std::size_t> n1, n05;
    run(1.0, l1, n1);
    run(0.5, l05, n05);
    for (int t = 0; t < 10; t++)
        std::printf("plane scan %d: gain 1 leaf %.4f N %zu | gain 0.5 leaf %.4f N %zu\n", t, l1[t],
                    n1[t], l05[t], n05[t]);
    // gain 1: no scan within +-10 % of 1000, counts alternate above/below the target, and
    // consecutive leaf products stay constant within 20 %.
    for (int t = 1; t < 10; t++)
    {
        EXPECT_GT(std::abs(double(n1[t]) - 1000.0), 100.0) << t;
        EXPECT_NE(n1[t] > 1000, n1[t - 1] > 1000) << t;
    }
    for (int t = 2; t < 10; t++) EXPECT_NEAR(l1[t] * l1[t - 1] / (l1[1] * l1[0]), 1.0, 0.2) << t;
    // gain 0.5: within +-10 % from the second scan on.
    for (int t = 1; t < 10; t++) EXPECT_NEAR(double(n05[t]), 1000.0, 100.0) << t;
}

namespace
{
locus::PointCloud loadRangeFiltered(const std::string& rel)
{
    const std::string path = locus::test::dataPath(rel);
    locus::PointCloud c = rel.size() > 4 && rel.substr(rel.size() - 4) == ".pcd"
                              ? locus::test::readPcdXYZIBinary(path)
                              : locus::test::readKittiBin(path);
    locus::RangeFilter rf;
    rf.filter(c);
    return c;
}

// Feeds the same scan repeatedly; returns the first scan index within +-10 % (or -1).
int scansToConverge(const locus::PointCloud& scan, int nDesired, double gain, int maxPasses,
                    double& leaf, std::size_t& count)
{
    locus::AdaptiveVoxelFilterParams p;
    p.n_desired = nDesired;
    p.gain = gain;
    p.max_passes = maxPasses;
    locus::AdaptiveVoxelFilter f(p);
    locus::PointCloud out;
    int first = -1;
    for (int t = 0; t < 10; t++)
    {
        count = f.filter(scan, out);
        leaf = f.leafSize();
        const bool inside = std::abs(double(count) - nDesired) <= 0.1 * nDesired;
        if (inside && first < 0) first = t;
        if (!inside && first >= 0) first = -1;  // must stay inside once converged
    }
    return first;
}

void checkConvergence(const std::string& rel)
{
    const locus::PointCloud scan = loadRangeFiltered(rel);
    ASSERT_GT(scan.size(), 50000u);
    for (const int nd : {1000, 3000, 10000})
    {
        int firstOf[3] = {-1, -1, -1};
        for (const int passes : {1, 2})
        {
            double leaf = 0;
            std::size_t count = 0;
            const int first = scansToConverge(scan, nd, 0.5, passes, leaf, count);
            firstOf[passes] = first;
            std::printf(
                "%s N_desired %d gain 0.5 max_passes %d: within 10%% from scan %d, final N %zu "
                "leaf %.4f m\n",
                rel.c_str(), nd, passes, first, count, leaf);
            EXPECT_GE(first, 0) << rel << " N_desired " << nd << " passes " << passes;
            EXPECT_NEAR(double(count), nd, 0.1 * nd);
        }
        // The in-scan refinement pass never makes convergence slower, and gets there by scan 2.
        EXPECT_LE(firstOf[2], firstOf[1]) << rel << " N_desired " << nd;
        EXPECT_LE(firstOf[2], 2) << rel << " N_desired " << nd;
    }
}
}  // namespace

TEST(AdaptiveVoxelFilter, ConvergesOnRealHdl64Scan)
{
    LOCUS_REQUIRE_DATA("udacity_kitti_raw_hdl64/data_1/0000000000.pcd");
    checkConvergence("udacity_kitti_raw_hdl64/data_1/0000000000.pcd");
}

TEST(AdaptiveVoxelFilter, ConvergesOnRealBalmOs0Scan)
{
    LOCUS_REQUIRE_DATA("balm_os0_indoor/scans/000000.bin");
    checkConvergence("balm_os0_indoor/scans/000000.bin");
}

// Radix-sorted keys against a std::map reference (cells ordered by z, y, x) on a real scan, at
// leaves that need 3 to 5 key bytes.
TEST(AdaptiveVoxelFilter, MatchesAMapBasedReferenceOnARealScan)
{
    LOCUS_REQUIRE_DATA("udacity_kitti_raw_hdl64/data_1/0000000000.pcd");
    const locus::PointCloud scan =
        loadRangeFiltered("udacity_kitti_raw_hdl64/data_1/0000000000.pcd");
    locus::AdaptiveVoxelFilter f;
    locus::PointCloud out;
    for (const double leaf : {0.05, 0.3, 2.0})
    {
        struct Acc
        {
            double x = 0, y = 0, z = 0, i = 0;
            int n = 0;
        };
        std::map<std::tuple<std::int64_t, std::int64_t, std::int64_t>, Acc> ref;
        for (std::size_t k = 0; k < scan.size(); k++)
        {
            auto cell = [&](float v) { return std::int64_t(std::floor(double(v) / leaf)); };
            Acc& a = ref[{cell(scan.z[k]), cell(scan.y[k]), cell(scan.x[k])}];
            a.x += scan.x[k];
            a.y += scan.y[k];
            a.z += scan.z[k];
            a.i += scan.intensity[k];
            a.n++;
        }
        ASSERT_EQ(f.voxelize(scan, leaf, out), ref.size()) << leaf;
        std::size_t o = 0;
        for (const auto& [key, a] : ref)
        {
            EXPECT_NEAR(out.x[o], a.x / a.n, 1e-4) << leaf << " " << o;
            EXPECT_NEAR(out.y[o], a.y / a.n, 1e-4) << leaf << " " << o;
            EXPECT_NEAR(out.z[o], a.z / a.n, 1e-4) << leaf << " " << o;
            EXPECT_NEAR(out.intensity[o], a.i / a.n, 1e-5) << leaf << " " << o;
            o++;
        }
    }
}

// The keys are computed by several threads and the sums added serially: the adaptive filter's
// output (every centroid, intensity and time, the leaf it settles at) is bit-identical for 1, 2
// and 3 threads on real scans, scan after scan.
TEST(AdaptiveVoxelFilter, BitIdenticalForAnyThreadCountOnRealScans)
{
    LOCUS_REQUIRE_DATA("udacity_kitti_raw_hdl64/data_1/0000000000.pcd");
    LOCUS_REQUIRE_DATA("balm_os0_indoor/scans/000000.bin");
    for (const std::string rel :
         {"udacity_kitti_raw_hdl64/data_1/0000000000.pcd", "balm_os0_indoor/scans/000000.bin"})
    {
        locus::PointCloud scan = loadRangeFiltered(rel);
        scan.time.assign(scan.size(), 0.0f);
        for (std::size_t i = 0; i < scan.size(); i++) scan.time[i] = 1e-6f * float(i % 100000);
        std::vector<locus::PointCloud> outs;
        std::vector<double> leaves;
        for (const int threads : {1, 2, 3})
        {
            locus::AdaptiveVoxelFilterParams p;
            p.n_desired = 3000;
            p.threads = threads;
            locus::AdaptiveVoxelFilter f(p);
            locus::PointCloud out;
            for (int k = 0; k < 3; k++) f.filter(scan, out);
            outs.push_back(out);
            leaves.push_back(f.leafSize());
        }
        ASSERT_GT(outs[0].size(), 2000u) << rel;
        for (std::size_t t = 1; t < outs.size(); t++)
        {
            EXPECT_EQ(leaves[t], leaves[0]) << rel;
            ASSERT_EQ(outs[t].size(), outs[0].size()) << rel;
            EXPECT_TRUE(outs[t].x == outs[0].x && outs[t].y == outs[0].y && outs[t].z == outs[0].z)
                << rel << " threads " << t + 1;
            EXPECT_TRUE(outs[t].intensity == outs[0].intensity && outs[t].time == outs[0].time)
                << rel << " threads " << t + 1;
        }
    }
}

// The paper's law (gain 1, one pass) on real scans: each step is exactly d N / N_desired; print
// the sequence (what happens is documented in the module report).
TEST(AdaptiveVoxelFilter, PaperLawOnRealScans)
{
    LOCUS_REQUIRE_DATA("udacity_kitti_raw_hdl64/data_1/0000000000.pcd");
    LOCUS_REQUIRE_DATA("balm_os0_indoor/scans/000000.bin");
    for (const std::string rel :
         {"udacity_kitti_raw_hdl64/data_1/0000000000.pcd", "balm_os0_indoor/scans/000000.bin"})
    {
        const locus::PointCloud scan = loadRangeFiltered(rel);
        for (const int nd : {1000, 3000, 10000})
        {
            locus::AdaptiveVoxelFilterParams p;
            p.n_desired = nd;
            p.gain = 1.0;
            p.max_passes = 1;
            locus::AdaptiveVoxelFilter f(p);
            locus::PointCloud out;
            std::string seq;
            for (int t = 0; t < 10; t++)
            {
                const std::size_t n = f.filter(scan, out);
                const double expected =
                    std::clamp(f.leafSize() * double(n) / nd, p.min_leaf, p.max_leaf);
                EXPECT_DOUBLE_EQ(f.nextLeafSize(), expected);
                char buf[64];
                std::snprintf(buf, sizeof buf, " %zu@%.3f", n, f.leafSize());
                seq += buf;
            }
            std::printf("%s gain 1 N_desired %d: N@leaf%s\n", rel.c_str(), nd, seq.c_str());
        }
    }
}
