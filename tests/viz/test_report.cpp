// Stats CSV reader (the locus-odometry --out-stats format) and the run report.
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/viz/RunReport.h>
#include <locus/viz/StatsCsv.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "locus_test_data.h"

namespace
{
// The header of stats files written before the lidars, deskewed, degenerate_directions and cpu_ms
// columns were appended: such files still read.
const char* kHeader =
    "index,stamp,points_in,points_filtered,leaf_size,ms_total,ms_preprocess,ms_scan_to_scan,"
    "ms_scan_to_map,ms_map_update,s2s_iterations,s2m_iterations,s2s_cost,s2m_cost,"
    "s2m_inlier_ratio,condition_number,prior,keyframe,recovered,hypotheses,s2s_rejected,"
    "s2m_rejected,skipped,skip_reason,map_points\n";

std::string write(const std::string& path, const std::string& text)
{
    std::ofstream(path) << text;
    return path;
}

std::string readAll(const std::string& path)
{
    std::ifstream f(path);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

void expectError(const std::function<void()>& f, const std::vector<std::string>& parts)
{
    try
    {
        f();
        ADD_FAILURE() << "no error";
    }
    catch (const locus::Error& e)
    {
        const std::string m = e.what();
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
        for (const auto& p : parts) EXPECT_NE(m.find(p), std::string::npos) << m << " / " << p;
    }
}
}  // namespace

TEST(VizStatsCsv, ReadsTheOdometryStatsFormat)
{
    const std::string dir = locus::test::scratchDir("viz_csv");
    const std::string p = write(
        dir + "/s.csv",
        std::string(kHeader) +
            "0,1630577758.569490,18363,4386,0.3581,11.567,10.142,0.000,0.000,0.923,0,0,0,0,0."
            "0000,0,none,1,0,0,0,0,0,,4386\n"
            "1,1630577759.068947,18382,3226,0.4770,18.854,7.853,6.784,3.947,0.001,3,4,0.61634,0."
            "467101,0.9526,4.879,constant_velocity,0,1,3,0,1,0,,4359\n"
            "2,1630577759.568000,10,0,0.4770,0.100,0.050,0.000,0.000,0.000,0,0,0,0,0,0,none,0,0,"
            "0,0,0,1,too few points,4359\n");
    const auto rows = locus::readStatsCsv(p);
    ASSERT_EQ(rows.size(), 3u);
    EXPECT_EQ(rows[0].index, 0u);
    EXPECT_DOUBLE_EQ(rows[0].stamp, 1630577758.569490);
    EXPECT_EQ(rows[0].pointsIn, 18363u);
    EXPECT_EQ(rows[0].pointsFiltered, 4386u);
    EXPECT_DOUBLE_EQ(rows[0].leafSize, 0.3581);
    EXPECT_TRUE(rows[0].keyframe);
    EXPECT_EQ(rows[0].mapPoints, 4386u);
    EXPECT_DOUBLE_EQ(rows[1].msTotal, 18.854);
    EXPECT_DOUBLE_EQ(rows[1].msScanToScan, 6.784);
    EXPECT_DOUBLE_EQ(rows[1].msScanToMap, 3.947);
    EXPECT_EQ(rows[1].s2mIterations, 4);
    EXPECT_DOUBLE_EQ(rows[1].s2mInlierRatio, 0.9526);
    EXPECT_EQ(rows[1].prior, "constant_velocity");
    EXPECT_TRUE(rows[1].recovered);
    EXPECT_EQ(rows[1].hypotheses, 3);
    EXPECT_TRUE(rows[1].s2mRejected);
    EXPECT_FALSE(rows[1].skipped);
    EXPECT_TRUE(rows[2].skipped);
    EXPECT_EQ(rows[2].skipReason, "too few points");

    // Columns are found by name: a reordered file with only the required ones reads too.
    const auto r2 = locus::readStatsCsv(write(
        dir + "/min.csv",
        "ms_scan_to_map,ms_scan_to_scan,ms_total,leaf_size,points_filtered,points_in,stamp,index,"
        "extra\n1,2,3,0.5,100,200,10.5,7,zzz\n"));
    ASSERT_EQ(r2.size(), 1u);
    EXPECT_EQ(r2[0].index, 7u);
    EXPECT_DOUBLE_EQ(r2[0].msScanToMap, 1);
    EXPECT_DOUBLE_EQ(r2[0].msTotal, 3);
}

TEST(VizStatsCsv, HeaderAndNumberFormatsAreTheOnesScriptsParse)
{
    EXPECT_EQ(locus::statsCsvHeader(),
              "index,stamp,points_in,points_filtered,leaf_size,ms_total,ms_preprocess,ms_scan_to_"
              "scan,ms_scan_to_map,ms_map_update,s2s_iterations,s2m_iterations,s2s_cost,s2m_cost,"
              "s2m_inlier_ratio,condition_number,prior,keyframe,recovered,hypotheses,s2s_rejected,"
              "s2m_rejected,skipped,skip_reason,map_points,lidars,deskewed,degenerate_directions,"
              "cpu_ms,prior_rejected,innovation_d2,innovation_dof,sd_translation,sd_rotation,"
              "minor_faults,odometry_scale,ms_map_wait,recovery_vetoed");
    locus::ScanStats s;
    s.index = 12;
    s.stamp = 1630577759.0689471;
    s.pointsIn = 18382;
    s.pointsFiltered = 3226;
    s.leafSize = 0.47704;
    s.msTotal = 18.8544;
    s.msPreprocess = 7.8531;
    s.msScanToScan = 6.7846;
    s.msScanToMap = 3.9471;
    s.msMapUpdate = 0.0012;
    s.s2sIterations = 3;
    s.s2mIterations = 4;
    s.s2sCost = 0.616341234;
    s.s2mCost = 0.0000467101234;
    s.s2mInlierRatio = 0.95261;
    s.conditionNumber = 4.87912;
    s.prior = "constant_velocity";
    s.recovered = true;
    s.hypotheses = 3;
    s.s2mRejected = true;
    s.skipReason = "a, b\n\"c\"";
    s.mapPoints = 4359;
    s.lidars = 2;
    s.deskewed = true;
    s.degenerateDirections = 1;
    s.cpuMs = 17.00049;
    s.priorRejected = true;
    s.innovationD2 = 31.25678;
    s.innovationDof = 5;
    s.sdTranslation = 0.0123456;
    s.sdRotation = 0.00098765;
    s.minorFaults = 37;
    s.odometryScale = 0.987654321;
    s.msMapWait = 2.71828;
    s.recoveryVetoed = true;
    EXPECT_EQ(locus::statsCsvRow(s),
              "12,1630577759.068947,18382,3226,0.4770,18.854,7.853,6.785,3.947,0.001,3,4,0.616341,"
              "4.67101e-05,0.9526,4.879,constant_velocity,0,1,3,0,1,0,a  b  c ,4359,2,1,1,17.000,1,"
              "31.26,5,0.01235,0.0009877,37,0.98765,2.718,1\n");
}

TEST(VizStatsCsv, WrittenRowsReadBackEqual)
{
    // Values exact in the written precision, every column different from its default.
    std::vector<locus::ScanStats> rows(3);
    for (std::size_t i = 0; i < rows.size(); i++)
    {
        locus::ScanStats& s = rows[i];
        const double k = double(i + 1);
        s.index = 10 + i;
        s.stamp = 1000.5 + 0.125 * k;
        s.pointsIn = 20000 + i;
        s.pointsFiltered = 3000 + i;
        s.leafSize = 0.25 * k;
        s.msTotal = 10.5 + k;
        s.msPreprocess = 2.25 + k;
        s.msScanToScan = 3.125 + k;
        s.msScanToMap = 4.5 + k;
        s.msMapUpdate = 0.75 * k;
        s.cpuMs = 9.875 + k;
        s.s2sIterations = 2 + int(i);
        s.s2mIterations = 5 + int(i);
        s.s2sCost = 0.5 * k;
        s.s2mCost = 0.0625 * k;
        s.s2mInlierRatio = 0.875;
        s.conditionNumber = 12.5 * k;
        s.degenerateDirections = int(i);
        s.prior = i == 0 ? "imu" : "odometry";
        s.lidars = 1 + i;
        s.deskewed = i != 1;
        s.keyframe = i == 1;
        s.recovered = i == 2;
        s.hypotheses = int(2 * i);
        s.s2sRejected = i == 0;
        s.s2mRejected = i == 2;
        s.skipped = i == 1;
        s.skipReason = i == 1 ? "too few points (3)" : "";
        s.mapPoints = 50000 + 7 * i;
        s.priorRejected = i == 1;
        s.innovationD2 = 2.5 * k;
        s.innovationDof = int(i) + 3;
        s.sdTranslation = 0.03125 * k;
        s.sdRotation = 0.001 * double(1 << i);  // exact in "%.4g" and binary
        s.minorFaults = 3 * i + 1;
        s.odometryScale = 1.0 + 0.125 * k;
        s.msMapWait = 0.5 * k;
    }
    const std::string path = locus::test::scratchDir("viz_csv_roundtrip") + "/s.csv";
    {
        locus::StatsCsvWriter w(path);
        for (const auto& s : rows) w.write(s);
    }
    const auto back = locus::readStatsCsv(path);
    ASSERT_EQ(back.size(), rows.size());
    for (std::size_t i = 0; i < rows.size(); i++)
    {
        const locus::ScanStats &a = rows[i], &b = back[i];
        EXPECT_EQ(a.index, b.index);
        EXPECT_EQ(a.stamp, b.stamp);
        EXPECT_EQ(a.pointsIn, b.pointsIn);
        EXPECT_EQ(a.pointsFiltered, b.pointsFiltered);
        EXPECT_EQ(a.leafSize, b.leafSize);
        EXPECT_EQ(a.msTotal, b.msTotal);
        EXPECT_EQ(a.msPreprocess, b.msPreprocess);
        EXPECT_EQ(a.msScanToScan, b.msScanToScan);
        EXPECT_EQ(a.msScanToMap, b.msScanToMap);
        EXPECT_EQ(a.msMapUpdate, b.msMapUpdate);
        EXPECT_EQ(a.cpuMs, b.cpuMs);
        EXPECT_EQ(a.minorFaults, b.minorFaults);
        EXPECT_EQ(a.odometryScale, b.odometryScale);
        EXPECT_EQ(a.msMapWait, b.msMapWait);
        EXPECT_EQ(a.s2sIterations, b.s2sIterations);
        EXPECT_EQ(a.s2mIterations, b.s2mIterations);
        EXPECT_EQ(a.s2sCost, b.s2sCost);
        EXPECT_EQ(a.s2mCost, b.s2mCost);
        EXPECT_EQ(a.s2mInlierRatio, b.s2mInlierRatio);
        EXPECT_EQ(a.conditionNumber, b.conditionNumber);
        EXPECT_EQ(a.degenerateDirections, b.degenerateDirections);
        EXPECT_EQ(a.prior, b.prior);
        EXPECT_EQ(a.lidars, b.lidars);
        EXPECT_EQ(a.deskewed, b.deskewed);
        EXPECT_EQ(a.keyframe, b.keyframe);
        EXPECT_EQ(a.recovered, b.recovered);
        EXPECT_EQ(a.hypotheses, b.hypotheses);
        EXPECT_EQ(a.s2sRejected, b.s2sRejected);
        EXPECT_EQ(a.s2mRejected, b.s2mRejected);
        EXPECT_EQ(a.priorRejected, b.priorRejected);
        EXPECT_EQ(a.innovationD2, b.innovationD2);
        EXPECT_EQ(a.innovationDof, b.innovationDof);
        EXPECT_EQ(a.sdTranslation, b.sdTranslation);
        EXPECT_EQ(a.sdRotation, b.sdRotation);
        EXPECT_EQ(a.skipped, b.skipped);
        EXPECT_EQ(a.skipReason, b.skipReason);
        EXPECT_EQ(a.mapPoints, b.mapPoints);
    }
}

TEST(VizStatsCsv, BadFilesAreOneLineErrorsNamingFileLineAndColumn)
{
    const std::string dir = locus::test::scratchDir("viz_csv_bad");
    expectError([&] { locus::readStatsCsv(dir + "/missing.csv"); }, {"missing.csv"});
    expectError([&] { locus::readStatsCsv(write(dir + "/empty.csv", "")); },
                {"empty.csv", "empty"});
    expectError([&] { locus::readStatsCsv(write(dir + "/nocol.csv", "index,stamp\n1,2\n")); },
                {"nocol.csv", "points_in"});
    std::string bad =
        std::string(kHeader) + "0,1.5,10,5,0.3,abc,1,1,1,1,0,0,0,0,0,0,none,0,0,0,0,0,0,,5\n";
    expectError([&] { locus::readStatsCsv(write(dir + "/num.csv", bad)); },
                {"num.csv:2", "ms_total", "abc"});
    expectError([&]
                { locus::readStatsCsv(write(dir + "/short.csv", std::string(kHeader) + "0,1\n")); },
                {"short.csv:2", "2 fields"});
    bad = std::string(kHeader) + "0,1.5,-10,5,0.3,1,1,1,1,1,0,0,0,0,0,0,none,0,0,0,0,0,0,,5\n";
    expectError([&] { locus::readStatsCsv(write(dir + "/neg.csv", bad)); },
                {"neg.csv:2", "points_in"});
    bad = std::string(kHeader) + "0,1.5,10,5,0.3,1,1,1,1,1,0,0,0,0,0,0,none,2,0,0,0,0,0,,5\n";
    expectError([&] { locus::readStatsCsv(write(dir + "/flag.csv", bad)); },
                {"flag.csv:2", "keyframe", "0 or 1"});
}

namespace
{
locus::Trajectory circle(double t0, double drift)
{
    locus::Trajectory t;
    for (int i = 0; i <= 60; i++)
    {
        locus::StampedPose p;
        p.t = t0 + 0.5 * i;
        const double a = 2 * M_PI * i / 60;
        p.T.translation() = Eigen::Vector3d(8 * std::cos(a) + drift * i, 8 * std::sin(a), 0.1 * i);
        t.push_back(p);
    }
    return t;
}
}  // namespace

TEST(VizRunReport, WritesMarkdownAndSelfContainedHtmlWithAllPlots)
{
    const std::string dir = locus::test::scratchDir("viz_report");
    locus::RunReportInputs in;
    in.title = "test run";
    in.paramsText = "threads: 1\npreprocess:\n  voxel: {desired_points: 3000}\n";
    in.paramsSource = "params/default.yaml";
    in.summary = {{"input", "synthetic"}, {"CPU", "42 %"}};
    in.estimate = circle(100, 0.01);
    in.groundTruth = circle(100, 0);
    for (int i = 0; i < 61; i++)
    {
        locus::ScanStats s;
        s.index = i;
        s.stamp = 100 + 0.5 * i;
        s.pointsFiltered = 2900 + 10 * (i % 20);
        s.leafSize = 0.3;
        s.msTotal = 12;
        s.msScanToScan = 4;
        s.msScanToMap = 6;
        in.stats.push_back(s);
    }
    in.desiredPoints = 3000;
    locus::PointCloud map;
    for (int i = -40; i <= 40; i++)
        for (int j = -40; j <= 40; j++) map.push_back(0.25f * i, 0.25f * j, 0.01f * (i + j));
    in.map = &map;
    in.snapshot.width = 640;
    in.snapshot.height = 480;

    const auto files = locus::writeRunReport(dir, in);
    EXPECT_TRUE(files.warnings.empty());
    const std::vector<std::string> want = {"map_snapshot.png",        "trajectory_topdown.png",
                                           "ape_over_time.png",       "timings.png",
                                           "points_after_filter.png", "leaf_size.png"};
    ASSERT_EQ(files.images.size(), want.size());
    for (const auto& w : want) EXPECT_TRUE(std::filesystem::exists(dir + "/" + w)) << w;
    const std::string md = readAll(files.markdown);
    for (const auto& w : want) EXPECT_NE(md.find("](" + w + ")"), std::string::npos) << w;
    for (const char* s : {"# test run", "| CPU | 42 % |", "APE translation RMSE", "desired_points",
                          "params/default.yaml", "ms per scan"})
        EXPECT_NE(md.find(s), std::string::npos) << s;
    const std::string html = readAll(files.html);
    std::size_t embedded = 0;
    for (std::size_t p = 0; (p = html.find("src=\"data:image/png;base64,", p)) != std::string::npos;
         p++)
        embedded++;
    EXPECT_EQ(embedded, want.size());
    EXPECT_EQ(html.find(".png\""), std::string::npos) << "html must not link external images";
    EXPECT_NE(html.find("desired_points"), std::string::npos);
}

TEST(VizRunReport, UnmatchedGroundTruthIsAWarningNotAFailure)
{
    const std::string dir = locus::test::scratchDir("viz_report_warn");
    locus::RunReportInputs in;
    in.estimate = circle(100, 0);
    in.groundTruth = circle(5000, 0);  // other clock: nothing matches
    const auto files = locus::writeRunReport(dir, in);
    ASSERT_EQ(files.warnings.size(), 1u);
    EXPECT_NE(files.warnings[0].find("ground truth"), std::string::npos);
    EXPECT_TRUE(std::filesystem::exists(dir + "/trajectory_topdown.png"));
    EXPECT_FALSE(std::filesystem::exists(dir + "/ape_over_time.png"));
    EXPECT_NE(readAll(files.markdown).find("Warning"), std::string::npos);
    expectError([&] { locus::writeRunReport("/proc/none/x", in); }, {"/proc/none/x"});
}
