#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/eval/Umeyama.h>

#include <Eigen/Geometry>
#include <random>

namespace
{
Eigen::Matrix3Xd randomPoints(std::mt19937& rng, int n)
{
    std::uniform_real_distribution<double> u(-10.0, 10.0);
    Eigen::Matrix3Xd P(3, n);
    for (int i = 0; i < n; i++) P.col(i) = Eigen::Vector3d(u(rng), u(rng), u(rng));
    return P;
}

Eigen::Matrix3d randomRotation(std::mt19937& rng)
{
    std::normal_distribution<double> g(0.0, 1.0);
    return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
}
}  // namespace

TEST(EvalUmeyama, RecoversRandomSE3)
{
    std::mt19937 rng(42);
    for (int trial = 0; trial < 5; trial++)
    {
        const Eigen::Matrix3d R = randomRotation(rng);
        const Eigen::Vector3d t(3.0 * trial - 4.0, 17.5, -2.25);
        const Eigen::Matrix3Xd src = randomPoints(rng, 50);
        const Eigen::Matrix3Xd dst = (R * src).colwise() + t;
        const auto fit = locus::umeyama(src, dst, false);
        EXPECT_FALSE(fit.degenerate);
        EXPECT_LT((fit.transform.R - R).norm(), 1e-9) << "trial " << trial;
        EXPECT_LT((fit.transform.t - t).norm(), 1e-9) << "trial " << trial;
        EXPECT_EQ(fit.transform.s, 1.0);
    }
}

TEST(EvalUmeyama, RecoversRandomSim3)
{
    std::mt19937 rng(7);
    const Eigen::Matrix3d R = randomRotation(rng);
    const Eigen::Vector3d t(-1.0, 2.0, 30.0);
    const double s = 2.5;
    const Eigen::Matrix3Xd src = randomPoints(rng, 40);
    const Eigen::Matrix3Xd dst = (s * R * src).colwise() + t;
    const auto fit = locus::umeyama(src, dst, true);
    EXPECT_NEAR(fit.transform.s, s, 1e-12);
    EXPECT_LT((fit.transform.R - R).norm(), 1e-9);
    EXPECT_LT((fit.transform.t - t).norm(), 1e-9);
    EXPECT_LT((fit.transform.apply(src.col(3)) - dst.col(3)).norm(), 1e-9);
}

TEST(EvalUmeyama, NoisyFitIsTheLeastSquaresMinimum)
{
    // On noisy data the answer is not the generating transform: it minimises
    // sum_i |dst_i - (s R src_i + t)|^2, so any small change of rotation, translation or scale (and
    // the generating transform itself) costs more.
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.3);
    const Eigen::Matrix3d R = randomRotation(rng);
    const Eigen::Vector3d t(1, 2, 3);
    const Eigen::Matrix3Xd src = randomPoints(rng, 30);
    Eigen::Matrix3Xd dst = (1.3 * R * src).colwise() + t;
    for (int i = 0; i < dst.cols(); i++)
        dst.col(i) += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const auto cost = [&](const locus::Similarity3& T)
    {
        double c = 0;
        for (int i = 0; i < src.cols(); i++) c += (dst.col(i) - T.apply(src.col(i))).squaredNorm();
        return c;
    };
    for (bool withScale : {false, true})
    {
        const locus::Similarity3 fit = locus::umeyama(src, dst, withScale).transform;
        const double best = cost(fit);
        locus::Similarity3 generating;
        generating.R = R;
        generating.t = t;
        generating.s = withScale ? 1.3 : 1.0;
        EXPECT_LT(best, cost(generating)) << "withScale " << withScale;
        for (int k = 0; k < 3; k++)
            for (double step : {-1e-4, 1e-4})
            {
                locus::Similarity3 T = fit;
                T.R = Eigen::AngleAxisd(step, Eigen::Vector3d::Unit(k)).toRotationMatrix() * fit.R;
                EXPECT_GT(cost(T), best)
                    << "rotation about axis " << k << ", withScale " << withScale;
                T = fit;
                T.t += step * Eigen::Vector3d::Unit(k);
                EXPECT_GT(cost(T), best)
                    << "translation along " << k << ", withScale " << withScale;
            }
        if (withScale)
        {
            for (double f : {1.0 - 1e-4, 1.0 + 1e-4})
            {
                locus::Similarity3 T = fit;
                T.s *= f;
                EXPECT_GT(cost(T), best) << "scale x " << f;
            }
        }
        else
        {
            EXPECT_EQ(fit.s, 1.0);
        }
    }
}

TEST(EvalUmeyama, MirroredPointsGiveProperRotation)
{
    // dst is a mirror image of src: the best orthogonal matrix is a reflection, which Umeyama's
    // S = diag(1, 1, -1) correction must exclude.
    std::mt19937 rng(11);
    const Eigen::Matrix3Xd src = randomPoints(rng, 20);
    const Eigen::Matrix3Xd dst = Eigen::Vector3d(1, 1, -1).asDiagonal() * src;
    const auto fit = locus::umeyama(src, dst, false);
    EXPECT_NEAR(fit.transform.R.determinant(), 1.0, 1e-12);
    EXPECT_LT((fit.transform.R * fit.transform.R.transpose() - Eigen::Matrix3d::Identity()).norm(),
              1e-12);
}

TEST(EvalUmeyama, DegenerateAndBadInput)
{
    Eigen::Matrix3Xd line(3, 4);
    line << 0, 1, 2, 3, 0, 0, 0, 0, 0, 0, 0, 0;
    EXPECT_TRUE(locus::umeyama(line, line, false).degenerate);
    Eigen::Matrix3Xd same = Eigen::Matrix3Xd::Ones(3, 4);
    EXPECT_THROW(locus::umeyama(same, same, true), locus::Error);  // scale undefined
    EXPECT_THROW(locus::umeyama(line, Eigen::Matrix3Xd(3, 3), false), locus::Error);
    EXPECT_THROW(locus::umeyama(Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xd(3, 0), false),
                 locus::Error);
}
