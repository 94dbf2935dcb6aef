#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/common/ThreadPool.h>
#include <locus/preprocess/AdaptiveVoxelFilter.h>
#include <locus/preprocess/NormalEstimator.h>
#include <locus/preprocess/RangeFilter.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <random>

#include "locus_test_data.h"
#include "scan_readers.h"

namespace
{
constexpr double kDeg = M_PI / 180.0;

// Points on the plane through `origin` spanned by u, v (a w x w m patch), plus Gaussian noise
// along the normal.
locus::PointCloud planePatch(const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                             const Eigen::Vector3d& v, int n, double w, double noise, unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-w / 2, w / 2);
    std::normal_distribution<double> G(0.0, noise > 0 ? noise : 1.0);
    const Eigen::Vector3d nrm = u.cross(v).normalized();
    locus::PointCloud c;
    for (int i = 0; i < n; i++)
    {
        const Eigen::Vector3d p = origin + U(rng) * u + U(rng) * v + (noise > 0 ? G(rng) : 0) * nrm;
        c.push_back(float(p.x()), float(p.y()), float(p.z()));
    }
    return c;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}
}  // namespace

TEST(NormalEstimator, NoisyTiltedPlaneWithinOneDegree)
{
    const Eigen::Vector3d u = Eigen::Vector3d(1, 0, 0.3).normalized();
    const Eigen::Vector3d v = Eigen::Vector3d(0, 1, -0.5).normalized();
    const Eigen::Vector3d truth = u.cross(v).normalized();
    locus::PointCloud c = planePatch({5, -3, 1}, u, v, 3000, 6.0, 0.002, 11);
    locus::NormalEstimator ne;
    const Eigen::Vector3f vp = (Eigen::Vector3d(5, -3, 1) + 4.0 * truth).cast<float>();
    ne.compute(c, vp);
    ASSERT_TRUE(c.hasNormals());
    EXPECT_EQ(ne.degenerateCount(), 0u);
    double worst = 0, sum = 0;
    for (std::size_t i = 0; i < c.size(); i++)
    {
        const Eigen::Vector3d n = c.normald(i);
        EXPECT_NEAR(n.norm(), 1.0, 1e-6);
        const double a = angleDeg(n, truth);  // oriented towards the viewpoint: same side as truth
        worst = std::max(worst, a);
        sum += a;
    }
    std::printf("noisy plane: mean error %.3f deg, worst %.3f deg\n", sum / c.size(), worst);
    EXPECT_LT(worst, 1.0);
}

TEST(NormalEstimator, AxisAlignedPlanesAreExactAndOrientedToTheViewpoint)
{
    // x = 2 (normal along x, n_z = 0: the case the paper's in-plane basis cannot handle).
    locus::PointCloud wall = planePatch({2, 0, 0}, {0, 1, 0}, {0, 0, 1}, 500, 4.0, 0.0, 3);
    locus::NormalEstimator ne;
    ne.compute(wall, Eigen::Vector3f(0, 0, 0));  // viewpoint at x < 2: normal -x
    for (std::size_t i = 0; i < wall.size(); i++)
    {
        EXPECT_NEAR(wall.nx[i], -1.0f, 1e-6);
        EXPECT_NEAR(wall.ny[i], 0.0f, 1e-6);
        EXPECT_NEAR(wall.nz[i], 0.0f, 1e-6);
    }
    ne.compute(wall, Eigen::Vector3f(10, 0, 0));  // other side: +x
    for (std::size_t i = 0; i < wall.size(); i++) EXPECT_NEAR(wall.nx[i], 1.0f, 1e-6);

    // z = -1.5 (ground), viewpoint above: n = (0, 0, 1).
    locus::PointCloud ground = planePatch({0, 0, -1.5}, {1, 0, 0}, {0, 1, 0}, 500, 4.0, 0.0, 4);
    ne.compute(ground, Eigen::Vector3f(0, 0, 0));
    EXPECT_EQ(ne.degenerateCount(), 0u);
    for (std::size_t i = 0; i < ground.size(); i++)
    {
        EXPECT_NEAR(ground.nx[i], 0.0f, 1e-6);
        EXPECT_NEAR(ground.ny[i], 0.0f, 1e-6);
        EXPECT_NEAR(ground.nz[i], 1.0f, 1e-6);
    }
}

TEST(NormalEstimator, TooFewOrDegenerateNeighboursAreFlaggedAndFaceTheViewpoint)
{
    locus::NormalEstimator ne;
    locus::PointCloud two;
    two.push_back(1, 0, 0);
    two.push_back(0, 3, 4);
    ne.compute(two, Eigen::Vector3f(0, 0, 0));
    EXPECT_EQ(ne.degenerateCount(), 2u);
    EXPECT_EQ(ne.degenerateFlags()[0], 1);
    EXPECT_FLOAT_EQ(two.nx[0], -1.0f);
    EXPECT_FLOAT_EQ(two.ny[1], -0.6f);
    EXPECT_FLOAT_EQ(two.nz[1], -0.8f);

    locus::PointCloud line;  // collinear points: no normal
    for (int i = 0; i < 50; i++) line.push_back(0.1f * i, 1.0f, 0.0f);
    ne.compute(line, Eigen::Vector3f(0, 0, 0));
    EXPECT_EQ(ne.degenerateCount(), 50u);

    locus::PointCloud empty;
    EXPECT_NO_THROW(ne.compute(empty, Eigen::Vector3f(0, 0, 0)));
    EXPECT_EQ(ne.degenerateCount(), 0u);
}

TEST(NormalEstimator, RadiusLimitsTheNeighbourhood)
{
    locus::PointCloud c = planePatch({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 400, 2.0, 0.0, 5);
    c.push_back(0, 0, 10);  // isolated: its 20 nearest exist but none within 0.5 m
    locus::NormalEstimatorParams p;
    p.radius = 0.5;
    locus::NormalEstimator ne(p);
    ne.compute(c, Eigen::Vector3f(0, 0, 20));
    EXPECT_EQ(ne.degenerateCount(), 1u);
    EXPECT_EQ(ne.degenerateFlags().back(), 1);
    EXPECT_FLOAT_EQ(c.nz.back(), 1.0f);  // points to the viewpoint
    locus::NormalEstimator knn;          // radius 0: pure kNN, the isolated point gets a normal
    knn.compute(c, Eigen::Vector3f(0, 0, 20));
    EXPECT_EQ(knn.degenerateCount(), 0u);
}

TEST(NormalEstimator, CurvatureIsZeroOnAPlaneAndLargeInABlob)
{
    locus::NormalEstimatorParams p;
    p.compute_curvature = true;
    locus::NormalEstimator ne(p);
    locus::PointCloud plane = planePatch({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 300, 2.0, 0.0, 6);
    ne.compute(plane, Eigen::Vector3f(0, 0, 5));
    ASSERT_EQ(ne.curvature().size(), plane.size());
    for (float k : ne.curvature()) EXPECT_LT(k, 1e-6f);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> U(-1, 1);
    locus::PointCloud blob;
    for (int i = 0; i < 300; i++) blob.push_back(U(rng), U(rng), U(rng));
    ne.compute(blob, Eigen::Vector3f(0, 0, 5));
    double mean = 0;
    for (float k : ne.curvature()) mean += k;
    mean /= blob.size();
    EXPECT_GT(mean, 0.1);
    EXPECT_LE(mean, 1.0 / 3.0);
}

TEST(NormalEstimator, RejectsInvalidParametersAndForeignTrees)
{
    EXPECT_THROW(locus::NormalEstimator({2, 0.0, 1, false}), locus::Error);
    EXPECT_THROW(locus::NormalEstimator({20, -1.0, 1, false}), locus::Error);
    EXPECT_THROW(locus::NormalEstimator({20, 0.0, 0, false}), locus::Error);
    locus::PointCloud a = planePatch({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 50, 1.0, 0.0, 7);
    locus::PointCloud b = a;
    locus::KdTree treeA(&a);
    locus::NormalEstimator ne;
    EXPECT_THROW(ne.compute(b, treeA, Eigen::Vector3f(0, 0, 1)), locus::Error);
    std::vector<Eigen::Matrix3d> covs;
    EXPECT_THROW(locus::computeNeighbourhoodCovariances(b, treeA, 20, covs, 1), locus::Error);
}

TEST(NeighbourhoodCovariances, PlanarNeighbourhoodHasNoSpreadAlongTheNormal)
{
    const Eigen::Vector3d u = Eigen::Vector3d(1, 1, 0).normalized();
    const Eigen::Vector3d v = Eigen::Vector3d(0, 0, 1);
    const Eigen::Vector3d truth = u.cross(v).normalized();
    const locus::PointCloud c = planePatch({10, 20, 0}, u, v, 1000, 3.0, 0.0, 8);
    locus::KdTree tree(&c);
    std::vector<Eigen::Matrix3d> covs;
    locus::computeNeighbourhoodCovariances(c, tree, 20, covs, 1);
    ASSERT_EQ(covs.size(), c.size());
    for (const auto& C : covs)
    {
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
        const Eigen::Vector3d ev = es.eigenvalues();
        EXPECT_LT(ev(0), 1e-6 * ev(1));  // float coordinates: ~1e-13 m^2 against ~1e-2 m^2
        EXPECT_GT(ev(1), 1e-4);
        EXPECT_NEAR(std::abs(es.eigenvectors().col(0).dot(truth)), 1.0, 1e-6);
        EXPECT_NEAR((truth.transpose() * C * truth).value(), 0.0, 1e-9);
    }
    // Fewer than 3 neighbours: identity.
    locus::PointCloud two;
    two.push_back(0, 0, 0);
    two.push_back(1, 0, 0);
    locus::KdTree t2(&two);
    locus::computeNeighbourhoodCovariances(two, t2, 20, covs, 2);
    ASSERT_EQ(covs.size(), 2u);
    EXPECT_TRUE(covs[0].isIdentity());
    EXPECT_THROW(locus::computeNeighbourhoodCovariances(two, t2, 2, covs, 1), locus::Error);
}

namespace
{
constexpr const char* kHdl64Scan = "udacity_kitti_raw_hdl64/data_1/0000000000.pcd";

/// The first udacity HDL-64E scan, range-filtered and voxelised to ~5000 points.
locus::PointCloud voxelisedHdl64Scan()
{
    locus::PointCloud scan = locus::test::readPcdXYZIBinary(locus::test::dataPath(kHdl64Scan));
    locus::RangeFilter().filter(scan);
    locus::AdaptiveVoxelFilterParams vp;
    vp.n_desired = 5000;
    locus::AdaptiveVoxelFilter vf(vp);
    locus::PointCloud out;
    vf.filter(scan, out);
    return out;
}
}  // namespace

TEST(NormalEstimator, BitIdenticalForOneAndTwoThreadsOnARealScan)
{
    LOCUS_REQUIRE_DATA(kHdl64Scan);
    locus::PointCloud a = voxelisedHdl64Scan();
    ASSERT_GT(a.size(), 4000u);
    locus::PointCloud b = a, c3 = a;
    locus::NormalEstimatorParams p1, p2, p3;
    p1.compute_curvature = p2.compute_curvature = true;
    p2.threads = 2;
    p3.threads = 3;
    locus::NormalEstimator n1(p1), n2(p2), n3(p3);
    n1.compute(a, Eigen::Vector3f(0, 0, 0));
    n2.compute(b, Eigen::Vector3f(0, 0, 0));
    n3.compute(c3, Eigen::Vector3f(0, 0, 0));
    EXPECT_EQ(n1.degenerateCount(), n2.degenerateCount());
    std::printf("HDL-64E voxelised to %zu points: %zu degenerate normals\n", a.size(),
                n1.degenerateCount());
    for (std::size_t i = 0; i < a.size(); i++)
    {
        EXPECT_EQ(a.nx[i], b.nx[i]);
        EXPECT_EQ(a.ny[i], b.ny[i]);
        EXPECT_EQ(a.nz[i], b.nz[i]);
        EXPECT_EQ(a.nx[i], c3.nx[i]);
        EXPECT_EQ(a.nz[i], c3.nz[i]);
        EXPECT_EQ(n1.curvature()[i], n2.curvature()[i]);
        // oriented towards the sensor at the origin
        EXPECT_GE(-(a.normald(i).dot(a.pointd(i))), 0.0);
    }
    std::vector<Eigen::Matrix3d> c1, c2;
    locus::computeNeighbourhoodCovariances(a, n1.tree(), 20, c1, 1);
    locus::computeNeighbourhoodCovariances(a, n1.tree(), 20, c2, 2);
    ASSERT_EQ(c1.size(), c2.size());
    for (std::size_t i = 0; i < c1.size(); i++) EXPECT_TRUE(c1[i] == c2[i]) << i;
    // A caller's persistent pool, used twice (its workers kept between calls): the same values.
    locus::ThreadPool pool(2);
    for (int call = 0; call < 2; call++)
    {
        std::vector<Eigen::Matrix3d> cp;
        locus::computeNeighbourhoodCovariances(a, n1.tree(), 20, cp, pool);
        ASSERT_EQ(cp.size(), c1.size());
        for (std::size_t i = 0; i < c1.size(); i++) EXPECT_TRUE(cp[i] == c1[i]) << i;
    }
    std::vector<Eigen::Matrix3d> bad;
    EXPECT_THROW(locus::computeNeighbourhoodCovariances(a, n1.tree(), 2, bad, pool), locus::Error);
}

TEST(NormalEstimator, TiltVarianceMatchesTheSpreadOfTheNormalsOverNoise)
{
    // One 20-point patch per trial (k = 20: every point's neighbourhood is the whole patch),
    // 0.6 m x 0.2 m so that both in-plane terms count, 1 cm noise along the normal. The
    // first-order prediction must match the observed mean squared tilt angle over the trials.
    const Eigen::Vector3d u = Eigen::Vector3d(1, 0, 0.3).normalized();
    const Eigen::Vector3d v = Eigen::Vector3d(0, 1, -0.5).normalized();
    const Eigen::Vector3d truth = u.cross(v).normalized();
    locus::NormalEstimatorParams p;
    p.tilt_variance = true;
    locus::NormalEstimator ne(p);
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> U(-0.5, 0.5);
    std::normal_distribution<double> G(0.0, 0.01);
    double observed = 0, predicted = 0;
    const int trials = 4000;
    for (int t = 0; t < trials; t++)
    {
        locus::PointCloud c;
        for (int i = 0; i < 20; i++)
        {
            const Eigen::Vector3d q = 0.6 * U(rng) * u + 0.2 * U(rng) * v + G(rng) * truth;
            c.push_back(float(q.x()), float(q.y()), float(q.z()));
        }
        ne.compute(c, (2.0 * truth).cast<float>());
        ASSERT_TRUE(c.hasTilt());
        const double a = angleDeg(c.normald(0), truth) * kDeg;
        observed += a * a;
        predicted += c.tilt[0];
    }
    const double ratio = predicted / observed;
    std::printf("tilt variance: predicted %.3e rad^2, observed %.3e rad^2 (ratio %.3f)\n",
                predicted / trials, observed / trials, ratio);
    EXPECT_GT(ratio, 0.7);
    EXPECT_LT(ratio, 1.3);
}

TEST(NormalEstimator, TiltOfACollinearNeighbourhoodIsLargeAndOffClearsTheChannel)
{
    // A single lidar ring seen on a wall (points on a line, 1 cm noise across it): its PCA
    // "normal" is a guess; a 1 m x 1 m patch with the same noise has a well-defined one.
    std::mt19937 rng(23);
    std::normal_distribution<double> G(0.0, 0.01);
    locus::PointCloud line;
    for (int i = 0; i < 20; i++) line.push_back(float(0.05 * i), float(G(rng)), float(G(rng)));
    locus::PointCloud plane = planePatch({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 20, 1.0, 0.01, 29);
    locus::NormalEstimatorParams p;
    p.tilt_variance = true;
    locus::NormalEstimator ne(p);
    ne.compute(line, Eigen::Vector3f(0, 0, 5));
    ne.compute(plane, Eigen::Vector3f(0, 0, 5));
    ASSERT_TRUE(line.hasTilt());
    ASSERT_TRUE(plane.hasTilt());
    std::printf("tilt variance: line %.3g rad^2, plane %.3g rad^2\n", line.tilt[0], plane.tilt[0]);
    EXPECT_GT(line.tilt[0], 0.02f);
    EXPECT_LE(line.tilt[0], locus::kMaxTilt);
    EXPECT_GT(line.tilt[0], 50.0f * plane.tilt[0]);
    EXPECT_GT(plane.tilt[0], 0.0f);
    locus::NormalEstimator plain;  // tilt_variance off: the channel is cleared
    plain.compute(plane, Eigen::Vector3f(0, 0, 5));
    EXPECT_TRUE(plane.tilt.empty());
    plane.checkConsistent();
}

TEST(NormalEstimator, RefineReplacesTheListedNormalsKeepingTheirSign)
{
    // A flat floor z = 0 whose points carry wrong normals (as if first seen far away): refine
    // gives the listed points (every 2nd) the plane's exact normal with the sign each had (every
    // 4th points down) and a small tilt; the others keep theirs. Threads do not change the result.
    locus::PointCloud floor = planePatch({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 400, 4.0, 0.0, 31);
    const Eigen::Vector3d tilted = Eigen::Vector3d(std::sin(10 * kDeg), 0, std::cos(10 * kDeg));
    floor.nx.assign(floor.size(), float(tilted.x()));
    floor.ny.assign(floor.size(), 0.0f);
    floor.nz.assign(floor.size(), float(tilted.z()));
    floor.tilt.assign(floor.size(), 0.5f);
    for (std::size_t i = 2; i < floor.size(); i += 4) floor.nz[i] = -floor.nz[i];
    std::vector<std::uint32_t> which;
    for (std::uint32_t i = 0; i < floor.size(); i += 2) which.push_back(i);
    locus::PointCloud threaded = floor;

    locus::NormalEstimatorParams p;
    p.tilt_variance = true;
    locus::KdTree tree;
    tree.build(&floor);
    EXPECT_EQ(locus::NormalEstimator(p).refine(floor, tree, which), which.size());
    for (std::size_t i = 0; i < floor.size(); i++)
    {
        if (i % 2 == 1)
        {
            EXPECT_EQ(floor.nx[i], float(tilted.x())) << i;
            EXPECT_EQ(floor.nz[i], float(tilted.z())) << i;
            EXPECT_EQ(floor.tilt[i], 0.5f) << i;
            continue;
        }
        EXPECT_NEAR(floor.nx[i], 0.0f, 1e-6) << i;
        EXPECT_NEAR(floor.ny[i], 0.0f, 1e-6) << i;
        EXPECT_NEAR(floor.nz[i], i % 4 == 2 ? -1.0f : 1.0f, 1e-6) << i;
        EXPECT_LT(floor.tilt[i], 1e-6f) << i;  // no spread along the normal: a sure plane
    }

    // A point whose own normal is better determined than the map's keeps it.
    locus::PointCloud sure = floor;
    sure.nx[0] = 0.1f;
    sure.nz[0] = std::sqrt(1.0f - 0.01f);
    sure.tilt[0] = 0.0f;
    locus::KdTree sureTree;
    sureTree.build(&sure);
    EXPECT_EQ(locus::NormalEstimator(p).refine(sure, sureTree, {0, 1}), 1u);  // 1: tilt 0.5
    EXPECT_NEAR(sure.nz[1], 1.0f, 1e-6);
    EXPECT_EQ(sure.nx[0], 0.1f);
    EXPECT_EQ(sure.tilt[0], 0.0f);

    p.threads = 3;
    locus::KdTree threadedTree;
    threadedTree.build(&threaded);
    locus::NormalEstimator(p).refine(threaded, threadedTree, which);
    EXPECT_EQ(threaded.nx, floor.nx);
    EXPECT_EQ(threaded.ny, floor.ny);
    EXPECT_EQ(threaded.nz, floor.nz);
    EXPECT_EQ(threaded.tilt, floor.tilt);
}

TEST(NormalEstimator, RefineWithKnownNeighboursIsBitIdenticalAndUsesTheRows)
{
    LOCUS_REQUIRE_DATA(kHdl64Scan);
    locus::PointCloud cloud = voxelisedHdl64Scan();
    ASSERT_GT(cloud.size(), 4000u);
    locus::NormalEstimatorParams p;
    p.support_radius = true;
    locus::NormalEstimator(p).compute(cloud, Eigen::Vector3f(0, 0, 0));
    // More local neighbourhoods (k 20 -> 12): refine takes a normal whose support is smaller.
    locus::NormalEstimatorParams rp = p;
    rp.k = 12;
    std::vector<std::uint32_t> which;
    for (std::uint32_t i = 0; i < cloud.size(); i += 3) which.push_back(i);
    locus::KdTree tree(&cloud);
    locus::PointCloud searched = cloud, reused = cloud, wrong = cloud;
    const locus::KdTree treeS(&searched), treeR(&reused), treeW(&wrong);  // one per copy
    const std::size_t changed = locus::NormalEstimator(rp).refine(searched, treeS, which);
    ASSERT_GT(changed, which.size() / 2);
    // Rows for every other listed point, found as the estimator would search.
    locus::KnownNeighbours known;
    known.reset(12, cloud.size());
    std::uint32_t idx[12];
    float d2[12];
    for (std::size_t j = 0; j < which.size(); j += 2)
    {
        const std::uint32_t i = which[j];
        const float q[3] = {cloud.x[i], cloud.y[i], cloud.z[i]};
        known.add(i, idx, d2, tree.knn(q, 12, idx, d2));
    }
    EXPECT_EQ(known.rows(), (which.size() + 1) / 2);
    EXPECT_EQ(locus::NormalEstimator(rp).refine(reused, treeR, which, known), changed);
    EXPECT_EQ(reused.nx, searched.nx);
    EXPECT_EQ(reused.ny, searched.ny);
    EXPECT_EQ(reused.nz, searched.nz);
    EXPECT_EQ(reused.support, searched.support);
    // The rows are what is used: a refined point with a row, given the neighbourhood of a point
    // 20 m away, ends up other than the search made it; every other point as searched.
    std::size_t ja = 0;
    while (ja < which.size() && searched.support[which[ja]] == cloud.support[which[ja]]) ja += 2;
    ASSERT_LT(ja, which.size());
    const std::uint32_t a = which[ja];
    std::uint32_t far = a;
    for (const std::uint32_t i : which)
        if ((cloud.pointd(i) - cloud.pointd(a)).norm() > 20.0)
        {
            far = i;
            break;
        }
    ASSERT_NE(far, a);
    const float qf[3] = {cloud.x[far], cloud.y[far], cloud.z[far]};
    known.add(a, idx, d2, tree.knn(qf, 12, idx, d2));  // replaces a's row
    EXPECT_EQ(known.rows(), (which.size() + 1) / 2);
    locus::NormalEstimator(rp).refine(wrong, treeW, which, known);
    EXPECT_NE(wrong.support[a], searched.support[a]);
    for (const std::uint32_t i : which)
    {
        if (i != a)
        {
            EXPECT_EQ(wrong.support[i], searched.support[i]) << i;
        }
    }
    // Rows for another k or another cloud are refused, naming both.
    locus::KnownNeighbours otherK;
    otherK.reset(20, cloud.size());
    EXPECT_THROW(locus::NormalEstimator(rp).refine(reused, treeR, which, otherK), locus::Error);
    locus::KnownNeighbours otherCloud;
    otherCloud.reset(12, cloud.size() + 1);
    EXPECT_THROW(locus::NormalEstimator(rp).refine(reused, treeR, which, otherCloud), locus::Error);
    EXPECT_THROW(known.add(std::uint32_t(cloud.size()), idx, d2, 20), locus::Error);
    EXPECT_THROW(known.add(0, idx, d2, 13), locus::Error);
    const std::uint32_t* ri = nullptr;
    const float* rd = nullptr;
    std::size_t rf = 0;
    EXPECT_FALSE(known.find(which[1], ri, rd, rf));
    ASSERT_TRUE(known.find(which[2], ri, rd, rf));
    EXPECT_EQ(rf, 12u);
}

TEST(NormalEstimator, SupportIsTheDistanceToTheFarthestNeighbour)
{
    // A 0.1 m grid on z = 0: an interior point's 5 nearest (itself included) are itself and its
    // 4 edge neighbours, at 0.1 m; a corner's are itself, 2 edge neighbours, the diagonal one and
    // one of the two at 0.2 m. Two points far above, alone within the radius: flagged, +inf.
    locus::PointCloud c;
    for (int i = 0; i < 10; i++)
        for (int j = 0; j < 10; j++) c.push_back(0.1f * float(i), 0.1f * float(j), 0.0f);
    c.push_back(0.0f, 0.0f, 10.0f);
    c.push_back(0.0f, 0.0f, 10.1f);
    locus::NormalEstimatorParams p;
    p.k = 5;
    p.support_radius = true;
    locus::NormalEstimator ne(p);
    ne.compute(c, Eigen::Vector3f(0.45f, 0.45f, 5.0f));
    ASSERT_TRUE(c.hasSupport());
    EXPECT_NEAR(c.support[5 * 10 + 5], 0.1f, 1e-6f);  // interior: 4 edge neighbours at 0.1 m
    EXPECT_NEAR(c.support[0], 0.2f, 1e-6f);           // corner
    p.k = 4;
    p.radius = 1.0;  // the two points above are alone within 1 m: fewer than 3 neighbours
    locus::NormalEstimator(p).compute(c, Eigen::Vector3f(0.45f, 0.45f, 5.0f));
    EXPECT_TRUE(std::isinf(c.support[100]));
    EXPECT_NEAR(c.support[11], 0.1f, 1e-6f);  // (0.1, 0.1): itself and 3 of its 4 at 0.1 m
    p.support_radius = false;
    locus::NormalEstimator(p).compute(c, Eigen::Vector3f(0.45f, 0.45f, 5.0f));
    EXPECT_TRUE(c.support.empty());
}

TEST(NormalEstimator, RefineWithRadiiKeepsTheMoreLocalNormal)
{
    // A floor z = 0 sampled every 0.1 m, whose points carry a 10 deg tilted normal with a tilt
    // variance of 0.1 from 1 m wide neighbourhoods. The grid's k = 5 neighbourhoods (0.1 m, an
    // exact plane: tilt 0) replace them, but for a point whose old neighbourhood was smaller
    // (0.05 m: more local) and one whose old tilt was already 0 (as well determined).
    locus::PointCloud floor;
    for (int i = 0; i < 20; i++)
        for (int j = 0; j < 20; j++) floor.push_back(0.1f * float(i), 0.1f * float(j), 0.0f);
    const std::size_t n = floor.size();
    floor.nx.assign(n, float(std::sin(10 * kDeg)));
    floor.ny.assign(n, 0.0f);
    floor.nz.assign(n, float(std::cos(10 * kDeg)));
    floor.tilt.assign(n, 0.1f);
    floor.support.assign(n, 1.0f);
    const std::uint32_t local = 5 * 20 + 5, wide = 10 * 20 + 10, unknown = 12 * 20 + 7,
                        sure = 15 * 20 + 3;
    floor.support[local] = 0.05f;  // smaller than any k = 5 grid neighbourhood (0.1 m)
    floor.support[unknown] = std::numeric_limits<float>::infinity();
    floor.tilt[sure] = 0.0f;
    locus::NormalEstimatorParams p;
    p.k = 5;
    p.tilt_variance = true;
    p.support_radius = true;
    locus::KdTree tree;
    tree.build(&floor);
    EXPECT_EQ(locus::NormalEstimator(p).refine(floor, tree, {local, wide, unknown, sure}), 2u);
    EXPECT_EQ(floor.nz[local], float(std::cos(10 * kDeg)));
    EXPECT_EQ(floor.support[local], 0.05f);
    EXPECT_EQ(floor.tilt[local], 0.1f);
    EXPECT_EQ(floor.nz[sure], float(std::cos(10 * kDeg)));
    EXPECT_EQ(floor.support[sure], 1.0f);
    for (const std::uint32_t i : {wide, unknown})
    {
        EXPECT_NEAR(floor.nx[i], 0.0f, 1e-6f) << i;
        EXPECT_NEAR(floor.nz[i], 1.0f, 1e-6f) << i;
        EXPECT_NEAR(floor.support[i], 0.1f, 1e-6f) << i;
        EXPECT_LT(floor.tilt[i], 1e-6f) << i;
    }
    // The same cloud without radii falls back to the tilts: the new tilt (0, a sure plane) is
    // smaller than 0.1, so the first three are replaced.
    floor.support.clear();
    floor.nx.assign(n, float(std::sin(10 * kDeg)));
    floor.nz.assign(n, float(std::cos(10 * kDeg)));
    floor.tilt.assign(n, 0.1f);
    EXPECT_EQ(locus::NormalEstimator(p).refine(floor, tree, {local, wide, unknown}), 3u);
    EXPECT_NEAR(floor.nz[local], 1.0f, 1e-6f);
}

TEST(NormalEstimator, RefineKeepsDegenerateNeighbourhoodsAndRejectsBadInput)
{
    locus::PointCloud line;
    for (int i = 0; i < 10; i++) line.push_back(float(0.1 * i), 0.0f, 0.0f);  // collinear
    line.nx.assign(10, 0.0f);
    line.ny.assign(10, 1.0f);
    line.nz.assign(10, 0.0f);
    line.tilt.assign(10, 0.25f);
    locus::NormalEstimatorParams p;
    p.tilt_variance = true;
    locus::KdTree tree;
    tree.build(&line);
    EXPECT_EQ(locus::NormalEstimator(p).refine(line, tree, {0, 5, 9}), 0u);
    for (int i = 0; i < 10; i++)
    {
        EXPECT_EQ(line.ny[i], 1.0f);
        EXPECT_EQ(line.tilt[i], 0.25f);
    }
    try
    {
        locus::NormalEstimator(p).refine(line, tree, {10});
        FAIL() << "an index past the cloud must be an error";
    }
    catch (const locus::Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("index 10"), std::string::npos) << e.what();
    }
    locus::PointCloud bare;
    for (int i = 0; i < 10; i++) bare.push_back(float(i), float(i % 3), 0.0f);
    locus::KdTree bareTree;
    bareTree.build(&bare);
    EXPECT_THROW(locus::NormalEstimator(p).refine(bare, bareTree, {0}), locus::Error);
    EXPECT_THROW(locus::NormalEstimator(p).refine(line, bareTree, {0}), locus::Error);  // tree
}
