// Exact-answer tests of the scan readers on files written here, and of their error handling.
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/io/ScanReaders.h>

#include <cmath>
#include <limits>
#include <random>

#include "io_test_util.h"
#include "locus_test_data.h"

using locus::test::expectError;
using locus::test::put;
using locus::test::writeFile;

namespace
{
const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

/// Header of the mixed-type PCD used below: float x, float y, double z, uint8 intensity,
/// uint16 ring, a 3-byte int8 padding field (COUNT 3), double time.
std::string mixedPcdHeader(const std::string& data, const std::string& sizeLines)
{
    return "# .PCD v0.7 - Point Cloud Data file format\n"
           "VERSION 0.7\n"
           "FIELDS x y z intensity ring _ time\n"
           "SIZE 4 4 8 1 2 1 8\n"
           "TYPE F F F U U I F\n"
           "COUNT 1 1 1 1 1 3 1\n" +
           sizeLines + "VIEWPOINT 0 0 0 1 0 0 0\nDATA " + data + "\n";
}

struct MixedPoint
{
    float x, y;
    double z;
    std::uint8_t i;
    std::uint16_t ring;
    double t;
};
const MixedPoint kMixed[3] = {{1.5f, -2.25f, 3.125, 7, 15, 0.0125},
                              {-0.5f, 100.0f, -1e-3, 255, 0, 0.05},
                              {10.0f, 20.0f, 30.0, 0, 65535, 0.099}};

std::string mixedBinaryRecords(const MixedPoint* p, int n)
{
    std::string s;
    for (int k = 0; k < n; k++)
    {
        put(s, p[k].x);
        put(s, p[k].y);
        put(s, p[k].z);
        put(s, p[k].i);
        put(s, p[k].ring);
        put(s, std::int8_t(-1));
        put(s, std::int8_t(2));
        put(s, std::int8_t(3));
        put(s, p[k].t);
    }
    return s;
}

void expectMixed(const locus::PointCloud& c)
{
    ASSERT_EQ(c.size(), 3u);
    ASSERT_TRUE(c.hasIntensity());
    ASSERT_TRUE(c.hasTime());
    EXPECT_FALSE(c.hasNormals());
    for (int k = 0; k < 3; k++)
    {
        EXPECT_EQ(c.x[k], kMixed[k].x);
        EXPECT_EQ(c.y[k], kMixed[k].y);
        EXPECT_EQ(c.z[k], static_cast<float>(kMixed[k].z));
        EXPECT_EQ(c.intensity[k], static_cast<float>(kMixed[k].i));
        EXPECT_EQ(c.time[k], static_cast<float>(kMixed[k].t));
    }
}
}  // namespace

TEST(IoKittiBin, KnownPointsAndNaNDropping)
{
    const auto dir = locus::test::scratchDir("io_kitti_bin");
    std::string s;
    const float pts[4][4] = {
        {1.0f, 2.0f, 3.0f, 0.5f}, {kNaN, 0, 0, 1}, {-4.5f, 0.25f, 1e3f, 42.0f}, {0, kInf, 0, 1}};
    for (auto& p : pts)
        for (float v : p) put(s, v);
    writeFile(dir + "/000000.bin", s);
    locus::ReadStats st;
    const auto c = locus::readKittiBin(dir + "/000000.bin", &st);
    EXPECT_EQ(st.pointsInFile, 4u);
    EXPECT_EQ(st.nonFiniteDropped, 2u);
    ASSERT_EQ(c.size(), 2u);
    ASSERT_TRUE(c.hasIntensity());
    EXPECT_FALSE(c.hasTime());
    EXPECT_EQ(c.x[0], 1.0f);
    EXPECT_EQ(c.y[0], 2.0f);
    EXPECT_EQ(c.z[0], 3.0f);
    EXPECT_EQ(c.intensity[0], 0.5f);
    EXPECT_EQ(c.x[1], -4.5f);
    EXPECT_EQ(c.y[1], 0.25f);
    EXPECT_EQ(c.z[1], 1000.0f);
    EXPECT_EQ(c.intensity[1], 42.0f);
}

TEST(IoKittiBin, ReusedCloudLosesStaleChannels)
{
    const auto dir = locus::test::scratchDir("io_reuse");
    std::string s4, s3;
    for (float v : {1.f, 2.f, 3.f, 4.f}) put(s4, v);
    for (float v : {5.f, 6.f, 7.f}) put(s3, v);
    writeFile(dir + "/a.bin", s4);
    writeFile(dir + "/b.bin", s3);
    locus::PointCloud c;
    locus::readKittiBin(dir + "/a.bin", c);
    EXPECT_TRUE(c.hasIntensity());
    locus::readBin3(dir + "/b.bin", c);
    ASSERT_EQ(c.size(), 1u);
    EXPECT_FALSE(c.hasIntensity());
    EXPECT_EQ(c.x[0], 5.f);
    EXPECT_EQ(c.z[0], 7.f);
}

TEST(IoBin3, KnownPointsWithoutIntensity)
{
    const auto dir = locus::test::scratchDir("io_bin3");
    std::string s;
    for (float v : {0.5f, -1.5f, 2.5f, 9.f, 8.f, 7.f}) put(s, v);
    writeFile(dir + "/x.bin", s);
    locus::ReadStats st;
    const auto c = locus::readBin3(dir + "/x.bin", &st);
    ASSERT_EQ(c.size(), 2u);
    EXPECT_EQ(st.nonFiniteDropped, 0u);
    EXPECT_FALSE(c.hasIntensity());
    EXPECT_EQ(c.x[0], 0.5f);
    EXPECT_EQ(c.y[0], -1.5f);
    EXPECT_EQ(c.z[1], 7.f);
}

TEST(IoBinReaders, TruncatedAndMissingFilesNameTheFile)
{
    const auto dir = locus::test::scratchDir("io_bin_bad");
    writeFile(dir + "/trunc16.bin", std::string(18, '\0'));
    expectError([&] { locus::readKittiBin(dir + "/trunc16.bin"); },
                {"trunc16.bin", "multiple of 16"});
    writeFile(dir + "/trunc12.bin", std::string(16, '\0'));
    expectError([&] { locus::readBin3(dir + "/trunc12.bin"); }, {"trunc12.bin", "multiple of 12"});
    expectError([&] { locus::readKittiBin(dir + "/missing.bin"); }, {"missing.bin", "not found"});
    expectError([&] { locus::readPcd(dir); }, {dir, "not a regular file"});
}

TEST(IoPcd, BinaryMixedFieldTypes)
{
    const auto dir = locus::test::scratchDir("io_pcd_bin");
    writeFile(dir + "/m.pcd", mixedPcdHeader("binary", "WIDTH 3\nHEIGHT 1\nPOINTS 3\n") +
                                  mixedBinaryRecords(kMixed, 3));
    locus::ReadStats st;
    const auto c = locus::readPcd(dir + "/m.pcd", &st);
    EXPECT_EQ(st.pointsInFile, 3u);
    EXPECT_EQ(st.nonFiniteDropped, 0u);
    expectMixed(c);
}

TEST(IoPcd, WidthHeightZeroUsesPoints)
{
    const auto dir = locus::test::scratchDir("io_pcd_wh0");
    writeFile(dir + "/w0.pcd", mixedPcdHeader("binary", "WIDTH 0\nHEIGHT 0\nPOINTS 3\n") +
                                   mixedBinaryRecords(kMixed, 3));
    expectMixed(locus::readPcd(dir + "/w0.pcd"));
}

TEST(IoPcd, AsciiMixedFieldTypesAndNaN)
{
    const auto dir = locus::test::scratchDir("io_pcd_ascii");
    std::string s = mixedPcdHeader("ascii", "WIDTH 4\nHEIGHT 1\nPOINTS 4\n");
    s += "1.5 -2.25 3.125 7 15 -1 2 3 0.0125\n";
    s += "nan 0 0 1 1 0 0 0 0.01\r\n";  // dropped (CRLF line on purpose)
    s += "  -0.5\t100 -1e-3 255 0 0 0 0 0.05\n\n";
    s += "+10 20 30 0 65535 0 0 0 0.099\n";
    writeFile(dir + "/a.pcd", s);
    locus::ReadStats st;
    const auto c = locus::readPcd(dir + "/a.pcd", &st);
    EXPECT_EQ(st.pointsInFile, 4u);
    EXPECT_EQ(st.nonFiniteDropped, 1u);
    expectMixed(c);
}

TEST(IoPcd, OffsetNanosecondsBecomeSeconds)
{
    const auto dir = locus::test::scratchDir("io_pcd_ns");
    std::string s =
        "VERSION .7\nFIELDS x y z offset_ns\nSIZE 4 4 4 4\nTYPE F F F I\nWIDTH 2\nHEIGHT 1\n"
        "DATA binary\n";
    for (auto [v, ns] : {std::pair<float, std::int32_t>{1.f, 0}, {2.f, 106000000}})
    {
        put(s, v);
        put(s, v);
        put(s, v);
        put(s, ns);
    }
    writeFile(dir + "/ns.pcd", s);
    const auto c = locus::readPcd(dir + "/ns.pcd");
    ASSERT_EQ(c.size(), 2u);
    ASSERT_TRUE(c.hasTime());
    EXPECT_FALSE(c.hasIntensity());
    EXPECT_EQ(c.time[0], 0.f);
    EXPECT_FLOAT_EQ(c.time[1], 0.106f);
}

TEST(IoPcd, MalformedInputsNameFileAndProblem)
{
    const auto dir = locus::test::scratchDir("io_pcd_bad");
    const std::string good =
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
        "POINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
    writeFile(dir + "/good.pcd", good);
    EXPECT_EQ(locus::readPcd(dir + "/good.pcd").size(), 2u);

    auto replaced = [&](const std::string& from, const std::string& to)
    {
        std::string s = good;
        s.replace(s.find(from), from.size(), to);
        return s;
    };
    writeFile(dir + "/wrongline.pcd", replaced("COUNT 1 1 1", "COLOR 1 1 1"));
    expectError([&] { locus::readPcd(dir + "/wrongline.pcd"); },
                {"wrongline.pcd", "line 5", "COLOR"});
    writeFile(dir + "/nosize.pcd", replaced("SIZE 4 4 4\n", ""));
    expectError([&] { locus::readPcd(dir + "/nosize.pcd"); }, {"nosize.pcd", "SIZE"});
    writeFile(dir + "/databefore.pcd",
              "VERSION 0.7\nDATA ascii\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n");
    expectError([&] { locus::readPcd(dir + "/databefore.pcd"); },
                {"databefore.pcd", "DATA before FIELDS"});
    writeFile(dir + "/sizecount.pcd", replaced("SIZE 4 4 4", "SIZE 4 4"));
    expectError([&] { locus::readPcd(dir + "/sizecount.pcd"); },
                {"sizecount.pcd", "SIZE has 2 values"});
    writeFile(dir + "/shortascii.pcd", replaced("4 5 6\n", ""));
    expectError([&] { locus::readPcd(dir + "/shortascii.pcd"); },
                {"shortascii.pcd", "only 1 of POINTS 2"});
    writeFile(dir + "/badnum.pcd", replaced("4 5 6", "4 five 6"));
    expectError([&] { locus::readPcd(dir + "/badnum.pcd"); }, {"badnum.pcd", "line 11", "five"});
    writeFile(dir + "/fewcols.pcd", replaced("4 5 6", "4 5"));
    expectError([&] { locus::readPcd(dir + "/fewcols.pcd"); },
                {"fewcols.pcd", "expected 3 values"});
    writeFile(dir + "/points.pcd", replaced("POINTS 2", "POINTS 5"));
    expectError([&] { locus::readPcd(dir + "/points.pcd"); }, {"points.pcd", "disagrees"});
    writeFile(dir + "/nox.pcd", replaced("FIELDS x y z", "FIELDS a y z"));
    expectError([&] { locus::readPcd(dir + "/nox.pcd"); }, {"nox.pcd", "no x, y and z"});
    writeFile(dir + "/f2.pcd", replaced("SIZE 4 4 4", "SIZE 2 4 4"));
    expectError([&] { locus::readPcd(dir + "/f2.pcd"); }, {"f2.pcd", "TYPE F with SIZE 2"});
    writeFile(dir + "/nodata.pcd", good.substr(0, good.find("DATA")));
    expectError([&] { locus::readPcd(dir + "/nodata.pcd"); },
                {"nodata.pcd", "without a DATA line"});
    writeFile(dir + "/comp.pcd", replaced("DATA ascii", "DATA binary_compressed"));
    expectError([&] { locus::readPcd(dir + "/comp.pcd"); }, {"comp.pcd", "binary_compressed"});
    std::string bin = replaced("DATA ascii\n1 2 3\n4 5 6\n", "DATA binary\n");
    for (int k = 0; k < 5; k++) put(bin, 1.0f);  // 20 of the 24 bytes
    writeFile(dir + "/shortbin.pcd", bin);
    expectError([&] { locus::readPcd(dir + "/shortbin.pcd"); },
                {"shortbin.pcd", "20 bytes", "truncated"});
    writeFile(dir + "/empty.pcd", "");
    expectError([&] { locus::readPcd(dir + "/empty.pcd"); }, {"empty.pcd"});
    expectError([&] { locus::readPcd(dir + "/missing.pcd"); }, {"missing.pcd", "not found"});
}

namespace
{
std::string plyHeader(const std::string& format, const std::string& body)
{
    return "ply\nformat " + format + " 1.0\ncomment written by test_io\n" + body + "end_header\n";
}
}  // namespace

TEST(IoPly, AsciiVertexWithIntensityAndFaces)
{
    const auto dir = locus::test::scratchDir("io_ply_ascii");
    std::string s =
        plyHeader("ascii",
                  "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                  "property uchar red\nproperty float intensity\nelement face 1\n"
                  "property list uchar int vertex_indices\n");
    s += "1 2 3 255 0.5\n-1 -2 -3 0 10\ninf 0 0 1 1\n3 0 1 2\n";
    writeFile(dir + "/a.ply", s);
    locus::ReadStats st;
    const auto c = locus::readPly(dir + "/a.ply", &st);
    EXPECT_EQ(st.pointsInFile, 3u);
    EXPECT_EQ(st.nonFiniteDropped, 1u);
    ASSERT_EQ(c.size(), 2u);
    ASSERT_TRUE(c.hasIntensity());
    EXPECT_EQ(c.x[0], 1.f);
    EXPECT_EQ(c.z[1], -3.f);
    EXPECT_EQ(c.intensity[0], 0.5f);
    EXPECT_EQ(c.intensity[1], 10.f);
}

TEST(IoPly, BinaryDoubleCoordinatesScalarIntensityAfterSkippedElement)
{
    const auto dir = locus::test::scratchDir("io_ply_bin");
    // An element with a list BEFORE the vertices must be skipped correctly.
    std::string s =
        plyHeader("binary_little_endian",
                  "element meta 2\nproperty list uchar int ids\nproperty short code\n"
                  "element vertex 2\nproperty double x\nproperty double y\nproperty double z\n"
                  "property float scalar_intensity\n");
    put(s, std::uint8_t(2));
    put(s, std::int32_t(7));
    put(s, std::int32_t(8));
    put(s, std::int16_t(-1));
    put(s, std::uint8_t(0));
    put(s, std::int16_t(5));
    put(s, 0.125);
    put(s, -7.5);
    put(s, 1e4);
    put(s, 3.f);
    put(s, 1.0);
    put(s, 2.0);
    put(s, 3.0);
    put(s, 0.f);
    writeFile(dir + "/b.ply", s);
    const auto c = locus::readPly(dir + "/b.ply");
    ASSERT_EQ(c.size(), 2u);
    ASSERT_TRUE(c.hasIntensity());
    EXPECT_EQ(c.x[0], 0.125f);
    EXPECT_EQ(c.y[0], -7.5f);
    EXPECT_EQ(c.z[0], 1e4f);
    EXPECT_EQ(c.intensity[0], 3.f);
    EXPECT_EQ(c.x[1], 1.f);
    EXPECT_EQ(c.intensity[1], 0.f);
}

TEST(IoPly, HugeElementCountsBeforeTheVerticesNeverLoop)
{
    // Found by fuzz_ply: a binary header claiming 10^18 records of an element with no properties
    // (each record 0 bytes) looped 10^18 times in the instrumented fuzz build (an optimised build
    // drops the empty loop, so this test passes there either way; the fuzzer's input is kept in
    // tests/fuzz/corpus/ply/ so that fuzz_ply replays it first). Records without properties are
    // skipped at once; a count the remaining bytes cannot hold fails at once.
    const auto dir = locus::test::scratchDir("io_ply_huge");
    const std::string vertex =
        "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n";
    std::string empty =
        plyHeader("binary_little_endian", "element camera 1000000000000000000\n" + vertex);
    put(empty, 1.f);
    put(empty, 2.f);
    put(empty, 3.f);
    writeFile(dir + "/empty_records.ply", empty);
    const auto c = locus::readPly(dir + "/empty_records.ply");
    ASSERT_EQ(c.size(), 1u);
    EXPECT_EQ(c.z[0], 3.f);
    std::string huge = plyHeader(
        "binary_little_endian", "element meta 1000000000000000000\nproperty uchar code\n" + vertex);
    for (int k = 0; k < 3; k++) put(huge, 1.f);
    writeFile(dir + "/huge_count.ply", huge);
    expectError([&] { locus::readPly(dir + "/huge_count.ply"); },
                {"huge_count.ply", "data ends inside element 'meta'"});
}

TEST(IoPly, MalformedInputsNameFileAndProblem)
{
    const auto dir = locus::test::scratchDir("io_ply_bad");
    const std::string hdr =
        "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n";
    std::string bin = plyHeader("binary_little_endian", hdr);
    for (int k = 0; k < 5; k++) put(bin, 1.f);
    writeFile(dir + "/short.ply", bin);
    expectError([&] { locus::readPly(dir + "/short.ply"); }, {"short.ply", "truncated"});
    writeFile(dir + "/shortascii.ply", plyHeader("ascii", hdr) + "1 2 3\n");
    expectError([&] { locus::readPly(dir + "/shortascii.ply"); },
                {"shortascii.ply", "only 1 of 2"});
    writeFile(dir + "/noend.ply", "ply\nformat ascii 1.0\n" + hdr);
    expectError([&] { locus::readPly(dir + "/noend.ply"); }, {"noend.ply", "end_header"});
    writeFile(dir + "/be.ply", plyHeader("binary_big_endian", hdr));
    expectError([&] { locus::readPly(dir + "/be.ply"); }, {"be.ply", "big_endian"});
    writeFile(dir + "/notply.ply", "PCD\n");
    expectError([&] { locus::readPly(dir + "/notply.ply"); }, {"notply.ply", "not a PLY"});
    writeFile(dir + "/novertex.ply", plyHeader("ascii", "element face 0\n"));
    expectError([&] { locus::readPly(dir + "/novertex.ply"); }, {"novertex.ply", "no vertex"});
    writeFile(dir + "/badtype.ply", plyHeader("ascii", "element vertex 1\nproperty float128 x\n"));
    expectError([&] { locus::readPly(dir + "/badtype.ply"); },
                {"badtype.ply", "line 5", "float128"});
}

TEST(IoReadCloud, DispatchAndUnknownFormat)
{
    const auto dir = locus::test::scratchDir("io_readcloud");
    std::string s;
    for (float v : {1.f, 2.f, 3.f, 4.f}) put(s, v);
    writeFile(dir + "/s.bin", s);
    writeFile(dir + "/s.xyz", s.substr(0, 12));
    EXPECT_TRUE(locus::readCloud(dir + "/s.bin").hasIntensity());  // auto: .bin = KITTI
    EXPECT_FALSE(locus::readCloud(dir + "/s.xyz", "bin3").hasIntensity());
    expectError([&] { locus::readCloud(dir + "/s.bin", "las"); },
                {"s.bin", "unknown scan format 'las'"});
    expectError([&] { locus::readCloud(dir + "/s.xyz"); }, {"s.xyz", "extension"});
    EXPECT_TRUE(locus::isCloudFormat("bin3"));
    EXPECT_FALSE(locus::isCloudFormat("BIN"));
    EXPECT_EQ(locus::cloudFormatExtension("bin3"), ".bin");
}

// Every prefix and many random corruptions of valid files either parse or throw locus::Error:
// never a crash or another exception type (bounds are checked everywhere).
TEST(IoScanReaders, TruncatedAndCorruptedFilesNeverCrash)
{
    const auto dir = locus::test::scratchDir("io_fuzz");
    std::string pcdAscii = mixedPcdHeader("ascii", "WIDTH 2\nHEIGHT 1\nPOINTS 2\n") +
                           "1 2 3 4 5 6 7 8 9\n1 2 3 4 5 6 7 8 9\n";
    const std::string pcdBin =
        mixedPcdHeader("binary", "WIDTH 0\nHEIGHT 0\nPOINTS 3\n") + mixedBinaryRecords(kMixed, 3);
    std::string plyBin = plyHeader(
        "binary_little_endian",
        "element meta 1\nproperty list uchar int ids\nelement vertex 2\nproperty float x\n"
        "property float y\nproperty float z\n");
    put(plyBin, std::uint8_t(1));
    put(plyBin, std::int32_t(1));
    for (int k = 0; k < 6; k++) put(plyBin, 0.5f);
    const std::string plyAscii =
        plyHeader("ascii",
                  "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n") +
        "1 2 3\n4 5 6\n";
    struct Case
    {
        std::string name, bytes, format;
    };
    const Case cases[] = {{"a.pcd", pcdAscii, "pcd"},
                          {"b.pcd", pcdBin, "pcd"},
                          {"c.ply", plyBin, "ply"},
                          {"d.ply", plyAscii, "ply"}};
    std::mt19937 rng(11);
    std::size_t parsed = 0, rejected = 0;
    auto attempt = [&](const std::string& path, const std::string& format)
    {
        try
        {
            locus::readCloud(path, format);
            parsed++;
        }
        catch (const locus::Error& e)
        {
            rejected++;
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        }
    };
    for (const auto& c : cases)
    {
        const std::string path = dir + "/" + c.name;
        for (std::size_t n = 0; n < c.bytes.size(); n++)
        {
            writeFile(path, c.bytes.substr(0, n));
            attempt(path, c.format);
        }
        for (int k = 0; k < 300; k++)
        {
            std::string s = c.bytes;
            const int flips = 1 + static_cast<int>(rng() % 4);
            for (int f = 0; f < flips; f++) s[rng() % s.size()] = static_cast<char>(rng() & 0xff);
            writeFile(path, s);
            attempt(path, c.format);
        }
    }
    EXPECT_GT(rejected, 100u);  // truncations of the header must be rejected
    EXPECT_GT(parsed, 10u);     // byte flips inside binary payloads still parse
}
