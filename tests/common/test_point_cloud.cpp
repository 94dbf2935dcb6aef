#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/common/PointCloud.h>

#include <Eigen/Geometry>

TEST(PointCloud, TransformMovesPointsAndRotatesNormals)
{
    locus::PointCloud c;
    c.push_back(1, 0, 0);
    c.nx = {0};
    c.ny = {0};
    c.nz = {1};
    const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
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
