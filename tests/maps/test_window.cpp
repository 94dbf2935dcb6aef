// Sliding window: every map keeps exactly the inserted points inside the current box (paper Fig. 2:
// keep everything until the robot crosses the re-centre distance, then re-centre and crop).
#include "maps_test_util.h"

namespace locus::test
{
namespace
{
class WindowSliding : public ::testing::TestWithParam<std::string>
{
};

TEST_P(WindowSliding, KeepsExactlyThePointsInsideTheBox)
{
    LocalMapParams p = exactParams(GetParam());
    p.windowHalfSize = 10.0;
    p.recenterDistance = 4.0;
    auto map = makeInspectableMap(p);
    ReferenceMap ref(p.windowHalfSize, p.recenterDistance);
    std::mt19937 rng(5);
    int recentres = 0;
    Eigen::Vector3d lastCentre = map->windowCenter();
    for (int step = 0; step < 60; step++)
    {
        // The robot drives a curve; each scan covers +-14 m (some of it outside the window).
        const double s = 0.9 * step;
        const Eigen::Vector3d robot(s, 6.0 * std::sin(0.05 * s), 0.3 * std::sin(0.2 * s));
        map->updateRobotPosition(robot);
        ref.update(robot);
        const PointCloud c = randomCloud(400, rng, robot.cast<float>(), 14.0f);
        map->insert(c);
        ref.insert(c);
        if (step % 7 == 3)
        {
            // A deletion in the middle of the run, inside the window.
            const Eigen::Vector3d b = robot + Eigen::Vector3d(2, 0, 0);
            map->removeBox({b - Eigen::Vector3d(1, 3, 3), b + Eigen::Vector3d(1, 3, 3)});
            ref.removeBox({b - Eigen::Vector3d(1, 3, 3), b + Eigen::Vector3d(1, 3, 3)});
        }
        map->sync();
        ASSERT_EQ((map->windowCenter() - ref.window().center()).norm(), 0.0) << "step " << step;
        if (map->windowCenter() != lastCentre) recentres++;
        lastCentre = map->windowCenter();
        PointCloud out;
        map->exportPoints(out);
        const auto expect = ref.sorted();
        ASSERT_EQ(sortedPoints(out), expect) << "step " << step;
        ASSERT_EQ(map->size(), expect.size());
        // Everything kept lies in the box; the normals travelled with the points.
        const auto box = ref.window().box();
        for (std::size_t i = 0; i < out.size(); i++)
        {
            ASSERT_TRUE(pointInBox(out.x[i], out.y[i], out.z[i], box));
            ASSERT_EQ(out.normal(i), normalOf(out.x[i], out.y[i], out.z[i]));
        }
    }
    EXPECT_GE(recentres, 8);  // the window slid many times
}

TEST_P(WindowSliding, KeepsEverythingUntilTheRecentreDistance)
{
    LocalMapParams p = exactParams(GetParam());
    p.windowHalfSize = 10.0;
    p.recenterDistance = 5.0;
    auto map = makeInspectableMap(p);
    map->updateRobotPosition(Eigen::Vector3d::Zero());
    PointCloud c;
    addPoint(c, -9.5f, 0, 0);  // inside the first window, outside the one centred at x = 5.5
    addPoint(c, 9.5f, 0, 0);
    addPoint(c, 10.5f, 0, 0);  // outside: never inserted
    map->insert(c);
    map->updateRobotPosition(Eigen::Vector3d(5.0, 0, 0));  // at the boundary: no slide
    map->sync();
    EXPECT_EQ(map->size(), 2u);
    map->updateRobotPosition(Eigen::Vector3d(5.5, 0, 0));  // crossed: re-centre on the robot
    map->sync();
    EXPECT_EQ(map->size(), 1u);
    EXPECT_EQ(map->windowCenter(), Eigen::Vector3d(5.5, 0, 0));
    std::vector<MapNeighbor> res;
    ASSERT_EQ(map->knn(Eigen::Vector3f(-9.5f, 0, 0), 5, res), 1u);
    EXPECT_EQ(res[0].point, Eigen::Vector3f(9.5f, 0, 0));
}

INSTANTIATE_TEST_SUITE_P(AllMaps, WindowSliding,
                         ::testing::Values("double_buffered", "ikd_tree", "voxel_hash"),
                         mapTypeName);
}  // namespace
}  // namespace locus::test
