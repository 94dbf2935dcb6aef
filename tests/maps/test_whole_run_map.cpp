// WholeRunMap: one point (the first) per voxel, clouds placed at their poses, normals carried,
// and the max_points bound kept by coarsening.
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/maps/WholeRunMap.h>

#include <cmath>

namespace
{
locus::PointCloud grid(int n, float step, bool normals)
{
    locus::PointCloud c;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
        {
            c.push_back(step * (i + 0.5f), step * (j + 0.5f), 0.05f);
            if (normals)
            {
                c.nx.push_back(0);
                c.ny.push_back(0);
                c.nz.push_back(1);
            }
        }
    return c;
}
}  // namespace

TEST(WholeRunMap, KeepsTheFirstPointOfEachVoxelAtItsPose)
{
    locus::WholeRunMap map({0.5, 100000});
    locus::PointCloud a;
    a.push_back(0.1f, 0.1f, 0.1f);
    a.push_back(0.2f, 0.2f, 0.2f);  // same voxel as the first: dropped
    a.push_back(0.6f, 0.1f, 0.1f);  // the next voxel along x
    map.insert(a, Eigen::Isometry3d::Identity());
    ASSERT_EQ(map.size(), 2u);
    EXPECT_FLOAT_EQ(map.points().x[0], 0.1f);
    EXPECT_FLOAT_EQ(map.points().x[1], 0.6f);
    // The same cloud 10 m further along y: new voxels, placed by the pose.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0, 10, 0);
    map.insert(a, T);
    ASSERT_EQ(map.size(), 4u);
    EXPECT_FLOAT_EQ(map.points().y[2], 10.1f);
    // Again at the first pose: every voxel is taken, nothing is added.
    map.insert(a, Eigen::Isometry3d::Identity());
    EXPECT_EQ(map.size(), 4u);
    EXPECT_FALSE(map.points().hasNormals());
    EXPECT_EQ(map.coarsenings(), 0u);
}

TEST(WholeRunMap, RotatesNormalsWithTheirPoints)
{
    locus::WholeRunMap map({0.2, 100000});
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    map.insert(grid(3, 1.0f, true), T);
    ASSERT_EQ(map.size(), 9u);
    ASSERT_TRUE(map.points().hasNormals());
    EXPECT_NEAR(map.points().ny[0], -1.0f, 1e-6);  // z rotated by +90 deg about x -> -y
    EXPECT_NEAR(map.points().nz[0], 0.0f, 1e-6);
}

TEST(WholeRunMap, CoarsensInsteadOfGrowingPastItsBound)
{
    // 100 x 100 points 0.1 m apart on a plane, 0.1 m voxels: 10 000 cells; bound 1000.
    locus::WholeRunMap map({0.1, 1000});
    map.insert(grid(100, 0.1f, false), Eigen::Isometry3d::Identity());
    // 0.2 m: 2500 > 1000; 0.4 m: 625 (25 x 25 cells over the 10 m square).
    EXPECT_EQ(map.coarsenings(), 2u);
    EXPECT_DOUBLE_EQ(map.resolution(), 0.4);
    EXPECT_EQ(map.size(), 625u);
    // More of the same place adds nothing; a new place adds at the coarse resolution.
    map.insert(grid(100, 0.1f, false), Eigen::Isometry3d::Identity());
    EXPECT_EQ(map.size(), 625u);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0, 0, 5);
    map.insert(grid(100, 0.1f, false), T);
    EXPECT_LE(map.size(), 1000u);
    EXPECT_EQ(map.coarsenings(), 3u);  // 1250 > 1000 at 0.4 m -> 0.8 m: 13 x 13 x 2 = 338
    EXPECT_EQ(map.size(), 338u);
}

TEST(WholeRunMap, InvalidParametersAreNamed)
{
    EXPECT_THROW(locus::WholeRunMap({0.0, 100000}), locus::Error);
    EXPECT_THROW(locus::WholeRunMap({std::nan(""), 100000}), locus::Error);
    EXPECT_THROW(locus::WholeRunMap({0.2, 10}), locus::Error);
    locus::WholeRunMap map({0.2, 100000});
    locus::PointCloud bad;
    bad.push_back(std::nanf(""), 0, 0);
    bad.push_back(1e30f, 0, 0);  // beyond the grid: saturates, no undefined behaviour
    map.insert(bad, Eigen::Isometry3d::Identity());
    EXPECT_EQ(map.size(), 1u);
}
