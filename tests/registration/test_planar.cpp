// Planar mode (issue 16): SE(2) registration of 2D-laser-like scans, with normals in the plane.
#include <gtest/gtest.h>
#include <locus/preprocess/NormalEstimator.h>
#include <locus/registration/Registration.h>
#include <locus/registration/RegistrationTarget.h>
#include <locus/registration/Se3Manifold.h>

#include <Eigen/Geometry>
#include <cmath>

namespace
{
/// A 2D laser's view of a room (12 x 8 m, a pillar, an alcove): 720 rays over 360 deg from `at`
/// (x, y, yaw) in the plane z = 0.3, as a cloud in the sensor frame.
locus::PointCloud laser(const Eigen::Vector3d& at)
{
    locus::PointCloud c;
    for (int i = 0; i < 720; i++)
    {
        const double a = at.z() + i * M_PI / 360;
        const Eigen::Vector2d d(std::cos(a), std::sin(a)), o(at.x(), at.y());
        double best = 1e9;
        // walls x = +-6, y = +-4 (alcove: y = 5 for 1 < x < 3)
        for (const double wx : {-6.0, 6.0})
            if (std::abs(d.x()) > 1e-9)
            {
                const double t = (wx - o.x()) / d.x();
                if (t > 0 && std::abs(o.y() + t * d.y()) <= 4) best = std::min(best, t);
            }
        for (const double wy : {-4.0, 4.0, 5.0})
            if (std::abs(d.y()) > 1e-9)
            {
                const double t = (wy - o.y()) / d.y();
                const double x = o.x() + t * d.x();
                const bool alcove = x > 1 && x < 3;
                if (t > 0 && std::abs(x) <= 6 && ((wy == 5.0) == alcove)) best = std::min(best, t);
            }
        // pillar: circle of radius 0.4 at (-2, 1)
        const Eigen::Vector2d m = o - Eigen::Vector2d(-2, 1);
        const double b = m.dot(d), disc = b * b - (m.squaredNorm() - 0.16);
        if (disc > 0 && -b - std::sqrt(disc) > 0) best = std::min(best, -b - std::sqrt(disc));
        if (best > 50) continue;
        const double la = i * M_PI / 360;  // the ray in the sensor frame
        c.push_back(float(best * std::cos(la)), float(best * std::sin(la)), 0.3f);
    }
    return c;
}

Eigen::Isometry3d se2(double x, double y, double yaw)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, 0);
    return T;
}
}  // namespace

TEST(Planar, NormalsOfA2DScanLieInThePlaneAcrossTheWalls)
{
    locus::PointCloud c = laser(Eigen::Vector3d(0, 0, 0));
    locus::NormalEstimatorParams p;
    p.planar = true;
    locus::NormalEstimator(p).compute(c, Eigen::Vector3f(0, 0, 0.3f));
    std::size_t wall = 0;
    for (std::size_t i = 0; i < c.size(); i++)
    {
        EXPECT_EQ(c.nz[i], 0.0f);
        // On the wall x = 6 (away from corners) the normal is -x (towards the sensor).
        if (c.x[i] > 5.99f && std::abs(c.y[i]) < 3.0f)
        {
            EXPECT_NEAR(c.nx[i], -1.0f, 1e-5);
            wall++;
        }
    }
    EXPECT_GT(wall, 50u);
    // The 3D estimator cannot: neighbours along a wall are collinear, so it flags them and falls
    // back to the direction of the viewpoint (the reason for the planar estimator).
    locus::PointCloud d = laser(Eigen::Vector3d(0, 0, 0));
    locus::NormalEstimator e3;
    e3.compute(d, Eigen::Vector3f(0, 0, 1.0f));
    EXPECT_GT(e3.degenerateCount(), d.size() / 2);
}

TEST(Planar, RegistrationRecoversAnSe2MotionAndKeepsTheRestFixed)
{
    const Eigen::Isometry3d truth = se2(0.4, -0.25, 0.15);
    locus::PointCloud target = laser(Eigen::Vector3d(0, 0, 0));
    locus::PointCloud source = laser(Eigen::Vector3d(0.4, -0.25, 0.15));
    locus::NormalEstimatorParams np;
    np.planar = true;
    locus::NormalEstimator ne(np);
    ne.compute(target, Eigen::Vector3f(0, 0, 0.3f));
    ne.compute(source, Eigen::Vector3f(0, 0, 0.3f));
    const locus::CloudTarget t(target);
    locus::RegistrationParams rp;
    rp.planar = true;
    rp.maxIterations = 40;
    locus::Registration reg;
    // A guess with roll, pitch and height error: levelled first, z kept.
    Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
    guess.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const auto r = reg.align(source, t, guess, rp);
    ASSERT_TRUE(r.valid);
    EXPECT_LT((r.T.translation() - truth.translation()).norm(), 1e-3);
    EXPECT_NEAR(Eigen::AngleAxisd(r.T.linear() * truth.linear().transpose()).angle(), 0.0, 1e-4);
    EXPECT_EQ(r.T.translation().z(), 0.0);
    EXPECT_NEAR(r.T.linear()(2, 2), 1.0, 1e-12);  // level
    for (const int k : {2, 3, 4})
        for (int j = 0; j < 6; j++) EXPECT_EQ(r.covariance(k, j), 0.0);
    EXPECT_GT(r.covariance(0, 0), 0.0);
    EXPECT_GT(r.covariance(5, 5), 0.0);
    EXPECT_LT(r.conditionNumber, 100.0);  // a room constrains both planar directions
}

TEST(Planar, PlanarManifoldIsTheSe2RestrictionOfSe3)
{
    locus::PlanarSe3Manifold P;
    locus::Se3Manifold M;
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
    const double x[7] = {1, -2, 0.5, q.x(), q.y(), q.z(), q.w()};
    const double d[3] = {0.1, 0.2, 0.3}, full[6] = {0.1, 0.2, 0, 0, 0, 0.3};
    double y[7], yFull[7], back[3];
    ASSERT_TRUE(P.Plus(x, d, y));
    ASSERT_TRUE(M.Plus(x, full, yFull));
    for (int i = 0; i < 7; i++) EXPECT_EQ(y[i], yFull[i]);
    EXPECT_EQ(y[2], 0.5);  // z unchanged
    ASSERT_TRUE(P.Minus(y, x, back));
    for (int i = 0; i < 3; i++) EXPECT_NEAR(back[i], d[i], 1e-12);
    double J[21];
    P.PlusJacobian(x, J);
    for (int c = 0; c < 3; c++)
    {
        double dp[3] = {0, 0, 0}, dm[3] = {0, 0, 0}, yp[7], ym[7];
        dp[c] = 1e-6;
        dm[c] = -1e-6;
        P.Plus(x, dp, yp);
        P.Plus(x, dm, ym);
        for (int r = 0; r < 7; r++) EXPECT_NEAR(J[r * 3 + c], (yp[r] - ym[r]) / 2e-6, 1e-7);
    }
}
