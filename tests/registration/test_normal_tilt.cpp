// RegistrationParams::normalTilt: covariances widened by each normal's own tilt variance.
#include <gtest/gtest.h>
#include <locus/registration/GicpCovariance.h>
#include <locus/registration/Registration.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>

#include "synthetic_scene.h"

namespace
{
using locus::Registration;
using locus::RegistrationParams;

}  // namespace

TEST(NormalTilt, CovarianceWidensAlongTheNormalByTiltTimesTheSquaredOffset)
{
    const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    const double eps = 1e-3;
    EXPECT_TRUE(locus::covarianceFromTiltedNormal(n, eps, 0.0, 4.0) ==
                locus::covarianceFromNormal(n, eps));
    const Eigen::Matrix3d C = locus::covarianceFromTiltedNormal(n, eps, 0.2, 0.09);
    EXPECT_NEAR(n.dot(C * n), eps + 0.2 * 0.09, 1e-15);
    const Eigen::Vector3d u = n.cross(Eigen::Vector3d::UnitX()).normalized();
    EXPECT_NEAR(u.dot(C * u), 1.0, 1e-15);  // in the plane: unchanged
    // an unknown normal far away: isotropic, no direction preferred
    EXPECT_TRUE(locus::covarianceFromTiltedNormal(n, eps, 1.0, 4.0)
                    .isApprox(Eigen::Matrix3d::Identity(), 1e-15));
}

TEST(NormalTilt, TheWideningBoundsTheDistanceErrorOfTiltedNormals)
{
    // Normals drawn off n by a Gaussian tilt of variance t (about random axes): the variance of
    // the plane distance they give a point at offset d stays within t |d|^2, for small and large
    // tilts and for offsets along the normal, in the plane and between.
    std::mt19937 rng(41);
    std::normal_distribution<double> G(0.0, 1.0);
    const Eigen::Vector3d n = Eigen::Vector3d(0.1, 0.2, 1.0).normalized();
    for (const double t : {1e-4, 1e-2, 0.3, 1.0})
        for (const Eigen::Vector3d& d : {Eigen::Vector3d(0.2 * n), Eigen::Vector3d(0.3, -0.1, 0.0),
                                         Eigen::Vector3d(0.1, 0.2, 0.3)})
        {
            double sum = 0, sum2 = 0;
            const int trials = 20000;
            for (int k = 0; k < trials; k++)
            {
                const Eigen::Vector3d axis =
                    n.cross(Eigen::Vector3d(G(rng), G(rng), G(rng))).normalized();
                const Eigen::Vector3d nt =
                    Eigen::AngleAxisd(std::sqrt(t) * G(rng), axis).toRotationMatrix() * n;
                const double e = (nt - n).dot(d);
                sum += e;
                sum2 += e * e;
            }
            const double var = sum2 / trials - (sum / trials) * (sum / trials);
            EXPECT_LE(var, t * d.squaredNorm()) << "tilt " << t << ", |d| " << d.norm();
            EXPECT_GT(var, 0.0);
        }
}

TEST(NormalTilt, ZeroOrAbsentTiltsGiveTheLocusCovariancesExactly)
{
    locus::PointCloud target = locus::test::syntheticRoom(5, 300);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.2, -0.1, 0.05);
    locus::PointCloud source;
    const Eigen::Isometry3d Ti = T.inverse();
    locus::transformCloud(target, Ti.linear(), Ti.translation(), source);
    Registration reg(1);
    RegistrationParams p;
    locus::CloudTarget tgt0(target);
    const auto off = reg.align(source, tgt0, Eigen::Isometry3d::Identity(), p);
    p.normalTilt = true;
    const auto noChannel = reg.align(source, tgt0, Eigen::Isometry3d::Identity(), p);
    target.tilt.assign(target.size(), 0.0f);
    source.tilt.assign(source.size(), 0.0f);
    locus::CloudTarget tgt1(target);
    const auto zeros = reg.align(source, tgt1, Eigen::Isometry3d::Identity(), p);
    ASSERT_TRUE(off.valid);
    for (const auto* r : {&noChannel, &zeros})
    {
        EXPECT_TRUE(r->T.matrix() == off.T.matrix());
        EXPECT_TRUE(r->hessian == off.hessian);
        EXPECT_EQ(r->iterations, off.iterations);
    }
    EXPECT_LT((off.T.translation() - T.translation()).norm(), 1e-4);
}
