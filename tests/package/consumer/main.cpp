// Feeds two synthetic observations to locus::LidarOdometry and prints the pose, then uses the
// MRPT-facing API (locus::interop): the local map as an MRPT points map, registered against the
// second scan with PointsMapIcp (CICP's shape). Proves that the installed headers, libraries and
// CMake package are usable from outside the source tree.
#include <locus/interop/LocalMapViews.h>
#include <locus/interop/PointsMapIcp.h>
#include <locus/odometry/LidarOdometry.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservationPointCloud.h>

#include <cmath>
#include <cstdio>

int main()
{
    locus::LidarOdometry odom(locus::OdometryParams::defaults());
    mrpt::maps::CSimplePointsMap::Ptr last;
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
        last = pts;
        obs->timestamp = mrpt::Clock::fromDouble(100.0 + 0.1 * k);
        if (!odom.process(obs)) return 2;
    }
    const auto p = odom.currentPose();
    std::printf("x=%.4f\n", p.T.translation().x());
    if (std::abs(p.T.translation().x() - 0.1) >= 0.02) return 1;
    // The map (world frame = first scan) against the last scan (body frame): the scan's pose.
    const auto map = locus::localMapAsPointsMap(odom.localMap());
    if (map->size() < 100) return 3;
    locus::PointsMapIcp icp;
    const auto r = icp.align(*map, *last, mrpt::poses::CPose3D());
    std::printf("icp x=%.4f goodness=%.2f\n", r.pose.mean.x(), r.goodness);
    return r.valid && std::abs(r.pose.mean.x() - 0.1) < 0.02 ? 0 : 4;
}
