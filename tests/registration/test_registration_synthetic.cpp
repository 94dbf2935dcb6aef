#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/preprocess/NormalEstimator.h>
#include <locus/registration/GicpCovariance.h>
#include <locus/registration/Registration.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>

#include "synthetic_scene.h"

namespace
{
using locus::Registration;
using locus::RegistrationParams;
using locus::ResidualType;

Eigen::Isometry3d knownMotion()
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() =
        Eigen::AngleAxisd(0.12, Eigen::Vector3d(0.1, -0.2, 1.0).normalized()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.35, -0.2, 0.05);
    return T;
}

double rotErrDeg(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B)
{
    return Eigen::AngleAxisd(A.linear().transpose() * B.linear()).angle() * 180.0 / M_PI;
}

/// 3000 random samples (seed) of two walls at y = +-2 (normals +-y) and a floor at z = -1
/// (normal z), x in [-10, 10]: a featureless corridor along x.
locus::PointCloud wallsAndFloorAlongX(unsigned seed)
{
    locus::PointCloud c;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> U(-10, 10), V(-1, 2);
    for (int i = 0; i < 3000; i++)
    {
        const int wall = i % 3;
        const float x = U(rng), h = V(rng);
        if (wall < 2)
            c.push_back(x, wall ? 2.f : -2.f, h);
        else
            c.push_back(x, h, -1.f);
        c.nx.push_back(0);
        c.ny.push_back(wall == 0 ? 1.f : wall == 1 ? -1.f : 0.f);
        c.nz.push_back(wall == 2 ? 1.f : 0.f);
    }
    return c;
}

// The source is the target scene seen from a pose T: source = T^-1 * target. Registration from
// identity must return T_target_source = T.
struct Scene
{
    locus::PointCloud target, source;
    Eigen::Isometry3d T;
    Scene()
    {
        target = locus::test::syntheticRoom(5, 500);
        T = knownMotion();
        const Eigen::Isometry3d Ti = T.inverse();
        locus::transformCloud(target, Ti.linear(), Ti.translation(), source);
    }
};
}  // namespace

class RegistrationSynthetic : public ::testing::TestWithParam<ResidualType>
{
};

TEST_P(RegistrationSynthetic, RecoversKnownTransformTo1e4)
{
    Scene s;
    locus::CloudTarget target(s.target);
    std::vector<Eigen::Matrix3d> covs;
    if (GetParam() == ResidualType::ClassicGicp)
    {
        // exact plane covariances of the synthetic scene (classic GICP takes them from the caller)
        for (std::size_t i = 0; i < s.source.size(); i++)
            covs.push_back(locus::covarianceFromNormal(s.source.normald(i), 1e-3));
    }
    RegistrationParams p;
    p.residual = GetParam();
    p.maxCorrespondenceDistance = 1.0;
    p.maxIterations = 50;
    p.transformationEpsilon = 1e-7;
    Registration reg(1);
    const locus::RegistrationSource source = covs.empty()
                                                 ? locus::RegistrationSource(s.source)
                                                 : locus::RegistrationSource(s.source, covs);
    const auto r = reg.align(source, target, Eigen::Isometry3d::Identity(), p);
    ASSERT_TRUE(r.valid);
    EXPECT_TRUE(r.converged);
    EXPECT_LT((r.T.translation() - s.T.translation()).norm(), 1e-4)
        << r.T.translation().transpose();
    EXPECT_LT(rotErrDeg(r.T, s.T), 1e-4 * 180 / M_PI);
    EXPECT_GT(r.inlierRatio, 0.99);
    EXPECT_LT(r.meanDistance, 1e-4);
    // well-conditioned room: every translation direction observed
    EXPECT_LT(r.conditionNumber, 100.0);
}

INSTANTIATE_TEST_SUITE_P(AllResiduals, RegistrationSynthetic,
                         ::testing::Values(ResidualType::NormalGicp, ResidualType::ClassicGicp,
                                           ResidualType::PointToPlane),
                         [](const ::testing::TestParamInfo<ResidualType>& pi)
                         { return std::string(locus::toString(pi.param)); });

TEST(Registration, IdenticalResultsForOneAndTwoThreads)
{
    Scene s;
    locus::CloudTarget target(s.target);
    RegistrationParams p;
    Registration r1(1), r2(2);
    const auto a = r1.align(s.source, target, Eigen::Isometry3d::Identity(), p);
    const auto b = r2.align(s.source, target, Eigen::Isometry3d::Identity(), p);
    EXPECT_EQ(a.iterations, b.iterations);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) EXPECT_EQ(a.T.matrix()(i, j), b.T.matrix()(i, j));
    EXPECT_EQ(a.finalCost, b.finalCost);
}

TEST(Registration, WithoutSummaryTheSamePoseAndNoCovariance)
{
    // summarize = false (the recovery hypotheses): the same iterations and pose, with and without
    // convergence, and none of the summary (cost, inlier ratio, covariance) computed.
    Scene s;
    locus::CloudTarget target(s.target);
    for (int iterations : {2, 50})
    {
        RegistrationParams p;
        p.maxIterations = iterations;
        p.transformationEpsilon = 1e-7;
        RegistrationParams bare = p;
        bare.summarize = false;
        Registration reg(1);
        const auto full = reg.align(s.source, target, Eigen::Isometry3d::Identity(), p);
        const auto r = reg.align(s.source, target, Eigen::Isometry3d::Identity(), bare);
        ASSERT_TRUE(full.valid);
        ASSERT_TRUE(r.valid);
        EXPECT_EQ(r.iterations, full.iterations);
        EXPECT_EQ(r.converged, full.converged);
        EXPECT_EQ(r.converged, iterations == 50);
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) EXPECT_EQ(r.T.matrix()(i, j), full.T.matrix()(i, j));
        EXPECT_GT(full.finalCost, 0.0);
        EXPECT_GT(full.inlierRatio, 0.9);
        EXPECT_EQ(r.finalCost, 0.0);
        EXPECT_EQ(r.inlierRatio, 0.0);
        EXPECT_TRUE(r.covariance.isIdentity());
        EXPECT_FALSE(full.covariance.isIdentity());
    }
}

TEST(Registration, TunnelIsReportedDegenerate)
{
    // A long square corridor along x with no features: translation along x is unobservable.
    std::mt19937 rng(2);
    locus::PointCloud c;
    locus::test::sampleBox(c, {-200, -2, -1.5f}, {200, 2, 2.5f}, 3000, true, rng);
    locus::PointCloud tunnel;  // keep the side walls, floor and ceiling only within |x| < 15
    for (std::size_t i = 0; i < c.size(); i++)
        if (std::abs(c.x[i]) < 15)
        {
            tunnel.push_back(c.x[i], c.y[i], c.z[i]);
            tunnel.nx.push_back(c.nx[i]);
            tunnel.ny.push_back(c.ny[i]);
            tunnel.nz.push_back(c.nz[i]);
        }
    locus::CloudTarget target(tunnel);
    Registration reg(1);
    const auto r = reg.align(tunnel, target, Eigen::Isometry3d::Identity(), RegistrationParams());
    ASSERT_TRUE(r.valid);
    // With eps = 1e-3 the in-plane GICP weight is ~1/500 of the normal one, so even a perfectly
    // featureless tunnel keeps a condition number near 500 (the room above stays below 100).
    EXPECT_GT(r.conditionNumber, 300.0);
    EXPECT_GT(std::abs(r.weakestTranslationDirection.x()), 0.99);
}

TEST(Registration, MotionPriorHoldsOnlyTheWeakDirection)
{
    // Featureless corridor along x: the lidar fixes y, z and the rotation, not x. A motion prior
    // that is wrong by 0.1 m along x and 0.03 m along y must give x from the prior and y from the
    // geometry.
    std::mt19937 rng(3);
    locus::PointCloud c;
    locus::test::sampleBox(c, {-200, -2, -1.5f}, {200, 2, 2.5f}, 4000, true, rng);
    locus::PointCloud tunnel;
    for (std::size_t i = 0; i < c.size(); i++)
        if (std::abs(c.x[i]) < 15)
        {
            tunnel.push_back(c.x[i], c.y[i], c.z[i]);
            tunnel.nx.push_back(c.nx[i]);
            tunnel.ny.push_back(c.ny[i]);
            tunnel.nz.push_back(c.nz[i]);
        }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.3, 0.05, 0.0);
    locus::PointCloud source;
    const Eigen::Isometry3d Ti = T.inverse();
    locus::transformCloud(tunnel, Ti.linear(), Ti.translation(), source);
    locus::CloudTarget target(tunnel);

    Eigen::Isometry3d prior = T;
    prior.translation() += Eigen::Vector3d(0.1, 0.03, 0.0);
    RegistrationParams p;
    locus::RegistrationPriors priors;
    priors.motion = locus::PosePrior{prior, 0.01, 0.005};
    Registration reg(1);
    const auto r = reg.align(source, target, prior, p, priors);
    ASSERT_TRUE(r.valid);
    EXPECT_NEAR(r.T.translation().x(), prior.translation().x(), 0.02);  // weak: the prior's
    EXPECT_NEAR(r.T.translation().y(), T.translation().y(), 0.003);     // strong: the lidar's
    EXPECT_NEAR(r.T.translation().z(), T.translation().z(), 0.003);
    EXPECT_LT(rotErrDeg(r.T, T), 0.05);
    // The posterior covariance along x is about the prior's variance, far below it along y.
    EXPECT_NEAR(std::sqrt(r.covariance(0, 0)), 0.01, 0.004);
    EXPECT_LT(r.covariance(1, 1), 0.1 * r.covariance(0, 0));

    // A prior that is very loose changes nothing in the constrained directions.
    priors.motion = locus::PosePrior{prior, 1e3, 1e3};
    const auto loose = reg.align(source, target, prior, p, priors);
    EXPECT_NEAR(loose.T.translation().y(), T.translation().y(), 0.003);
}

TEST(Registration, GravityPriorFixesRollInACircularTube)
{
    // A circular tube along x: rotation about the axis (roll) is unobservable by the geometry.
    // The gravity prior (up known in both frames) must recover a 3 degree roll exactly.
    // Target and source are independent samples of the tube (as two real scans are), so no
    // point-to-point pairing can fix the roll.
    auto sampleTube = [](unsigned seed)
    {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> ux(-15.0f, 15.0f), ua(0.0f, 2.0f * float(M_PI));
        locus::PointCloud tube;
        for (int i = 0; i < 4000; i++)
        {
            const float a = ua(rng), x = ux(rng);
            tube.push_back(x, 2.0f * std::cos(a), 2.0f * std::sin(a));
            tube.nx.push_back(0.0f);
            tube.ny.push_back(-std::cos(a));
            tube.nz.push_back(-std::sin(a));
        }
        return tube;
    };
    const locus::PointCloud tube = sampleTube(4);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
    locus::PointCloud source;
    const Eigen::Isometry3d Ti = T.inverse();
    locus::transformCloud(sampleTube(5), Ti.linear(), Ti.translation(), source);
    locus::CloudTarget target(tube);

    RegistrationParams p;
    Registration reg(1);
    const auto free = reg.align(source, target, Eigen::Isometry3d::Identity(), p);
    ASSERT_TRUE(free.valid);
    EXPECT_GT(rotErrDeg(free.T, T), 2.0);  // the geometry alone leaves the roll where it started

    locus::RegistrationPriors priors;
    priors.gravity = locus::GravityPrior{Eigen::Vector3d::UnitZ(),
                                         T.linear().transpose() * Eigen::Vector3d::UnitZ(),  // IMU
                                         0.005};
    const auto r = reg.align(source, target, Eigen::Isometry3d::Identity(), p, priors);
    ASSERT_TRUE(r.valid);
    EXPECT_LT(rotErrDeg(r.T, T), 0.1);
    EXPECT_LT(rotErrDeg(r.T, T), 0.3 * rotErrDeg(free.T, T));
    EXPECT_LT(r.T.translation().tail<2>().norm(), 0.01);
}

TEST(Registration, TooFewCorrespondencesIsInvalidAndKeepsGuess)
{
    Scene s;
    locus::CloudTarget target(s.target);
    Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
    far.translation() = Eigen::Vector3d(1000, 0, 0);
    Registration reg(1);
    const auto r = reg.align(s.source, target, far, RegistrationParams());
    EXPECT_FALSE(r.valid);
    EXPECT_EQ(r.T.translation().x(), 1000.0);
}

TEST(Registration, RobustLossRejectsBiasedClutter)
{
    // 30 % extra source points 0.3 m above the floor (clutter with floor-like normals) pull a plain
    // least-squares solution up; a Cauchy loss ignores them.
    Scene s;
    locus::PointCloud src = s.source;
    const Eigen::Isometry3d Ti = s.T.inverse();
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> U(0, 1);
    std::size_t added = 0;
    for (std::size_t i = 0; i < s.target.size(); i++)
        if (s.target.nz[i] > 0.99f && U(rng) < 0.3f)
        {
            const Eigen::Vector3d p =
                Ti * Eigen::Vector3d(s.target.x[i], s.target.y[i], s.target.z[i] + 0.3);
            const Eigen::Vector3d n = Ti.linear() * Eigen::Vector3d::UnitZ();
            src.push_back(float(p.x()), float(p.y()), float(p.z()));
            src.nx.push_back(float(n.x()));
            src.ny.push_back(float(n.y()));
            src.nz.push_back(float(n.z()));
            added++;
        }
    ASSERT_GT(added, 100u);
    locus::CloudTarget target(s.target);
    RegistrationParams p;
    p.maxCorrespondenceDistance = 1.0;
    p.maxIterations = 50;
    p.transformationEpsilon = 1e-7;
    Registration reg(1);
    const auto plain = reg.align(src, target, Eigen::Isometry3d::Identity(), p);
    p.robustLoss = locus::RobustLoss::Cauchy;
    p.robustScale = 1.0;
    const auto robust = reg.align(src, target, Eigen::Isometry3d::Identity(), p);
    const double errPlain = (plain.T.translation() - s.T.translation()).norm();
    const double errRobust = (robust.T.translation() - s.T.translation()).norm();
    EXPECT_GT(errPlain, 0.01);
    EXPECT_LT(errRobust, 1e-3);
}

namespace
{
/// The scene of RobustLossRejectsBiasedClutter with every coordinate times `scale` (a power of two:
/// exact in float), clutter 0.3 scale above the floor.
struct ClutteredScene
{
    locus::PointCloud source, target;
    Eigen::Isometry3d T;
    ClutteredScene(float scale)
    {
        Scene s;
        T = s.T;
        T.translation() *= double(scale);
        target = s.target;
        source = s.source;
        for (locus::PointCloud* c : {&target, &source})
            for (std::size_t i = 0; i < c->size(); i++)
            {
                c->x[i] *= scale;
                c->y[i] *= scale;
                c->z[i] *= scale;
            }
        const Eigen::Isometry3d Ti = T.inverse();
        std::mt19937 rng(9);
        std::uniform_real_distribution<float> U(0, 1);
        for (std::size_t i = 0; i < target.size(); i++)
            if (target.nz[i] > 0.99f && U(rng) < 0.3f)
            {
                const Eigen::Vector3d p =
                    Ti * Eigen::Vector3d(target.x[i], target.y[i], target.z[i] + 0.3 * scale);
                const Eigen::Vector3d n = Ti.linear() * Eigen::Vector3d::UnitZ();
                source.push_back(float(p.x()), float(p.y()), float(p.z()));
                source.nx.push_back(float(n.x()));
                source.ny.push_back(float(n.y()));
                source.nz.push_back(float(n.z()));
            }
    }
};
}  // namespace

TEST(Registration, RobustScaleFromResidualsFollowsTheScaleOfTheData)
{
    // The kernel's scale is read off the residuals, so the estimate does not depend on the units
    // of the data: the same cluttered scene in metres and times 8 gives the same pose (times 8),
    // and the clutter is ignored in both. A fixed scale of 0.05 m works in metres only.
    RegistrationParams p;
    p.residual = ResidualType::PointToPlane;
    p.maxIterations = 60;
    p.solverIterations = 20;
    p.robustLoss = locus::RobustLoss::GemanMcClure;
    p.robustScale = 2.0;
    p.robustScaleFromResiduals = true;
    Registration reg(1);
    Eigen::Isometry3d est[2];
    for (int k = 0; k < 2; k++)
    {
        const float scale = k == 0 ? 1.f : 8.f;
        const ClutteredScene s(scale);
        RegistrationParams q = p;
        q.maxCorrespondenceDistance = 1.0 * scale;
        q.transformationEpsilon = 1e-9 * scale;
        locus::CloudTarget target(s.target);
        const auto r = reg.align(s.source, target, Eigen::Isometry3d::Identity(), q);
        ASSERT_TRUE(r.valid);
        EXPECT_LT((r.T.translation() - s.T.translation()).norm(), 1e-3 * scale)
            << "scale " << scale;
        EXPECT_LT(rotErrDeg(r.T, s.T), 0.01) << "scale " << scale;
        est[k] = r.T;
        if (k == 1)
        {
            q.robustScaleFromResiduals = false;
            q.robustScale = 0.05;  // metres: the clutter (2.4 m off) is now inside the kernel
            const auto fixed = reg.align(s.source, target, Eigen::Isometry3d::Identity(), q);
            EXPECT_GT((fixed.T.translation() - s.T.translation()).norm(), 1e-2 * scale);
        }
    }
    EXPECT_LT((est[1].translation() / 8.0 - est[0].translation()).norm(), 1e-6);
    EXPECT_LT(rotErrDeg(est[0], est[1]), 1e-5);
}

namespace
{
/// A k-d tree target that records the squared radius and the point of every query.
class RecordingTarget final : public locus::RegistrationTarget
{
   public:
    explicit RecordingTarget(const locus::PointCloud& c) : tree_(c) {}
    std::size_t size() const override { return tree_.size(); }
    bool nearest(const float* q, float maxDist2, std::uint32_t& idx, float& dist2) const override
    {
        radii2.push_back(maxDist2);
        ranges2.push_back(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2]);
        return tree_.nearest(q, maxDist2, idx, dist2);
    }
    Eigen::Vector3d point(std::uint32_t i) const override { return tree_.point(i); }
    Eigen::Vector3d normal(std::uint32_t i) const override { return tree_.normal(i); }
    mutable std::vector<float> radii2;  // single-threaded use only
    mutable std::vector<double> ranges2;

   private:
    locus::CloudTarget tree_;
};
}  // namespace

TEST(Registration, CorrespondenceGateGrowsWithTheRangeOfEachPoint)
{
    // gate(a)^2 = d^2 + (g |a|)^2: the first association (identity guess: the query is the source
    // point itself) asks every point's search for exactly that radius, so far points find
    // matches a rotation error moved beyond the fixed gate.
    Scene s;
    RegistrationParams p;
    p.maxCorrespondenceDistance = 0.2;
    p.gateRangeGain = 0.05;
    p.maxIterations = 1;
    Registration reg(1);
    RecordingTarget target(s.target);
    const auto r = reg.align(s.source, target, Eigen::Isometry3d::Identity(), p);
    ASSERT_GE(target.radii2.size(), s.source.size());
    double farthest = 0;
    for (std::size_t i = 0; i < s.source.size(); i++)  // the first association's queries
    {
        const double expected = 0.04 + 0.0025 * target.ranges2[i];
        EXPECT_NEAR(target.radii2[i], expected, 1e-6 * expected) << i;
        farthest = std::max(farthest, target.ranges2[i]);
    }
    EXPECT_GT(std::sqrt(farthest), 8.0);  // the room's far corners: a gate above 0.45 m there
    // gateMax bounds it
    p.gateMax = 0.3;
    RecordingTarget capped(s.target);
    reg.align(s.source, capped, Eigen::Isometry3d::Identity(), p);
    for (std::size_t i = 0; i < s.source.size(); i++)
    {
        const double expected = std::min(0.09, 0.04 + 0.0025 * capped.ranges2[i]);
        EXPECT_NEAR(capped.radii2[i], expected, 1e-6 * expected) << i;
    }
    p.gateMax = 0;
    // one gate for all (gain 0) keeps more points unmatched at this 0.36 m displacement
    p.gateRangeGain = 0;
    RecordingTarget fixedTarget(s.target);
    const auto f = reg.align(s.source, fixedTarget, Eigen::Isometry3d::Identity(), p);
    EXPECT_GT(r.correspondences, f.correspondences);
}

namespace
{
/// Exact nearest neighbour by brute force (first minimum in index order), and a record of the
/// squared search radii registration asks for.
class BruteForceTarget final : public locus::RegistrationTarget
{
   public:
    explicit BruteForceTarget(const locus::PointCloud& c) : c_(c) {}
    std::size_t size() const override { return c_.size(); }
    bool nearest(const float* q, float maxDist2, std::uint32_t& idx, float& dist2) const override
    {
        float best = std::nextafter(maxDist2, std::numeric_limits<float>::infinity());
        bool found = false;
        for (std::uint32_t i = 0; i < c_.size(); i++)
        {
            const float dx = q[0] - c_.x[i], dy = q[1] - c_.y[i], dz = q[2] - c_.z[i];
            const float d2 = dx * dx + dy * dy + dz * dz;
            if (d2 < best)
            {
                best = d2;
                idx = i;
                found = true;
            }
        }
        dist2 = best;
        return found;
    }
    Eigen::Vector3d point(std::uint32_t i) const override { return c_.pointd(i); }
    Eigen::Vector3d normal(std::uint32_t i) const override { return c_.normald(i); }

   private:
    const locus::PointCloud& c_;
};

/// A k-d tree target that counts the queries whose radius is below the correspondence gate.
class CountingTarget final : public locus::RegistrationTarget
{
   public:
    CountingTarget(const locus::PointCloud& c, float gate2) : tree_(c), gate2_(gate2) {}
    std::size_t size() const override { return tree_.size(); }
    bool nearest(const float* q, float maxDist2, std::uint32_t& idx, float& dist2) const override
    {
        queries++;
        if (maxDist2 < 0.5f * gate2_) bounded++;
        return tree_.nearest(q, maxDist2, idx, dist2);
    }
    Eigen::Vector3d point(std::uint32_t i) const override { return tree_.point(i); }
    Eigen::Vector3d normal(std::uint32_t i) const override { return tree_.normal(i); }
    mutable std::size_t queries = 0, bounded = 0;  // single-threaded use only

   private:
    locus::CloudTarget tree_;
    float gate2_;
};
}  // namespace

TEST(Registration, BoundedCorrespondenceSearchGivesTheExactNearestNeighbours)
{
    // From the second outer iteration on, each point's k-d tree search is bounded by the distance
    // to its previous match. That must not change any correspondence: the result must be
    // bit-identical to registration against an exhaustive nearest-neighbour search, and the bound
    // must actually be used (most searches far inside the gate).
    Scene s;
    std::mt19937 rng(11);
    std::normal_distribution<float> noise(0.f, 0.01f);  // no exact distance ties
    for (std::size_t i = 0; i < s.source.size(); i++)
    {
        s.source.x[i] += noise(rng);
        s.source.y[i] += noise(rng);
        s.source.z[i] += noise(rng);
    }
    RegistrationParams p;
    p.maxCorrespondenceDistance = 1.0;
    p.maxIterations = 30;
    p.transformationEpsilon = 1e-6;
    Registration reg(1);
    CountingTarget tree(s.target, float(p.maxCorrespondenceDistance * p.maxCorrespondenceDistance));
    BruteForceTarget brute(s.target);
    const auto a = reg.align(s.source, tree, Eigen::Isometry3d::Identity(), p);
    const auto b = reg.align(s.source, brute, Eigen::Isometry3d::Identity(), p);
    ASSERT_TRUE(a.valid);
    ASSERT_GE(a.iterations, 3);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.correspondences, b.correspondences);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) EXPECT_EQ(a.T.matrix()(i, j), b.T.matrix()(i, j));
    EXPECT_EQ(a.finalCost, b.finalCost);
    EXPECT_LT((a.T.translation() - s.T.translation()).norm(), 5e-3);
    // all searches but the first iteration's are bounded by the previous match
    EXPECT_GT(double(tree.bounded), 0.5 * double(tree.queries))
        << tree.bounded << " of " << tree.queries;
}

TEST(Registration, PriorInnovationIsTheMahalanobisDistanceOfTheLidarOnlyStep)
{
    // Lidar information equal to the prior's in every direction (prior-whitened eigenvalues 1):
    // the MAP pose is halfway, the lidar alone would be twice as far from the prior, and the
    // innovation variance is prior + lidar (s2 = 1: the Hessian taken as calibrated).
    locus::RegistrationResult r;
    r.valid = true;
    r.residualVariance = 1.0;
    const double st = 0.1, sr = 0.05;
    Eigen::Matrix<double, 6, 1> h;
    h << 1 / (st * st), 1 / (st * st), 1 / (st * st), 1 / (sr * sr), 1 / (sr * sr), 1 / (sr * sr);
    r.planeHessian = h.asDiagonal();  // the information the test uses
    r.hessian = r.planeHessian;
    r.T.translation() = Eigen::Vector3d(0.05, 0, 0);  // MAP offset 0.5 sigma -> lidar 1 sigma
    const locus::PosePrior prior{Eigen::Isometry3d::Identity(), st, sr};
    auto in = locus::priorInnovation(r, prior);
    EXPECT_EQ(in.dof, 6);
    // lidar-only offset 0.1 m, variance 0.01 + 0.01: d2 = 0.01 / 0.02
    EXPECT_NEAR(in.d2, 0.5, 1e-12);
    EXPECT_TRUE(in.consistent);
    // The same pose registered without the prior is itself the lidar-only step: 0.05 m,
    // d2 = 0.0025 / 0.02.
    EXPECT_NEAR(locus::priorInnovation(r, prior, true).d2, 0.125, 1e-12);
    // 2.5 m of MAP offset is 25 sigma of the prior: inconsistent.
    r.T.translation() = Eigen::Vector3d(0, 0, 2.5);
    in = locus::priorInnovation(r, prior);
    EXPECT_NEAR(in.d2, 4.0 * 625.0 / 2.0, 1e-9);
    EXPECT_FALSE(in.consistent);
    // Directions the lidar does not constrain (information below the prior's) are not tested:
    // there the MAP pose is the prior's and an offset says nothing.
    r.planeHessian(2, 2) = 0.5 / (st * st);
    in = locus::priorInnovation(r, prior);
    EXPECT_EQ(in.dof, 5);
    EXPECT_NEAR(in.d2, 0.0, 1e-12);
    // No prior sigma: nothing to test.
    in = locus::priorInnovation(r, locus::PosePrior{});
    EXPECT_EQ(in.dof, 0);
    EXPECT_TRUE(in.consistent);
}

TEST(Registration, ScoreOfAPoseWithoutOptimising)
{
    Scene s;  // exact normals
    const locus::PointCloud& target = s.target;
    locus::CloudTarget t(target);
    Registration reg(1);
    RegistrationParams p;
    p.maxCorrespondenceDistance = 0.5;
    // The target against itself: every tested point matches itself, cost 0; stride 4 tests n/4.
    const auto same = reg.score(target, t, Eigen::Isometry3d::Identity(), p, 4);
    EXPECT_EQ(same.tested, (target.size() + 3) / 4);
    EXPECT_EQ(same.matched, same.tested);
    EXPECT_NEAR(same.cost, 0.0, 1e-9);
    // The source at its true pose scores better than 20 cm off, and 1 km off matches nothing.
    Eigen::Isometry3d off = s.T;
    off.translation().x() += 0.2;
    const double good = reg.score(s.source, t, s.T, p, 1).cost;
    EXPECT_LT(good, reg.score(s.source, t, off, p, 1).cost);
    off.translation().x() += 1000;
    const auto far = reg.score(s.source, t, off, p, 1);
    EXPECT_EQ(far.matched, 0u);
    EXPECT_DOUBLE_EQ(far.cost, 1.0);
}

TEST(Registration, UnobservedDirectionsTakeThePriorsValue)
{
    // Plane information 4x the prior's along x and rotations, a quarter of it along y, none along
    // z (prior-whitened eigenvalues 4, 0.25, 0): x keeps the MAP offset, y keeps a quarter of it,
    // z takes the prior's value.
    locus::RegistrationResult r;
    r.valid = true;
    const double st = 0.01, sr = 0.01;
    Eigen::Matrix<double, 6, 1> h;
    h << 4 / (st * st), 0.25 / (st * st), 0, 4 / (sr * sr), 4 / (sr * sr), 4 / (sr * sr);
    r.planeHessian = h.asDiagonal();
    r.hessian = r.planeHessian;
    Eigen::Isometry3d prior = Eigen::Isometry3d::Identity();
    prior.translation() = Eigen::Vector3d(1, 2, 3);
    r.T = prior;
    r.T.translation() += Eigen::Vector3d(0.04, 0.08, -0.2);
    r.T.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_EQ(locus::holdUnobservedDirections(r, locus::PosePrior{prior, st, sr}), 2);
    EXPECT_NEAR(r.T.translation().x(), 1.04, 1e-12);
    EXPECT_NEAR(r.T.translation().y(), 2.02, 1e-12);
    EXPECT_NEAR(r.T.translation().z(), 3.0, 1e-12);
    EXPECT_NEAR(Eigen::AngleAxisd(r.T.linear()).angle(), 0.02, 1e-12);  // observed: kept
    // Everything observed: nothing changes.
    r.planeHessian = Eigen::Matrix<double, 6, 6>::Identity() * 1e6;
    const Eigen::Isometry3d before = r.T;
    EXPECT_EQ(locus::holdUnobservedDirections(r, locus::PosePrior{prior, st, sr}), 0);
    EXPECT_TRUE(r.T.isApprox(before, 1e-15));
}

TEST(Registration, PlaneHessianHasNoInformationAlongAFeaturelessCorridor)
{
    // Two parallel walls (normals +-y) and a floor (normal z): the surfaces say nothing about x,
    // GICP's in-plane association terms do.
    const locus::PointCloud c = wallsAndFloorAlongX(3);
    locus::CloudTarget target(c);
    Registration reg(1);
    RegistrationParams p;
    p.maxCorrespondenceDistance = 0.5;
    const auto r = reg.align(c, target, Eigen::Isometry3d::Identity(), p);
    ASSERT_TRUE(r.valid);
    // Source = target (identical normals): C_a + C_b = 2 (I - (1 - eps) n n^T), so every point
    // carries 1/2 along each in-plane direction and 1/(2 eps) = 500 along its normal.
    EXPECT_NEAR(r.planeHessian(0, 0), 0.0, 1e-9);
    EXPECT_NEAR(r.hessian(0, 0), 3000 * 0.5, 1e-6);         // x is in-plane for every surface
    EXPECT_NEAR(r.planeHessian(1, 1), 2000 * 500.0, 1e-3);  // the two walls
    EXPECT_NEAR(r.planeHessian(2, 2), 1000 * 500.0, 1e-3);  // the floor
}

TEST(Registration, NormalDistanceOnlyRecoversKnownTransformTo1e4)
{
    Scene s;
    locus::CloudTarget target(s.target);
    RegistrationParams p;
    p.normalDistanceOnly = true;
    p.maxIterations = 50;
    p.transformationEpsilon = 1e-7;
    Registration reg(1);
    const auto r = reg.align(s.source, target, Eigen::Isometry3d::Identity(), p);
    ASSERT_TRUE(r.valid);
    EXPECT_TRUE(r.converged);
    EXPECT_LT((r.T.translation() - s.T.translation()).norm(), 1e-4)
        << r.T.translation().transpose();
    EXPECT_LT(rotErrDeg(r.T, s.T), 1e-4 * 180 / M_PI);
    EXPECT_GT(r.inlierRatio, 0.99);
}

TEST(Registration, NormalDistanceOnlyLeavesAFeaturelessCorridorsAxisToThePrior)
{
    // Two walls (normals +-y) and a floor (normal z) along x, sampled twice at random: the map
    // and a scan of the same surfaces, the scan taken 0.05 m further along x. Nothing observes x;
    // the in-plane offsets of GICP's nearest-neighbour pairs are those of two random samplings.
    const locus::PointCloud map = wallsAndFloorAlongX(3), scanAtOrigin = wallsAndFloorAlongX(4);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.05, 0.02, -0.01);
    locus::PointCloud scan;
    const Eigen::Isometry3d Ti = T.inverse();
    locus::transformCloud(scanAtOrigin, Ti.linear(), Ti.translation(), scan);
    locus::CloudTarget target(map);
    RegistrationParams p;
    p.maxCorrespondenceDistance = 0.5;
    p.maxIterations = 50;
    p.transformationEpsilon = 1e-8;
    Eigen::Isometry3d prior = T;
    prior.translation() += Eigen::Vector3d(0.03, 0.01, 0.01);  // off along every axis
    locus::RegistrationPriors priors;
    priors.motion = locus::PosePrior{prior, 0.01, 0.005};
    Registration reg(1);
    const auto gicp = reg.align(scan, target, prior, p, priors);
    p.normalDistanceOnly = true;
    const auto r = reg.align(scan, target, prior, p, priors);
    ASSERT_TRUE(gicp.valid);
    ASSERT_TRUE(r.valid);
    // The surfaces give y and z (and the rotation) whatever the residual.
    for (const auto* q : {&gicp, &r})
    {
        EXPECT_NEAR(q->T.translation().y(), T.translation().y(), 1e-3);
        EXPECT_NEAR(q->T.translation().z(), T.translation().z(), 1e-3);
    }
    // Along x only the prior informs: the distances to the planes leave it exactly there, while
    // GICP's in-plane terms move it by the samplings' mean offset.
    EXPECT_NEAR(r.T.translation().x(), prior.translation().x(), 1e-9);
    EXPECT_GT(std::abs(gicp.T.translation().x() - prior.translation().x()), 1e-4);
    EXPECT_NEAR(r.hessian(0, 0), 0.0, 1e-9);
    EXPECT_GT(gicp.hessian(0, 0), 1000.0);
    // A floor point's plane distance has variance n^T S n = 2 eps (both normals equal): z gets
    // 1/(2 eps) per matched floor point (a few of the 1000 have no map point within the gate).
    EXPECT_NEAR(r.hessian(2, 2), 1000 * 0.5 / p.covarianceEpsilon,
                0.02 * 1000 * 0.5 / p.covarianceEpsilon);
}

TEST(Registration, ACycleOfCorrespondenceSetsEndsAtTheMeanOfItsPoses)
{
    // Noisy room surfaces sampled twice, normals (and tilts) estimated from the noise: from this
    // guess the iteration alternates between two correspondence sets a step apart, each solving
    // to the other's pose (what capped ~0.1-0.5 % of the scan-to-submap alignments of the
    // simulator runs at max_iterations). Seed 142 found by searching seeds 1..300.
    const unsigned seed = 142;
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, 0.02f);
    locus::PointCloud target = locus::test::syntheticRoom(seed, 150);
    locus::PointCloud other = locus::test::syntheticRoom(seed + 777, 150);
    for (auto* c : {&target, &other})
        for (std::size_t i = 0; i < c->size(); i++)
        {
            c->x[i] += noise(rng);
            c->y[i] += noise(rng);
            c->z[i] += noise(rng);
        }
    locus::NormalEstimatorParams np;
    np.k = 10;
    np.tilt_variance = true;
    locus::NormalEstimator ne(np);
    ne.compute(target, Eigen::Vector3f::Zero());
    ne.compute(other, Eigen::Vector3f::Zero());
    const Eigen::Isometry3d T = knownMotion();
    const Eigen::Isometry3d Ti = T.inverse();
    locus::PointCloud sourceCloud;
    locus::transformCloud(other, Ti.linear(), Ti.translation(), sourceCloud);
    const locus::RegistrationSource source(sourceCloud);
    locus::CloudTarget tgt(target);
    RegistrationParams p;
    p.residual = ResidualType::NormalGicp;
    p.normalTilt = true;
    p.maxCorrespondenceDistance = 0.5;
    p.maxIterations = 50;
    p.transformationEpsilon = 1e-4;
    const Eigen::Isometry3d guess = T * Eigen::Translation3d(0.05, 0.03, 0);
    Registration reg(1);
    // Without the test (the LOCUS 2.0 behaviour) the cycle runs to the cap.
    const auto capped = reg.align(source, tgt, guess, p);
    EXPECT_FALSE(capped.cycled);
    EXPECT_EQ(capped.iterations, p.maxIterations);
    p.stopOnCycle = true;
    const auto r = reg.align(source, tgt, guess, p);
    ASSERT_TRUE(r.valid);
    EXPECT_TRUE(r.cycled);
    EXPECT_FALSE(r.converged);
    ASSERT_GE(r.iterations, 2);
    EXPECT_LT(r.iterations, p.maxIterations);  // stopped at the cycle, not at the cap
    // The two poses of the cycle: where the iteration stands after iterations - 1 and iterations
    // steps (runs capped there stop before detecting it). They are more than a converged step
    // apart, and the result is their mean in the registration tangent.
    RegistrationParams shorter = p;
    shorter.maxIterations = r.iterations - 1;
    const auto a = reg.align(source, tgt, guess, shorter);
    shorter.maxIterations = r.iterations;
    const auto b = reg.align(source, tgt, guess, shorter);
    EXPECT_FALSE(a.cycled);
    EXPECT_FALSE(b.cycled);
    // The capped run ends on one of them: the cycle is real, not slow convergence.
    EXPECT_LT(std::min((capped.T.translation() - a.T.translation()).norm(),
                       (capped.T.translation() - b.T.translation()).norm()),
              1e-6);
    const Eigen::Isometry3d ab = a.T.inverse() * b.T;
    EXPECT_GT(std::max(ab.translation().norm(), rotErrDeg(a.T, b.T) * M_PI / 180),
              p.transformationEpsilon);
    EXPECT_LT((r.T.translation() - 0.5 * (a.T.translation() + b.T.translation())).norm(), 1e-12);
    const Eigen::AngleAxisd half(b.T.linear() * a.T.linear().transpose());
    const Eigen::Matrix3d Rmid =
        Eigen::AngleAxisd(0.5 * half.angle(), half.axis()).toRotationMatrix() * a.T.linear();
    EXPECT_LT(rotErrDeg(r.T, Eigen::Isometry3d(Rmid)), 1e-9);
    // And it is a good estimate: within the noise of the true motion.
    EXPECT_LT((r.T.translation() - T.translation()).norm(), 0.02);
    EXPECT_LT(rotErrDeg(r.T, T), 0.2);
}

TEST(NeighbourhoodCovarianceCache, SameTargetServedOnceAndAnyThreadCountGivesTheSameCovariances)
{
    // Classic GICP against a map: the covariances of the target's points from their own
    // neighbourhoods, computed on the cache's persistent pool; a second call with the same target
    // returns the same object, a new target (or another thread count) recomputes them exactly as
    // the one-off function does.
    const locus::PointCloud room = locus::test::syntheticRoom(3, 300);
    auto target = std::make_shared<const locus::CloudTarget>(room);
    locus::NeighbourhoodCovarianceCache cache;
    const auto a = cache.withCovariances(target, 20, 1e-3, 2);
    EXPECT_EQ(cache.withCovariances(target, 20, 1e-3, 2).get(), a.get());
    std::vector<Eigen::Matrix3d> expected;
    locus::computeNeighbourhoodCovariances(room, target->tree(), 20, expected, 1);
    auto again = std::make_shared<const locus::CloudTarget>(room);
    const auto b = cache.withCovariances(again, 20, 1e-3, 1);
    ASSERT_NE(b.get(), a.get());
    ASSERT_EQ(expected.size(), room.size());
    for (std::uint32_t i = 0; i < room.size(); i += 97)
    {
        const Eigen::Matrix3d reg = locus::regularizeCovariance(expected[i], 1e-3);
        ASSERT_NE(a->covariance(i), nullptr);
        EXPECT_TRUE(*a->covariance(i) == reg) << i;
        EXPECT_TRUE(*b->covariance(i) == reg) << i;
    }
    EXPECT_THROW(cache.withCovariances(target, 20, 1e-3, 0), locus::Error);
}
