// Procedural worlds: smooth profiles, centre-lines and exact ray casting.
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <locus/simulation/CentreLine.h>
#include <locus/simulation/Random.h>
#include <locus/simulation/RobotModel.h>
#include <locus/simulation/SmoothSteps.h>
#include <locus/simulation/TubeWorld.h>
#include <locus/simulation/UrbanWorld.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

using namespace locus::simulation;

namespace
{
Eigen::Vector3d randomUnit(Rng& rng)
{
    Eigen::Vector3d d;
    do d = {rng.gaussian(), rng.gaussian(), rng.gaussian()};
    while (d.norm() < 1e-3);
    return d.normalized();
}

/// Casts random rays from lidar-like origins along the path and compares each hit with a 1 cm
/// march of point membership (locate): the first point that is not free space must be the hit.
/// Returns the fraction of rays that agree within 1.1 cm.
double castAgreesWithMembership(const World& w, std::uint64_t seed, int nRays, double lift)
{
    Rng rng(seed);
    const CentreLine& line = w.centreLine();
    int agree = 0, tested = 0;
    for (int i = 0; i < nRays; i++)
    {
        const double s = rng.uniform(w.robotStart(), w.robotEnd());
        const CentreLine::Point pt = line.at(s);
        const Eigen::Vector3d up =
            pt.tangent.cross(Eigen::Vector3d::UnitZ().cross(pt.tangent)).normalized();
        const Eigen::Vector3d o = pt.position + lift * up;
        const RayStart from = w.locate(o, s);
        EXPECT_TRUE(from.inFreeSpace) << w.kind() << " s=" << s;
        if (!from.inFreeSpace) continue;
        const Eigen::Vector3d d = randomUnit(rng);
        RayHit hit;
        const bool got = w.castRay(from, d, 40.0, hit);
        double tMarch = std::numeric_limits<double>::infinity();
        for (double t = 0.01; t <= 40.0; t += 0.01)
            if (!w.locate(o + t * d, s).inFreeSpace)
            {
                tMarch = t;
                break;
            }
        tested++;
        if (got)
        {
            EXPECT_LT(hit.normal.dot(d), 1e-9) << "the normal must face the ray";
            EXPECT_NEAR(hit.normal.norm(), 1.0, 1e-9);
            if (std::abs(tMarch - hit.range) <= 0.011) agree++;
        }
        else if (tMarch > 39.9)
        {
            agree++;
        }
    }
    return tested ? double(agree) / tested : 0.0;
}
}  // namespace

TEST(SmoothSteps, ValueDerivativesAndIntegralAreConsistent)
{
    SmoothSteps f(1.0);
    f.addStep(2, 4, 3);
    f.addStep(7, 1, -2);
    EXPECT_DOUBLE_EQ(f.value(-5), 1.0);
    EXPECT_DOUBLE_EQ(f.value(2), 1.0);
    EXPECT_NEAR(f.value(4), 2.5, 1e-15);  // half way through the first step
    EXPECT_DOUBLE_EQ(f.value(6.5), 4.0);
    EXPECT_DOUBLE_EQ(f.value(100), 2.0);
    EXPECT_NEAR(f.eval(4).d1, 2 * 3.0 / 4, 1e-12);  // peak slope 2 dv / w
    const double h = 1e-5;
    double numeric = 0;
    for (double x = -1; x < 10; x += 0.01)
    {
        const auto v = f.eval(x);
        EXPECT_NEAR(v.d1, (f.value(x + h) - f.value(x - h)) / (2 * h), 1e-6) << x;
        // (3e-4: the third derivative jumps at the step ends, where the difference is biased)
        EXPECT_NEAR(v.d2, (f.eval(x + h).d1 - f.eval(x - h).d1) / (2 * h), 3e-4) << x;
    }
    for (int i = 0; i < 100000; i++) numeric += f.value((i + 0.5) * 1e-4) * 1e-4;  // [0, 10]
    EXPECT_NEAR(f.integral(10), numeric, 1e-7);
    EXPECT_NEAR(f.integral(3.3), 1.0 * 1.3 + 3.0 * 4 * SmoothSteps::stepIntegral(1.3 / 4) + 2.0,
                1e-12);
    EXPECT_THROW(f.addStep(7.5, 1, 1), locus::Error);  // overlaps the last step
    EXPECT_THROW(f.addStep(9, 0, 1), locus::Error);
}

TEST(Rng, SameSeedSameSequenceIndependentStreamsGaussianMoments)
{
    Rng a(42), b(42), c(43);
    bool differs = false;
    for (int i = 0; i < 1000; i++)
    {
        const auto x = a.next();
        EXPECT_EQ(x, b.next());
        differs |= x != c.next();
    }
    EXPECT_TRUE(differs);
    EXPECT_NE(Rng::stream(1, "lidar_top").next(), Rng::stream(1, "lidar_front").next());
    EXPECT_NE(Rng::stream(1, "lidar_top", 0).next(), Rng::stream(1, "lidar_top", 1).next());
    EXPECT_EQ(Rng::stream(7, "imu", 3).next(), Rng::stream(7, "imu", 3).next());
    Rng g(5);
    double m = 0, m2 = 0;
    const int n = 200000;
    for (int i = 0; i < n; i++)
    {
        const double x = g.gaussian();
        m += x;
        m2 += x * x;
    }
    m /= n;
    EXPECT_NEAR(m, 0.0, 0.01);
    EXPECT_NEAR(m2 / n - m * m, 1.0, 0.01);
}

TEST(CentreLine, PositionIsTheIntegralOfTheTangentAndStartsAtTheOrigin)
{
    SmoothSteps heading(0.0), pitch(0.0);
    heading.addStep(40, 60, M_PI);  // a U-turn
    pitch.addStep(45, 20, 0.2);
    pitch.addStep(80, 20, -0.2);
    const CentreLine line(heading, pitch, 200, 30);
    EXPECT_LT(line.position(30).norm(), 1e-12);
    EXPECT_NEAR((line.position(20) - Eigen::Vector3d(-10, 0, 0)).norm(), 0, 1e-12);
    // Midpoint-rule reference integration from the origin with 1 mm steps.
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (double s = 30; s < 150 - 1e-9; s += 0.001) p += 0.001 * line.tangent(s + 0.0005);
    EXPECT_LT((line.position(150) - p).norm(), 1e-6);
    // After the U-turn the path heads back along -x.
    EXPECT_NEAR(line.tangent(150).x(), -1.0, 1e-12);
    for (double s = 31; s < 199; s += 1.37)
    {
        const auto pt = line.at(s);
        const double h = 1e-4;
        EXPECT_LT(((line.position(s + h) - line.position(s - h)) / (2 * h) - pt.tangent).norm(),
                  1e-7);
        EXPECT_LT(((line.tangent(s + h) - line.tangent(s - h)) / (2 * h) - pt.curvature).norm(),
                  1e-6);
        EXPECT_NEAR(pt.tangent.norm(), 1.0, 1e-12);
    }
}

TEST(TubeWorld, RayInAStraightTunnelHitsAtTheAnalyticDistance)
{
    WorldParams p;
    p.length = 100;
    p.straight = true;
    p.featuresPer100m = 0;
    const TunnelShape shape;  // radius 2.6 m, circle centre 1.6 m above the floor
    const auto w = TubeWorld::tunnel(p, shape);
    EXPECT_EQ(w->kind(), "tunnel");
    EXPECT_LT((w->centreLine().position(80) - Eigen::Vector3d(50, 0, 0)).norm(), 1e-12);
    const double zc = shape.centreAboveFloor - p.pathHeight;  // circle centre above the path
    const double zFloor = -p.pathHeight, R = shape.radius;
    const double xBegin = -p.padding, xEnd = p.length + p.padding;  // end caps

    // From the circle centre, every ray in the cross-section plane that reaches the circle
    // above the floor hits at exactly R.
    RayHit hit;
    for (double a = -37; a <= 217; a += 1.0)
    {
        const double r = a * M_PI / 180;
        ASSERT_TRUE(w->castRay({10, 0, zc}, {0, std::cos(r), std::sin(r)}, 100, hit, 40)) << a;
        EXPECT_NEAR(hit.range, R, 1e-12) << a;
        EXPECT_NEAR(hit.normal.dot(Eigen::Vector3d(0, -std::cos(r), -std::sin(r))), 1.0, 1e-12);
    }
    // Random rays from random free points: circle exit, floor or end cap, in closed form.
    Rng rng(11);
    int hits = 0, misses = 0;
    for (int i = 0; i < 2000; i++)
    {
        Eigen::Vector3d o(rng.uniform(-25, 125), rng.uniform(-2, 2), rng.uniform(-0.1, 2.9));
        if (o.y() * o.y() + (o.z() - zc) * (o.z() - zc) >= R * R) continue;
        const Eigen::Vector3d d = randomUnit(rng);
        const double a = d.y() * d.y() + d.z() * d.z(), b = o.y() * d.y() + (o.z() - zc) * d.z();
        const double c = o.y() * o.y() + (o.z() - zc) * (o.z() - zc) - R * R;
        double expected = (-b + std::sqrt(b * b - a * c)) / a;
        if (d.z() < 0) expected = std::min(expected, (zFloor - o.z()) / d.z());
        expected =
            std::min(expected, d.x() > 0 ? (xEnd - o.x()) / d.x() : (xBegin - o.x()) / d.x());
        const bool got = w->castRay(o, d, 100, hit, o.x() + p.padding);
        if (expected > 100)
        {
            EXPECT_FALSE(got);
            misses++;
            continue;
        }
        ASSERT_TRUE(got) << i;
        EXPECT_NEAR(hit.range, expected, 1e-9) << i;
        hits++;
    }
    EXPECT_GT(hits, 1000);
    // Along the axis: the far cap is 120 m away (beyond the range), the near one 40 m.
    EXPECT_FALSE(w->castRay({10, 0, zc}, {1, 0, 0}, 100, hit, 40));
    ASSERT_TRUE(w->castRay({10, 0, zc}, {-1, 0, 0}, 100, hit, 40));
    EXPECT_NEAR(hit.range, 10 - xBegin, 1e-12);
    EXPECT_NEAR(hit.normal.x(), 1.0, 1e-12);
    (void)misses;
}

TEST(TubeWorld, FeaturelessStretchesDropOnlyTheirWallBoxes)
{
    WorldParams p;
    p.length = 600;
    p.seed = 3;
    p.featuresPer100m = 20;
    const auto full = TubeWorld::tunnel(p);
    p.featurelessLength = 60;
    p.featureLength = 80;
    const auto holes = TubeWorld::tunnel(p);
    // Arc length of a box: the projection of its centre on the (bent) centre line.
    const auto arc = [&](const TubeWorld& w, const TubeWorld::Feature& f)
    {
        double best = 1e18, sBest = 0;
        for (double s = 0; s <= p.length + 2 * p.padding; s += 0.1)
        {
            const double d = (w.centreLine().position(s) - f.centre).squaredNorm();
            if (d < best) best = d, sBest = s;
        }
        return sBest;
    };
    std::size_t kept = 0, inStretch = 0;
    for (const auto& f : full->features())
    {
        const double s = arc(*full, f);
        // Boxes within 0.5 m of a stretch boundary may project to either side of it.
        const bool nearEdge = p.inFeaturelessStretch(s - 0.5) != p.inFeaturelessStretch(s + 0.5);
        const bool found =
            std::any_of(holes->features().begin(), holes->features().end(),
                        [&](const TubeWorld::Feature& g)
                        { return (g.centre - f.centre).norm() == 0 && g.halfSize == f.halfSize; });
        kept += found;
        if (nearEdge) continue;
        EXPECT_EQ(found, !p.inFeaturelessStretch(s)) << "box at s = " << s;
        inStretch += p.inFeaturelessStretch(s);
    }
    EXPECT_EQ(kept, holes->features().size());  // every remaining box is one of the full world's
    EXPECT_GT(inStretch, 20u);                  // ~4 stretches of 60 m at 20 boxes per 100 m
    // The stretches: [padding + 80, padding + 140), [padding + 220, padding + 280), ...
    EXPECT_FALSE(p.inFeaturelessStretch(p.padding + 79.9));
    EXPECT_TRUE(p.inFeaturelessStretch(p.padding + 80.1));
    EXPECT_TRUE(p.inFeaturelessStretch(p.padding + 139.9));
    EXPECT_FALSE(p.inFeaturelessStretch(p.padding + 140.1));
    EXPECT_TRUE(p.inFeaturelessStretch(p.padding + 220.1));
    p.featurelessLength = 0;
    EXPECT_FALSE(p.inFeaturelessStretch(p.padding + 100));
    p.featurelessLength = -1;
    EXPECT_THROW(TubeWorld::tunnel(p), locus::Error);
}

TEST(TubeWorld, CurvedTunnelAndCaveCastsAgreeWithPointMembership)
{
    WorldParams p;
    p.length = 300;
    p.seed = 4;
    p.featuresPer100m = 20;  // many wall boxes to hit
    const auto tunnel = TubeWorld::tunnel(p);
    EXPECT_GT(tunnel->features().size(), 30u);
    const double fracTunnel = castAgreesWithMembership(*tunnel, 1, 400, 0.63);
    EXPECT_GE(fracTunnel, 0.995);
    const auto cave = TubeWorld::cave(p);
    EXPECT_EQ(cave->kind(), "cave");
    const double fracCave = castAgreesWithMembership(*cave, 2, 400, 0.63);
    EXPECT_GE(fracCave, 0.995);
    std::printf("cast vs 1 cm membership march: tunnel %.1f %%, cave %.1f %% of rays agree\n",
                100 * fracTunnel, 100 * fracCave);
    // A cave is a cave: its radius and elevation vary a lot along the run.
    double zMin = 1e9, zMax = -1e9;
    for (double s = cave->robotStart(); s <= cave->robotEnd(); s += 1)
    {
        zMin = std::min(zMin, cave->centreLine().position(s).z());
        zMax = std::max(zMax, cave->centreLine().position(s).z());
    }
    std::printf("cave elevation range over 300 m: %.1f m\n", zMax - zMin);
    EXPECT_GT(zMax - zMin, 5.0);
}

TEST(TubeWorld, TheRobotPathStaysInFreeSpace)
{
    WorldParams p;
    p.length = 400;
    p.seed = 9;
    for (const auto& w : {TubeWorld::tunnel(p), TubeWorld::cave(p)})
        for (double s = w->robotStart(); s <= w->robotEnd(); s += 0.5)
        {
            const auto pt = w->centreLine().at(s);
            const Eigen::Vector3d up =
                pt.tangent.cross(Eigen::Vector3d::UnitZ().cross(pt.tangent)).normalized();
            for (double lift : {0.05, 0.6, 0.9})
                ASSERT_TRUE(w->locate(pt.position + lift * up, s).inFreeSpace)
                    << w->kind() << " s=" << s;
            // and the floor is right under it
            RayHit hit;
            ASSERT_TRUE(w->castRay(pt.position, -up, 10, hit, s));
            EXPECT_NEAR(hit.range, p.pathHeight, 0.05) << w->kind() << " s=" << s;
        }
}

TEST(UrbanWorld, CorridorsRoomsStairsAreExactAndConsistent)
{
    // The first seed whose building has corners, rooms and stairs.
    WorldParams p;
    p.length = 250;
    std::unique_ptr<UrbanWorld> w;
    for (std::uint64_t seed = 1; seed < 30 && !w; seed++)
    {
        p.seed = seed;
        auto candidate = UrbanWorld::build(p);
        bool corner = false, room = false, stairs = false;
        for (const auto& m : candidate->modules())
        {
            corner |= m.kind == UrbanWorld::ModuleKind::Corner;
            room |= m.kind == UrbanWorld::ModuleKind::Room;
            stairs |= m.kind == UrbanWorld::ModuleKind::Stairs;
        }
        if (corner && room && stairs) w = std::move(candidate);
    }
    ASSERT_TRUE(w);
    EXPECT_EQ(w->kind(), "urban");
    // In the first corridor (2.4 m wide, 2.8 m high, floor 0.15 m under the path): exact walls.
    RayHit hit;
    ASSERT_TRUE(w->castRay({0, 0, 0.6}, {0, 1, 0}, 100, hit, w->robotStart()));
    EXPECT_NEAR(hit.range, 1.2, 1e-12);
    EXPECT_NEAR(hit.normal.y(), -1.0, 1e-12);
    ASSERT_TRUE(w->castRay({0, 0.3, 0.6}, {0, -1, 0}, 100, hit, w->robotStart()));
    EXPECT_NEAR(hit.range, 1.5, 1e-12);
    ASSERT_TRUE(w->castRay({0, 0, 0.6}, {0, 0, 1}, 100, hit, w->robotStart()));
    EXPECT_NEAR(hit.range, 2.8 - 0.15 - 0.6, 1e-12);
    ASSERT_TRUE(w->castRay({0, 0, 0.6}, {0, 0, -1}, 100, hit, w->robotStart()));
    EXPECT_NEAR(hit.range, 0.75, 1e-12);
    ASSERT_TRUE(w->castRay({0, 0, 0.6}, {-1, 0, 0}, 100, hit, w->robotStart()));
    EXPECT_NEAR(hit.range, p.padding, 1e-9);  // the start wall

    // Consecutive modules touch; the others keep their distance.
    const auto& mods = w->modules();
    for (std::size_t i = 0; i + 1 < mods.size(); i++)
    {
        EXPECT_NEAR(mods[i].s1, mods[i + 1].s0, 1e-12);
        EXPECT_LT(mods[i].box.exteriorDistance(mods[i + 1].box), 1e-9);
        for (std::size_t j = i + 2; j < mods.size(); j++)
        {
            if (j == i + 2 && mods[i + 1].kind == UrbanWorld::ModuleKind::Corner) continue;
            EXPECT_GT(mods[i].box.exteriorDistance(mods[j].box), 0.49) << i << " " << j;
        }
    }
    // The path runs through free space, pathHeight above the floor (half a riser on stairs).
    for (double s = w->robotStart(); s <= w->robotEnd(); s += 0.25)
    {
        const Eigen::Vector3d q = w->centreLine().position(s);
        const RayStart at = w->locate(q + Eigen::Vector3d(0, 0, 0.6), s);
        ASSERT_TRUE(at.inFreeSpace) << s;
        const double above = q.z() - w->floorAt(w->locate(q, s).cell, q);
        const bool onStairs = mods[at.cell].kind == UrbanWorld::ModuleKind::Stairs;
        EXPECT_NEAR(above, p.pathHeight, onStairs ? 0.17 / 2 + 1e-3 : 1e-9) << s;
    }
    const double frac = castAgreesWithMembership(*w, 3, 400, 0.6);
    std::printf("urban: %zu modules, cast vs membership: %.1f %% agree\n", mods.size(), 100 * frac);
    EXPECT_GE(frac, 0.995);
}

TEST(Worlds, BadParametersAreErrorsNamingTheParameter)
{
    WorldParams p;
    p.length = -1;
    try
    {
        makeWorld(WorldKind::Cave, p);
        FAIL() << "expected an error";
    }
    catch (const locus::Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("length"), std::string::npos) << e.what();
    }
    p.length = 10;
    p.pathHeight = 3;
    EXPECT_THROW(makeWorld(WorldKind::Tunnel, p), locus::Error);
    EXPECT_THROW(parseWorldKind("mine"), locus::Error);
    EXPECT_EQ(parseWorldKind("urban"), WorldKind::Urban);
}

TEST(Worlds, EveryLidarOfBothRobotsStaysInFreeSpaceAlongTheRun)
{
    for (RobotKind robot : {RobotKind::Husky, RobotKind::Spot})
    {
        const RobotModel model = RobotModel::make(robot);
        WorldParams p;
        p.length = 250;
        p.seed = 6;
        p.pathHeight = model.baseHeight;
        for (WorldKind kind : {WorldKind::Tunnel, WorldKind::Cave, WorldKind::Urban})
        {
            const auto w = makeWorld(kind, p);
            for (double s = w->robotStart(); s <= w->robotEnd(); s += 0.25)
            {
                const auto pt = w->centreLine().at(s);
                const Eigen::Isometry3d body =
                    Eigen::Translation3d(pt.position) *
                    Eigen::AngleAxisd(pt.heading.v, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(-pt.pitch.v, Eigen::Vector3d::UnitY());
                for (const auto& lidar : model.lidars)
                {
                    const Eigen::Vector3d o = body * locus::toIsometry(lidar.pose).translation();
                    ASSERT_TRUE(w->locate(o, s).inFreeSpace)
                        << toString(robot) << " " << lidar.label << " in " << w->kind()
                        << " s=" << s;
                }
            }
        }
    }
}
