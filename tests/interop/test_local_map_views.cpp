// The odometry's local map as an MRPT points map and as an mrpt::opengl object.
#include <gtest/gtest.h>
#include <locus/interop/LocalMapViews.h>
#include <locus/io/RawlogReader.h>
#include <locus/odometry/LidarOdometry.h>

#include "locus_test_data.h"

TEST(LocalMapViews, PointsMapAndGlObjectHoldTheLocalMap)
{
    locus::LidarOdometry odom(locus::OdometryParams::defaults());
    locus::RawlogReader reader(locus::test::sourcePath("sample/balm_os0_indoor_30.rawlog"));
    mrpt::obs::CObservation::Ptr obs;
    for (int i = 0; i < 6 && reader.next(obs); i++) odom.process(obs);
    ASSERT_EQ(odom.scansProcessed(), 6u);
    locus::PointCloud c;
    odom.localMap().exportPoints(c);
    ASSERT_GT(c.size(), 1000u);
    const auto pm = locus::localMapAsPointsMap(odom.localMap());
    ASSERT_EQ(pm->size(), c.size());
    float x, y, z;
    pm->getPoint(17, x, y, z);
    EXPECT_EQ(x, c.x[17]);
    EXPECT_EQ(z, c.z[17]);
    // Any MRPT map algorithm applies: its bounding box is the cloud's.
    const auto box = pm->boundingBox();
    EXPECT_LE(box.min.x, c.x[17]);
    EXPECT_GE(box.max.x, c.x[17]);
    const auto gl = locus::localMapAsGlObject(odom.localMap(), 3.0f);
    ASSERT_EQ(gl->size(), c.size());
    EXPECT_EQ(gl->getPointSize(), 3.0f);
    const auto p = gl->getPoint3Df(17);
    EXPECT_EQ(p.x, c.x[17]);
}
