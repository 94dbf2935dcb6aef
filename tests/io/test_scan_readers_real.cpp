// One file of every shared format, with the point counts stated in each folder's SOURCE.md.
#include <gtest/gtest.h>
#include <locus/io/ScanReaders.h>

#include <algorithm>
#include <filesystem>

#include "locus_test_data.h"

namespace
{
void expectRange(const std::vector<float>& v, float lo, float hi)
{
    ASSERT_FALSE(v.empty());
    const auto [mn, mx] = std::minmax_element(v.begin(), v.end());
    EXPECT_GE(*mn, lo);
    EXPECT_LE(*mx, hi);
}
}  // namespace

TEST(IoRealData, SmallGicpPly)
{
    LOCUS_REQUIRE_DATA("registration_pairs/small_gicp/source.ply");
    locus::ReadStats st;
    const auto s =
        locus::readPly(locus::test::dataPath("registration_pairs/small_gicp/source.ply"), &st);
    EXPECT_EQ(s.size(), 69792u);
    EXPECT_EQ(st.nonFiniteDropped, 0u);
    EXPECT_TRUE(s.hasIntensity());  // scalar_intensity
    const auto t =
        locus::readCloud(locus::test::dataPath("registration_pairs/small_gicp/target.ply"));
    EXPECT_EQ(t.size(), 69088u);
}

TEST(IoRealData, FastGicpAndLocusGaragePcd)
{
    LOCUS_REQUIRE_DATA("registration_pairs/fast_gicp/251370668.pcd");
    const auto t =
        locus::readPcd(locus::test::dataPath("registration_pairs/fast_gicp/251370668.pcd"));
    EXPECT_EQ(t.size(), 69088u);
    EXPECT_TRUE(t.hasIntensity());
    EXPECT_EQ(
        locus::readPcd(locus::test::dataPath("registration_pairs/fast_gicp/251371071.pcd")).size(),
        69792u);
    LOCUS_REQUIRE_DATA("registration_pairs/locus_garage/query_82_garage.pcd");
    EXPECT_EQ(
        locus::readPcd(locus::test::dataPath("registration_pairs/locus_garage/query_82_garage.pcd"))
            .size(),
        811u);
    EXPECT_EQ(locus::readPcd(
                  locus::test::dataPath("registration_pairs/locus_garage/reference_82_garage.pcd"))
                  .size(),
              8112u);
}

TEST(IoRealData, UdacityHdl64Pcd)
{
    LOCUS_REQUIRE_DATA("udacity_kitti_raw_hdl64/data_1/0000000000.pcd");
    const auto c =
        locus::readPcd(locus::test::dataPath("udacity_kitti_raw_hdl64/data_1/0000000000.pcd"));
    EXPECT_GE(c.size(), 114396u);
    EXPECT_LE(c.size(), 123784u);
    EXPECT_EQ(c.size(), 119978u);        // WIDTH in its header
    expectRange(c.intensity, 0.f, 1.f);  // KITTI reflectance
}

TEST(IoRealData, BalmKittiBin)
{
    LOCUS_REQUIRE_DATA("balm_os0_indoor/scans/000000.bin");
    const std::string p = locus::test::dataPath("balm_os0_indoor/scans/000000.bin");
    locus::ReadStats st;
    const auto c = locus::readKittiBin(p, &st);
    EXPECT_EQ(c.size() + st.nonFiniteDropped, std::filesystem::file_size(p) / 16);
    EXPECT_GE(c.size(), 64055u);
    EXPECT_LE(c.size(), 90252u);
    expectRange(c.intensity, 2.f, 811.f);
}

TEST(IoRealData, GtsamKittiBin3)
{
    LOCUS_REQUIRE_DATA("gtsam_points_kitti_newer/kitti_00_pair/000000.bin");
    EXPECT_EQ(
        locus::readBin3(locus::test::dataPath("gtsam_points_kitti_newer/kitti_00_pair/000000.bin"))
            .size(),
        124668u);
    const auto c1 =
        locus::readBin3(locus::test::dataPath("gtsam_points_kitti_newer/kitti_00_pair/000001.bin"));
    EXPECT_EQ(c1.size(), 124605u);
    EXPECT_FALSE(c1.hasIntensity());
}

TEST(IoRealData, NebulaVlp16WidthHeightZero)
{
    const std::string rel = "nebula_static_vlp16_hesai/velodyne_vlp16/1673400472138016708.pcd";
    LOCUS_REQUIRE_DATA(rel);
    const auto c = locus::readPcd(locus::test::dataPath(rel));
    EXPECT_EQ(c.size(), 14673u);  // POINTS (WIDTH 0, HEIGHT 0)
    EXPECT_TRUE(c.hasIntensity());
    EXPECT_FALSE(c.hasTime());  // its time field is the absolute `time_stamp`
    const std::string rel40 = "nebula_static_vlp16_hesai/hesai_pandar40p/1673400149711850138.pcd";
    const auto p40 = locus::readPcd(locus::test::dataPath(rel40));
    EXPECT_GE(p40.size(), 108633u);
    EXPECT_LE(p40.size(), 108785u);
}

TEST(IoRealData, OusterAndArgoversePerPointTime)
{
    const std::string os = "ouster_os1_128_3frames/decoded_pcd/os1_128_00_frame01795.pcd";
    LOCUS_REQUIRE_DATA(os);
    const auto o = locus::readPcd(locus::test::dataPath(os));
    EXPECT_EQ(o.size(), 107647u);
    ASSERT_TRUE(o.hasTime());  // field t
    expectRange(o.time, 0.f, 0.1f);
    expectRange(o.intensity, 0.f, 255.f);

    const std::string av = "argoverse2_sweep_pair/decoded/315966265259836000.pcd";
    LOCUS_REQUIRE_DATA(av);
    const auto a = locus::readPcd(locus::test::dataPath(av));
    EXPECT_EQ(a.size(), 99229u);
    ASSERT_TRUE(a.hasTime());  // offset_ns, converted to seconds
    expectRange(a.time, 0.f, 0.11f);
    EXPECT_GT(*std::max_element(a.time.begin(), a.time.end()), 0.09f);
}
