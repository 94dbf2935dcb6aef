// Feeds two synthetic observations to locus::LidarOdometry and prints the pose: proves that the
// installed headers, libraries and CMake package are usable from outside the source tree.
#include <locus/odometry/LidarOdometry.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservationPointCloud.h>

#include <cmath>
#include <cstdio>

int main()
{
    locus::LidarOdometry odom(locus::OdometryParams::defaults());
    for (int k = 0; k < 2; k++)
    {
        auto obs = mrpt::obs::CObservationPointCloud::Create();
        auto pts = mrpt::maps::CSimplePointsMap::Create();
        // walls of a 10 x 8 x 3 m box, seen from the origin, moved 0.1 m in x at k = 1
        for (int i = 0; i < 60; i++)
            for (int j = 0; j < 30; j++)
            {
                const float u = -5 + 10.f * i / 59, v = -4 + 8.f * i / 59, z = -1 + 3.f * j / 29;
                const float dx = -0.1f * k;
                pts->insertPoint(u + dx, -4, z);
                pts->insertPoint(u + dx, 4, z);
                pts->insertPoint(-5 + dx, v, z);
                pts->insertPoint(5 + dx, v, z);
                pts->insertPoint(u + dx, v, -1);
            }
        obs->pointcloud = pts;
        obs->timestamp = mrpt::Clock::fromDouble(100.0 + 0.1 * k);
        if (!odom.process(obs)) return 2;
    }
    const auto p = odom.currentPose();
    std::printf("x=%.4f\n", p.T.translation().x());
    return std::abs(p.T.translation().x() - 0.1) < 0.02 ? 0 : 1;
}
