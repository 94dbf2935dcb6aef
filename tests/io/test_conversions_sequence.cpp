// PointCloud <-> MRPT points maps, and the sequence side files (scan lists, times, KITTI poses).
#include <gtest/gtest.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/SequenceFiles.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/maps/CSimplePointsMap.h>

#include <filesystem>

#include "io_test_util.h"
#include "locus_test_data.h"

using locus::test::expectError;
using locus::test::writeFile;

TEST(IoPointsMapConversion, IntensityGivesXYZIMapAndRoundTrips)
{
    locus::PointCloud c;
    c.push_back(1, 2, 3);
    c.push_back(-4, 5.5f, 6);
    c.intensity = {0.25f, 811.f};
    c.time = {0.f, 0.05f};
    const auto m = locus::toPointsMap(c);
    const auto* xyzi = dynamic_cast<const mrpt::maps::CPointsMapXYZI*>(m.get());
    ASSERT_NE(xyzi, nullptr);
    ASSERT_EQ(m->size(), 2u);
    EXPECT_EQ(xyzi->getPointIntensity(1), 811.f);
    float x, y, z;
    m->getPoint(1, x, y, z);
    EXPECT_EQ(x, -4.f);
    EXPECT_EQ(y, 5.5f);
    EXPECT_EQ(z, 6.f);

    locus::PointCloud back;
    back.nx = {9.f};  // stale channels must be cleared
    locus::fromPointsMap(*m, back);
    ASSERT_EQ(back.size(), 2u);
    EXPECT_EQ(back.x, c.x);
    EXPECT_EQ(back.y, c.y);
    EXPECT_EQ(back.z, c.z);
    EXPECT_EQ(back.intensity, c.intensity);
    EXPECT_FALSE(back.hasNormals());
    EXPECT_FALSE(back.hasTime());
}

TEST(IoPointsMapConversion, NoIntensityGivesSimpleMap)
{
    locus::PointCloud c;
    for (int i = 0; i < 100; i++) c.push_back(i, -i, 0.5f * i);
    const auto m = locus::toPointsMap(c);
    EXPECT_NE(dynamic_cast<const mrpt::maps::CSimplePointsMap*>(m.get()), nullptr);
    ASSERT_EQ(m->size(), 100u);
    locus::PointCloud back;
    locus::fromPointsMap(*m, back);
    EXPECT_EQ(back.z, c.z);
    EXPECT_FALSE(back.hasIntensity());
    locus::PointCloud bad = c;
    bad.intensity = {1.f};
    EXPECT_THROW(locus::toPointsMap(bad), locus::Error);
}

TEST(IoSequenceFiles, NaturalOrderAndFormatFilter)
{
    EXPECT_TRUE(locus::naturalLess("full2.pcd", "full10.pcd"));
    EXPECT_FALSE(locus::naturalLess("full10.pcd", "full2.pcd"));
    EXPECT_TRUE(locus::naturalLess("000009.bin", "000010.bin"));
    EXPECT_TRUE(locus::naturalLess("a.pcd", "b.pcd"));
    EXPECT_FALSE(locus::naturalLess("a.pcd", "a.pcd"));
    const auto dir = locus::test::scratchDir("io_list");
    for (const char* n : {"full10.pcd", "full2.PCD", "full1.pcd", "notes.txt", "x.bin"})
        writeFile(dir + "/" + n, "");
    std::filesystem::create_directories(dir + "/sub.pcd");
    const auto files = locus::listScanFiles(dir, "pcd");
    ASSERT_EQ(files.size(), 3u);
    EXPECT_EQ(std::filesystem::path(files[0]).filename(), "full1.pcd");
    EXPECT_EQ(std::filesystem::path(files[1]).filename(), "full2.PCD");
    EXPECT_EQ(std::filesystem::path(files[2]).filename(), "full10.pcd");
    EXPECT_EQ(locus::listScanFiles(dir, "bin3").size(), 1u);
    expectError([&] { locus::listScanFiles(dir, "ply"); }, {dir, "no .ply file"});
    const auto empty = locus::test::scratchDir("io_list_empty");
    expectError([&] { locus::listScanFiles(empty, "bin"); }, {empty, "empty"});
    expectError([&] { locus::listScanFiles(dir + "/nope", "bin"); }, {"nope", "not found"});
}

TEST(IoSequenceFiles, TimesAndKittiPoses)
{
    const auto dir = locus::test::scratchDir("io_seqfiles");
    writeFile(dir + "/t.txt", "# times\n1630577758.569490\n\n1630577759.068947\n");
    const auto t = locus::readTimesFile(dir + "/t.txt");
    ASSERT_EQ(t.size(), 2u);
    EXPECT_DOUBLE_EQ(t[1], 1630577759.068947);
    writeFile(dir + "/bad_t.txt", "1.0\n2.0 3.0\n");
    expectError([&] { locus::readTimesFile(dir + "/bad_t.txt"); }, {"bad_t.txt:2"});
    writeFile(dir + "/back_t.txt", "2.0\n1.0\n");
    expectError([&] { locus::readTimesFile(dir + "/back_t.txt"); }, {"back_t.txt:2", "backwards"});
    expectError([&] { locus::readTimesFile(dir + "/none.txt"); }, {"none.txt", "not found"});

    // 90 deg about z, t = (1, 2, 3)
    writeFile(dir + "/p.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n0 -1 0 1 1 0 0 2 0 0 1 3\n");
    const auto P = locus::readKittiPoses(dir + "/p.txt");
    ASSERT_EQ(P.size(), 2u);
    EXPECT_LT((P[0].matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(P[1].translation().y(), 2.0, 1e-12);
    EXPECT_NEAR(P[1].linear()(1, 0), 1.0, 1e-12);
    writeFile(dir + "/p11.txt", "1 0 0 0 0 1 0 0 0 0 1\n");
    expectError([&] { locus::readKittiPoses(dir + "/p11.txt"); }, {"p11.txt:1", "12 numbers"});
    writeFile(dir + "/pscale.txt", "1 0 0 0 0 1 0 0 0 0 2 0\n");
    expectError([&] { locus::readKittiPoses(dir + "/pscale.txt"); },
                {"pscale.txt:1", "orthonormal"});
}
