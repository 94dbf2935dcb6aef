#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/io/RunOutputsMrpt.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/io/CMemoryStream.h>
#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/obs/CObservation3DRangeScan.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/serialization/CArchive.h>

#include <filesystem>
#include <random>
#include <vector>

#include "locus_test_data.h"

namespace
{
std::vector<std::uint8_t> gunzip(const std::string& path)
{
    mrpt::io::CFileGZInputStream f(path);
    std::vector<std::uint8_t> out;
    std::uint8_t buf[4096];
    for (std::size_t n; (n = f.Read(buf, sizeof buf)) > 0;) out.insert(out.end(), buf, buf + n);
    return out;
}

locus::PointCloud randomCloud(std::mt19937& rng, std::size_t n)
{
    std::uniform_real_distribution<float> U(-10.f, 10.f);
    locus::PointCloud c;
    for (std::size_t i = 0; i < n; i++) c.push_back(U(rng), U(rng), U(rng));
    return c;
}
}  // namespace

TEST(KeyframeSimplemap, SpooledFileHasTheBytesOfMrptsOwnSimplemapSerialization)
{
    // The keyframes go to a spool file as they come (bounded memory); the saved file must be
    // exactly what MRPT writes for the same CSimpleMap held in memory, and read back by it.
    const auto dir = locus::test::scratchDir("simplemap_spool");
    std::mt19937 rng(3);
    std::vector<mrpt::poses::CPose3DPDFGaussian> poses;
    std::vector<locus::PointCloud> clouds;
    for (int k = 0; k < 3; k++)
    {
        mrpt::poses::CPose3DPDFGaussian p(mrpt::poses::CPose3D(k, 0.5 * k, 0, 0.1 * k, 0, 0));
        p.cov.setIdentity();
        p.cov *= 1e-4 * (k + 1);
        poses.push_back(p);
        clouds.push_back(randomCloud(rng, 50 + 10 * k));
    }
    const std::string spool = dir + "/m.simplemap.keyframes.tmp";
    mrpt::maps::CSimpleMap reference;
    {
        locus::KeyframeSimplemap sm(locus::KeyframeObservation::RangeScan3D, "LOCUS_KEYFRAME",
                                    spool);
        EXPECT_TRUE(std::filesystem::exists(spool));
        for (int k = 0; k < 3; k++) sm.add(poses[k], clouds[k], 1000.0 + k);
        EXPECT_EQ(sm.size(), 3u);
        sm.save(dir + "/m.simplemap");
        EXPECT_FALSE(std::filesystem::exists(spool));
        EXPECT_THROW(sm.add(poses[0], clouds[0], 1.0), locus::Error);
    }
    // the same map built in memory, the way MRPT programs build one
    for (int k = 0; k < 3; k++)
    {
        auto obs = mrpt::obs::CObservation3DRangeScan::Create();
        obs->hasPoints3D = true;
        obs->resizePoints3DVectors(clouds[k].size());
        obs->points3D_x = clouds[k].x;
        obs->points3D_y = clouds[k].y;
        obs->points3D_z = clouds[k].z;
        float maxRange = 0;
        for (std::size_t i = 0; i < clouds[k].size(); i++)
            maxRange = std::max(maxRange, clouds[k].point(i).norm());
        obs->maxRange = std::max(maxRange, 1.0f);
        obs->sensorLabel = "LOCUS_KEYFRAME";
        obs->timestamp = mrpt::Clock::fromDouble(1000.0 + k);
        auto sf = mrpt::obs::CSensoryFrame::Create();
        sf->insert(obs);
        reference.insert(mrpt::poses::CPose3DPDFGaussian::Create(poses[k]), sf);
    }
    mrpt::io::CMemoryStream mem;
    auto arch = mrpt::serialization::archiveFrom(mem);
    arch << reference;
    const auto* b = static_cast<const std::uint8_t*>(mem.getRawBufferData());
    const std::vector<std::uint8_t> expected(b, b + mem.getTotalBytesCount());
    const std::vector<std::uint8_t> written = gunzip(dir + "/m.simplemap");
    ASSERT_EQ(written.size(), expected.size());
    EXPECT_TRUE(written == expected);
    mrpt::maps::CSimpleMap back;
    ASSERT_TRUE(back.loadFromFile(dir + "/m.simplemap"));
    ASSERT_EQ(back.size(), 3u);
    mrpt::poses::CPose3DPDF::Ptr pdf;
    mrpt::obs::CSensoryFrame::Ptr sf;
    back.get(2, pdf, sf);
    EXPECT_NEAR(pdf->getMeanVal().x(), 2.0, 1e-12);
    EXPECT_EQ(sf->size(), 1u);
}

TEST(KeyframeSimplemap, UnwritableSpoolIsNamed)
{
    try
    {
        locus::KeyframeSimplemap sm(locus::KeyframeObservation::RangeScan3D, "L",
                                    "/nonexistent_dir/x.simplemap.keyframes.tmp");
        FAIL() << "no error";
    }
    catch (const locus::Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("/nonexistent_dir/x.simplemap.keyframes.tmp"),
                  std::string::npos)
            << e.what();
    }
}
