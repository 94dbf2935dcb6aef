// RawlogWriter / RawlogReader: round trip, both rawlog layouts, truncation and garbage.
#include <gtest/gtest.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/RawlogReader.h>
#include <locus/io/RawlogWriter.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/io/CFileOutputStream.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPosePDFGaussian.h>
#include <mrpt/serialization/CArchive.h>

#include <filesystem>
#include <functional>

#include "io_test_util.h"
#include "locus_test_data.h"

using locus::test::expectError;

namespace
{
mrpt::obs::CObservationPointCloud::Ptr makeScan(int k)
{
    locus::PointCloud c;
    for (int i = 0; i < 50 + k; i++) c.push_back(0.1f * i + k, -0.2f * i, 0.01f * i * k);
    c.intensity.resize(c.size());
    for (std::size_t i = 0; i < c.size(); i++) c.intensity[i] = static_cast<float>(i % 7);
    auto o = mrpt::obs::CObservationPointCloud::Create();
    o->sensorLabel = "lidar";
    o->timestamp = mrpt::Clock::fromDouble(1630577758.5 + 0.5 * k);
    o->sensorPose = mrpt::poses::CPose3D(0.1, 0, 0.3, 0.5, 0, 0);
    o->pointcloud = locus::toPointsMap(c);
    return o;
}

void expectSameScan(const mrpt::obs::CObservation::Ptr& got, int k)
{
    const auto want = makeScan(k);
    auto pc = std::dynamic_pointer_cast<mrpt::obs::CObservationPointCloud>(got);
    ASSERT_TRUE(pc) << "observation " << k << " is " << got->GetRuntimeClass()->className;
    EXPECT_EQ(pc->sensorLabel, "lidar");
    EXPECT_EQ(pc->timestamp, want->timestamp);
    EXPECT_EQ(pc->sensorPose, want->sensorPose);
    ASSERT_TRUE(pc->pointcloud);
    locus::PointCloud a, b;
    locus::fromPointsMap(*pc->pointcloud, a);
    locus::fromPointsMap(*want->pointcloud, b);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.z, b.z);
    EXPECT_EQ(a.intensity, b.intensity);
}

std::string writeFiveScans(const std::string& path)
{
    locus::RawlogWriter w(path);
    for (int k = 0; k < 5; k++)
    {
        w.write(makeScan(k));
        if (k == 2)
        {
            mrpt::obs::CObservationIMU imu;
            imu.sensorLabel = "imu";
            imu.timestamp = mrpt::Clock::fromDouble(1630577759.6);
            imu.set(mrpt::obs::IMU_WZ, 0.25);
            w.write(imu);
        }
    }
    EXPECT_EQ(w.count(), 6u);
    w.close();
    return path;
}
}  // namespace

TEST(IoRawlog, WriterReaderRoundTrip)
{
    const auto dir = locus::test::scratchDir("io_rawlog_rt");
    const auto path = writeFiveScans(dir + "/five.rawlog");
    // The writer gzips.
    const std::string bytes = locus::test::readFileBytes(path);
    ASSERT_GT(bytes.size(), 2u);
    EXPECT_EQ(static_cast<unsigned char>(bytes[0]), 0x1f);
    EXPECT_EQ(static_cast<unsigned char>(bytes[1]), 0x8b);

    locus::RawlogReader r(path);
    mrpt::obs::CObservation::Ptr o;
    int scans = 0;
    while (r.next(o))
    {
        ASSERT_TRUE(o);
        if (auto imu = std::dynamic_pointer_cast<mrpt::obs::CObservationIMU>(o))
        {
            EXPECT_EQ(scans, 3);
            EXPECT_EQ(imu->sensorLabel, "imu");
            EXPECT_EQ(imu->get(mrpt::obs::IMU_WZ), 0.25);
            continue;
        }
        expectSameScan(o, scans++);
    }
    EXPECT_EQ(scans, 5);
    EXPECT_FALSE(o);
    EXPECT_EQ(r.observationsRead(), 6u);
    EXPECT_FALSE(r.isSensoryFrameFormat());
    EXPECT_FALSE(r.next(o));  // stays at the end
}

TEST(IoRawlog, TruncatedFileIsAnErrorNamingFileAndIndex)
{
    const auto dir = locus::test::scratchDir("io_rawlog_trunc");
    const auto full = locus::test::readFileBytes(writeFiveScans(dir + "/full.rawlog"));
    const std::string path = dir + "/cut.rawlog";
    locus::test::writeFile(path, full.substr(0, full.size() / 2));
    locus::RawlogReader r(path);
    mrpt::obs::CObservation::Ptr o;
    std::size_t got = 0;
    try
    {
        while (r.next(o)) got++;
        FAIL() << "a truncated rawlog must not end cleanly";
    }
    catch (const locus::Error& e)
    {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("cut.rawlog"), std::string::npos) << msg;
        EXPECT_NE(msg.find("observation #" + std::to_string(got)), std::string::npos) << msg;
    }
    EXPECT_GE(got, 1u);
    EXPECT_LT(got, 6u);
    EXPECT_THROW(r.next(o), locus::Error);  // the failure is sticky

    // Every cut point (a gzip stream cut anywhere) is reported, never taken for a clean end.
    for (std::size_t n = 1; n < full.size(); n += 1 + full.size() / 97)
    {
        locus::test::writeFile(path, full.substr(0, n));
        std::size_t count = 0;
        try
        {
            locus::RawlogReader rr(path);
            while (rr.next(o)) count++;
            ADD_FAILURE() << "cut at " << n << " of " << full.size() << " read cleanly";
        }
        catch (const locus::Error& e)
        {
            EXPECT_NE(std::string(e.what()).find("cut.rawlog"), std::string::npos);
        }
        EXPECT_LE(count, 6u);
    }
}

TEST(IoRawlog, PlainUncompressedRawlogAndTruncation)
{
    const auto dir = locus::test::scratchDir("io_rawlog_plain");
    const std::string path = dir + "/plain.rawlog";
    {
        mrpt::io::CFileOutputStream f(path);
        auto a = mrpt::serialization::archiveFrom(f);
        for (int k = 0; k < 3; k++) a << *makeScan(k);
    }
    locus::RawlogReader r(path);
    mrpt::obs::CObservation::Ptr o;
    for (int k = 0; k < 3; k++)
    {
        ASSERT_TRUE(r.next(o));
        expectSameScan(o, k);
    }
    EXPECT_FALSE(r.next(o));

    const auto bytes = locus::test::readFileBytes(path);
    locus::test::writeFile(dir + "/plaincut.rawlog", bytes.substr(0, bytes.size() - 10));
    locus::RawlogReader rc(dir + "/plaincut.rawlog");
    ASSERT_TRUE(rc.next(o));
    ASSERT_TRUE(rc.next(o));
    expectError([&] { rc.next(o); }, {"plaincut.rawlog", "observation #2"});
}

TEST(IoRawlog, SensoryFrameFormatIsFlattened)
{
    const auto dir = locus::test::scratchDir("io_rawlog_sf");
    const std::string path = dir + "/sf.rawlog";
    {
        mrpt::io::CFileGZOutputStream f(path);
        auto a = mrpt::serialization::archiveFrom(f);
        int k = 0;
        for (int frame = 0; frame < 2; frame++)
        {
            mrpt::obs::CActionCollection acts;
            mrpt::obs::CActionRobotMovement2D odo;
            odo.computeFromOdometry(mrpt::poses::CPose2D(0.5 * (frame + 1), 0, 0),
                                    mrpt::obs::CActionRobotMovement2D::TMotionModelOptions());
            acts.insert(odo);
            a << acts;
            mrpt::obs::CSensoryFrame sf;
            for (int j = 0; j < 2 - frame; j++) sf.insert(makeScan(k++));
            a << sf;
        }
    }
    locus::RawlogReader r(path);
    mrpt::obs::CObservation::Ptr o;
    const double odoX[3] = {0.5, 0.5, 1.0};
    for (int k = 0; k < 3; k++)
    {
        ASSERT_TRUE(r.next(o)) << k;
        expectSameScan(o, k);
        ASSERT_TRUE(r.lastActions());
        auto mv = r.lastActions()->getBestMovementEstimation();
        ASSERT_TRUE(mv);
        EXPECT_NEAR(mv->rawOdometryIncrementReading.x(), odoX[k], 1e-12);
    }
    EXPECT_FALSE(r.next(o));
    EXPECT_TRUE(r.isSensoryFrameFormat());
    EXPECT_EQ(r.entriesRead(), 4u);
}

TEST(IoRawlog, MissingGarbageAndForeignFiles)
{
    const auto dir = locus::test::scratchDir("io_rawlog_bad");
    expectError([&] { locus::RawlogReader r(dir + "/none.rawlog"); }, {"none.rawlog", "not found"});

    locus::test::writeFile(dir + "/text.rawlog", "# .PCD v0.7 - Point Cloud Data file format\n");
    locus::RawlogReader t(dir + "/text.rawlog");
    mrpt::obs::CObservation::Ptr o;
    expectError([&] { t.next(o); }, {"text.rawlog", "not a rawlog", "observation #0"});

    {
        mrpt::io::CFileGZOutputStream f(dir + "/pose.rawlog");
        auto a = mrpt::serialization::archiveFrom(f);
        a << mrpt::poses::CPose3D(1, 2, 3, 0, 0, 0);
    }
    locus::RawlogReader p(dir + "/pose.rawlog");
    expectError([&] { p.next(o); }, {"pose.rawlog", "CPose3D"});

    locus::test::writeFile(dir + "/empty.rawlog", "");
    locus::RawlogReader e(dir + "/empty.rawlog");
    EXPECT_FALSE(e.next(o));  // an empty file is an empty rawlog

    expectError([&] { locus::RawlogWriter w(dir + "/no/such/dir/x.rawlog"); }, {"x.rawlog"});
}

namespace
{
/// Writes the header CArchive writes before an object (new format), for hand-made entries.
void writeObjectHeader(mrpt::serialization::CArchive& a, const std::string& className,
                       std::uint8_t version)
{
    a << static_cast<std::uint8_t>(0x80 | className.size());
    a.WriteBuffer(className.data(), className.size());
    a << version;
}
constexpr std::uint8_t kEndFlag = 0x88;
}  // namespace

TEST(IoRawlog, ActionsMrptCrashesOnAreNamedErrors)
{
    // MRPT 2.5.8 segfaults deserializing these (a null pointer assigned to a deepcopy_poly_ptr,
    // modules/io/src/CheckedObjectRead.h); fuzz_rawlog found the first one in CI.
    const auto dir = locus::test::scratchDir("io_rawlog_actions");
    const auto write = [&](const std::string& name,
                           const std::function<void(mrpt::serialization::CArchive&)>& entries)
    {
        const std::string path = dir + "/" + name;
        mrpt::io::CFileOutputStream f(path);
        auto a = mrpt::serialization::archiveFrom(f);
        a << *makeScan(0);
        entries(a);
        return path;
    };
    const auto collectionOf = [](const std::function<void(mrpt::serialization::CArchive&)>& action)
    {
        return [action](mrpt::serialization::CArchive& a)
        {
            writeObjectHeader(a, "mrpt::obs::CActionCollection", 0);
            a << std::uint32_t(1);
            action(a);
            a << kEndFlag;
        };
    };
    const auto expectFails = [](const std::string& path, const std::string& what)
    {
        locus::RawlogReader r(path);
        mrpt::obs::CObservation::Ptr o;
        ASSERT_TRUE(r.next(o));  // the scan before the bad entry is delivered
        expectSameScan(o, 0);
        expectError([&] { r.next(o); }, {path + ": ", what, "observation #1", "rawlog entry #1"});
    };

    expectFails(write("null_action.rawlog", collectionOf([](auto& a) { a.WriteObject(nullptr); })),
                "CActionCollection entry #0 is a null object, not an action");
    const auto nullInCollection = collectionOf([](auto& a) { a.WriteObject(nullptr); });
    expectFails(write("nested_collection.rawlog", collectionOf(nullInCollection)),
                "CActionCollection entry #0 is an action collection, not an action");
    expectFails(
        write("observation_as_action.rawlog", collectionOf([](auto& a) { a << *makeScan(1); })),
        "entry #0 is of class mrpt::obs::CObservationPointCloud, not an action");
    // Scan-matching estimate (method 1) whose pose PDF is a CPose2D, or "nullptr"; inside a
    // collection and on its own (which is not a rawlog entry, but MRPT parses it first).
    const auto badMovement = [](bool nullPdf)
    {
        return [nullPdf](mrpt::serialization::CArchive& a)
        {
            writeObjectHeader(a, "mrpt::obs::CActionRobotMovement2D", 7);
            a << std::int32_t(1);
            if (nullPdf)
                a.WriteObject(nullptr);
            else
                a << mrpt::poses::CPose2D(1, 2, 0);
            for (int i = 0; i < 64; i++) a << std::uint8_t(0);
        };
    };
    expectFails(
        write("pose_as_pdf.rawlog", collectionOf(badMovement(false))),
        "CActionRobotMovement2D stores 'mrpt::poses::CPose2D' where its pose PDF should be");
    expectFails(write("null_pdf.rawlog", badMovement(true)),
                "CActionRobotMovement2D stores 'nullptr' where its pose PDF should be");

    // The same layout with a real PDF reads (MRPT's own serialization), and the peeked bytes
    // reach MRPT unchanged: the mean and the following scan come out exact.
    const std::string good = write(
        "scan_matching.rawlog",
        [](mrpt::serialization::CArchive& a)
        {
            mrpt::obs::CActionCollection acts;
            mrpt::obs::CActionRobotMovement2D m;
            m.estimationMethod = mrpt::obs::CActionRobotMovement2D::emScan2DMatching;
            m.poseChange =
                mrpt::poses::CPosePDFGaussian::Create(mrpt::poses::CPose2D(0.25, -0.5, 0.125));
            acts.insert(m);
            a << acts;
            mrpt::obs::CSensoryFrame sf;
            sf.insert(makeScan(1));
            a << sf;
        });
    locus::RawlogReader r(good);
    mrpt::obs::CObservation::Ptr o;
    ASSERT_TRUE(r.next(o));
    expectSameScan(o, 0);
    ASSERT_TRUE(r.next(o));
    expectSameScan(o, 1);
    ASSERT_TRUE(r.lastActions());
    const auto mv = r.lastActions()->getBestMovementEstimation();
    ASSERT_TRUE(mv);
    EXPECT_EQ(mv->estimationMethod, mrpt::obs::CActionRobotMovement2D::emScan2DMatching);
    const auto mean = mv->poseChange->getMeanVal();
    EXPECT_EQ(mean.x(), 0.25);
    EXPECT_EQ(mean.y(), -0.5);
    EXPECT_EQ(mean.phi(), 0.125);
    EXPECT_FALSE(r.next(o));
}
