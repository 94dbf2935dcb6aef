// Real data through a real bag: the shared VLP-16 scans (nebula_static_vlp16_hesai, PCD with ring
// and absolute per-point time_stamp) -> rawlog_tools/nebula/pcd_to_bag.py -> bag2rawlog -> every
// point, intensity, ring and point time compared with the PCD records.
#include <gtest/gtest.h>
#include <locus/common/Trajectory.h>
#include <locus/io/RawlogReader.h>
#include <locus/io/ScanReaders.h>
#include <mrpt/obs/CObservationVelodyneScan.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <vector>

#include "bag_scenario.h"

namespace tb = locus::test::bag;

namespace
{
/// The records of a binary PCD with the shared files' layout, read independently of locus::io:
/// ring (uint16) and time_stamp (float64) of each point whose x, y, z are finite.
struct PcdExtras
{
    std::vector<float> x;
    std::vector<uint16_t> ring;
    std::vector<double> time;
};
PcdExtras readExtras(const std::string& path)
{
    const std::string blob = tb::readText(path);
    const auto dataPos = blob.find("DATA binary\n");
    const auto fieldsPos = blob.find("FIELDS ");
    const auto sizePos = blob.find("SIZE ");
    PcdExtras e;
    if (dataPos == std::string::npos || fieldsPos == std::string::npos ||
        sizePos == std::string::npos)
        return e;
    std::istringstream fields(
        blob.substr(fieldsPos + 7, blob.find('\n', fieldsPos) - fieldsPos - 7));
    std::istringstream sizes(blob.substr(sizePos + 5, blob.find('\n', sizePos) - sizePos - 5));
    std::string name;
    int size = 0, offset = 0, offX = -1, offRing = -1, offTime = -1;
    while (fields >> name && sizes >> size)
    {
        if (name == "x") offX = offset;
        if (name == "ring") offRing = offset;
        if (name == "time_stamp") offTime = offset;
        offset += size;
    }
    const std::size_t step = std::size_t(offset);
    const char* p = blob.data() + dataPos + 12;
    const std::size_t n = (blob.size() - dataPos - 12) / step;
    for (std::size_t i = 0; i < n; i++, p += step)
    {
        float xyz[3];
        std::memcpy(xyz, p + offX, sizeof(xyz));
        if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) continue;
        uint16_t r;
        double t;
        std::memcpy(&r, p + offRing, 2);
        std::memcpy(&t, p + offTime, 8);
        e.x.push_back(xyz[0]);
        e.ring.push_back(r);
        e.time.push_back(t);
    }
    return e;
}
}  // namespace

TEST(BagRealData, Vlp16ScansKeepEveryPointIntensityRingAndTime)
{
    LOCUS_REQUIRE_DATA("nebula_static_vlp16_hesai/velodyne_vlp16");
    if (!tb::pythonRosbagAvailable())
    {
        if (locus::test::inCI()) FAIL() << "/usr/bin/python3 cannot import rosbag in CI";
        GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag (python3-rosbag)";
    }
    const std::string data = locus::test::dataPath("nebula_static_vlp16_hesai/velodyne_vlp16");
    std::vector<std::string> pcds;
    for (const auto& f : std::filesystem::directory_iterator(data))
        if (f.path().extension() == ".pcd") pcds.push_back(f.path().string());
    std::sort(pcds.begin(), pcds.end());
    ASSERT_EQ(pcds.size(), 5u);

    const std::string dir = locus::test::scratchDir("bag_real_vlp16");
    std::string args;
    for (const auto& p : pcds) args += " " + p;
    auto r = tb::runCommand(std::string(tb::kPython) + " " +
                                locus::test::sourcePath("rawlog_tools/nebula/pcd_to_bag.py") +
                                " --out " + dir + "/vlp16.bag --tf-static base_link velodyne " +
                                "0.29 0 0.343 0 0 -0.037" + args,
                            dir);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    tb::writeText(dir + "/cfg.yaml", "sensors:\n  lidar: {topic: /velodyne_points}\n");
    r = tb::runTool(
        "bag2rawlog",
        "--config " + dir + "/cfg.yaml --out " + dir + "/vlp16.rawlog " + dir + "/vlp16.bag", dir);
    ASSERT_EQ(r.exitCode, 0) << r.out << r.err;

    locus::RawlogReader rd(dir + "/vlp16.rawlog");
    mrpt::obs::CObservation::Ptr o;
    std::size_t k = 0;
    const double xyz[3] = {0.29, 0, 0.343}, rpy[3] = {0, 0, -0.037};
    while (rd.next(o))
    {
        ASSERT_LT(k, pcds.size());
        SCOPED_TRACE(pcds[k]);
        const auto v = std::dynamic_pointer_cast<mrpt::obs::CObservationVelodyneScan>(o);
        ASSERT_TRUE(v);
        // Header stamp = the file name (ns), to the 100 ns tick.
        const int64_t ns = std::stoll(std::filesystem::path(pcds[k]).stem().string());
        EXPECT_EQ(v->timestamp.time_since_epoch().count(), tb::kEpochTicks + ns / 100);
        EXPECT_LT((locus::toIsometry(v->sensorPose).matrix() - tb::xyzRpy(xyz, rpy).matrix())
                      .cwiseAbs()
                      .maxCoeff(),
                  1e-9);

        const locus::PointCloud ref = locus::readPcd(pcds[k]);
        const PcdExtras ex = readExtras(pcds[k]);
        const auto& pc = v->point_cloud;
        ASSERT_GT(ref.size(), 14000u);
        ASSERT_EQ(pc.size(), ref.size());
        ASSERT_EQ(ex.x.size(), ref.size());
        ASSERT_EQ(pc.laser_id.size(), ref.size());
        ASSERT_EQ(pc.timestamp.size(), ref.size());
        double tMin = 1e300, tMax = -1e300;
        for (std::size_t j = 0; j < ref.size(); j++)
        {
            ASSERT_EQ(pc.x[j], ref.x[j]) << j;
            ASSERT_EQ(pc.y[j], ref.y[j]) << j;
            ASSERT_EQ(pc.z[j], ref.z[j]) << j;
            ASSERT_EQ(float(pc.intensity[j]), ref.intensity[j]) << j;  // VLP-16: integral 0..255
            ASSERT_EQ(pc.laser_id[j], int(ex.ring[j])) << j;
            // Absolute UNIX seconds in a double resolve 2.4e-7 s at this epoch: compare ticks
            // (100 ns) with a 3-tick tolerance.
            const int64_t expectedTicks = tb::kEpochTicks + std::llround(ex.time[j] * 1e7);
            ASSERT_LE(std::llabs(pc.timestamp[j].time_since_epoch().count() - expectedTicks), 3)
                << j;
            tMin = std::min(tMin, ex.time[j]);
            tMax = std::max(tMax, ex.time[j]);
        }
        // One 10 Hz sweep: the point times span about 0.1 s.
        EXPECT_GT(tMax - tMin, 0.05);
        EXPECT_LT(tMax - tMin, 0.15);
        k++;
    }
    EXPECT_EQ(k, pcds.size());
}
