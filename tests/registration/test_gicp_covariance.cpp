#include <gtest/gtest.h>
#include <locus/registration/GicpCovariance.h>
#include <locus/registration/Se3Manifold.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <random>

TEST(GicpCovariance, ClosedFormEqualsEigenConstruction)
{
    const double eps = 1e-3;
    std::mt19937 rng(3);
    std::normal_distribution<double> N(0, 1);
    std::vector<Eigen::Vector3d> normals = {
        {1, 0, 0},  // n_z = 0: the paper's u2 = normalize(1, 0, -n_x/n_z) is singular here
        {0, 1, 0},
        {0, 0, 1},  // n_z = 1
        Eigen::Vector3d(1, 1, 0).normalized()};
    for (int i = 0; i < 20; i++)
        normals.push_back(Eigen::Vector3d(N(rng), N(rng), N(rng)).normalized());
    for (const auto& n : normals)
    {
        const Eigen::Matrix3d C = locus::covarianceFromNormal(n, eps);
        const Eigen::Matrix3d Cb = locus::covarianceFromNormalByBasis(n, eps);
        EXPECT_LT((C - Cb).norm(), 1e-12) << n.transpose();
        // eigen-structure: eps along n, 1 in the plane
        EXPECT_NEAR(n.dot(C * n), eps, 1e-12);
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
        EXPECT_NEAR(es.eigenvalues()(0), eps, 1e-12);
        EXPECT_NEAR(es.eigenvalues()(1), 1.0, 1e-12);
        EXPECT_NEAR(es.eigenvalues()(2), 1.0, 1e-12);
    }
}

TEST(GicpCovariance, RegularizedNeighbourhoodCovariance)
{
    // A flat neighbourhood on z = 0 with anisotropic spread: eigenvalues become (eps, 1, 1) with
    // the eps direction along z.
    Eigen::Matrix3d S = Eigen::Vector3d(4.0, 0.5, 1e-6).asDiagonal();
    const Eigen::Matrix3d C = locus::regularizeCovariance(S, 1e-3);
    EXPECT_LT((C - Eigen::Vector3d(1, 1, 1e-3).asDiagonal().toDenseMatrix()).norm(), 1e-12);
}

TEST(Se3Manifold, PlusMinusAreInverse)
{
    locus::Se3Manifold M;
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
    const double x[7] = {1, -2, 0.5, q.x(), q.y(), q.z(), q.w()};
    const double d[6] = {0.1, 0.2, -0.3, 0.05, -0.02, 0.3};
    double y[7], back[6];
    ASSERT_TRUE(M.Plus(x, d, y));
    ASSERT_TRUE(M.Minus(y, x, back));
    for (int i = 0; i < 6; i++) EXPECT_NEAR(back[i], d[i], 1e-12);
    // PlusJacobian matches a numerical derivative of Plus at delta = 0.
    double J[42];
    M.PlusJacobian(x, J);
    for (int c = 0; c < 6; c++)
    {
        double dp[6] = {0, 0, 0, 0, 0, 0}, dm[6] = {0, 0, 0, 0, 0, 0}, yp[7], ym[7];
        dp[c] = 1e-6;
        dm[c] = -1e-6;
        M.Plus(x, dp, yp);
        M.Plus(x, dm, ym);
        for (int r = 0; r < 7; r++) EXPECT_NEAR(J[r * 6 + c], (yp[r] - ym[r]) / 2e-6, 1e-7);
    }
    // MinusJacobian is a left inverse of PlusJacobian.
    double Jm[42];
    M.MinusJacobian(x, Jm);
    Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> P(J);
    Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> Q(Jm);
    EXPECT_LT(((Q * P) - Eigen::Matrix<double, 6, 6>::Identity()).norm(), 1e-12);
}
