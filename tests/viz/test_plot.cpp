// Plots drawn with CImage primitives: requested size, content, and data at the computed pixels.
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/viz/Plot.h>
#include <locus/viz/RunPlots.h>

#include <cmath>
#include <filesystem>

#include "locus_test_data.h"
#include "viz_test_util.h"

using locus::test::rgbAt;
using locus::test::sameRgb;
using locus::test::str;

namespace
{
const mrpt::img::TColor kWhite(255, 255, 255);

/// A fresh directory per test (tests may run in parallel processes under ctest -j).
std::string outDir()
{
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    static std::string dir, forTest;
    if (forTest != test)
    {
        dir = locus::test::scratchDir("viz_plot_" + test);
        forTest = test;
    }
    return dir;
}

locus::Trajectory squareTraj(double s)
{
    locus::Trajectory t;
    const Eigen::Vector2d c[5] = {{0, 0}, {s, 0}, {s, s}, {0, s}, {0, 0}};
    for (int k = 0; k < 5; k++)
    {
        locus::StampedPose p;
        p.t = k;
        p.T.translation() = Eigen::Vector3d(c[k].x(), c[k].y(), 0);
        t.push_back(p);
    }
    return t;
}
}  // namespace

// Plot area 400 x 400 px (margins 90/25/45/60 on a 515 x 505 image) showing [-1, 11] on both
// axes: 0.03 m per pixel, so world (x, y) -> (90 + (x + 1) / 0.03, 445 - (y + 1) / 0.03).
TEST(VizPlot, SquareTrajectoryTopDownAtComputedPixels)
{
    locus::PlotOptions o;
    o.width = 515;
    o.height = 505;
    o.xRange = std::make_pair(-1.0, 11.0);
    o.yRange = std::make_pair(-1.0, 11.0);
    const mrpt::img::TColor blue(0, 0, 255);
    locus::PlotAxes ax;
    const auto img = locus::plotTrajectoriesTopDown({{"square", squareTraj(10), blue}}, o, &ax);
    locus::saveImage(img, outDir() + "/square_topdown.png");
    ASSERT_EQ(img.getWidth(), 515u);
    ASSERT_EQ(img.getHeight(), 505u);
    EXPECT_DOUBLE_EQ(ax.xMin, -1.0);
    EXPECT_DOUBLE_EQ(ax.xMax, 11.0);
    EXPECT_DOUBLE_EQ(ax.yMin, -1.0);
    EXPECT_DOUBLE_EQ(ax.yMax, 11.0);
    struct P
    {
        double x, y;
    };
    for (const P p : {P{5, 0}, P{10, 5}, P{5, 10}, P{0, 5}, P{2.5, 0}, P{10, 7.5}})
    {
        const int u = static_cast<int>(std::floor(90 + (p.x + 1) / 0.03));
        const int v = static_cast<int>(std::floor(445 - (p.y + 1) / 0.03));
        EXPECT_TRUE(locus::test::colorNear(img, u, v, blue, 1))
            << "world (" << p.x << "," << p.y << ") pixel (" << u << "," << v << ") is "
            << str(rgbAt(img, u, v));
    }
    // Inside the square: grid or white, never the line colour.
    for (const P p : {P{5, 5}, P{2, 3}, P{8, 8}})
    {
        const int u = static_cast<int>(90 + (p.x + 1) / 0.03);
        const int v = static_cast<int>(445 - (p.y + 1) / 0.03);
        EXPECT_FALSE(locus::test::colorNear(img, u, v, blue, 3)) << p.x << "," << p.y;
    }
    // The start disc at (0, 0).
    EXPECT_TRUE(sameRgb(rgbAt(img, 90 + 33 + 2, 445 - 33 + 2), blue));
    // Outside the plot area (margins) there is no data colour except in the legend.
    EXPECT_TRUE(sameRgb(rgbAt(img, 40, 250), kWhite));
}

TEST(VizPlot, SeriesAtComputedPixelsWithAxesTicksAndLegend)
{
    locus::PlotOptions o;
    o.width = 800;
    o.height = 500;
    o.title = "step";
    o.xLabel = "time [s]";
    o.yLabel = "value";
    o.xRange = std::make_pair(0.0, 10.0);
    o.yRange = std::make_pair(0.0, 5.0);
    // A step: y = 1 for x < 4, y = 4 for x >= 4 (horizontal and vertical segments).
    locus::PlotSeries s{"step", {0, 4, 4, 10}, {1, 1, 4, 4}, mrpt::img::TColor(200, 0, 0),
                        2,      false};
    const auto img = locus::plotSeries({s}, o);
    locus::saveImage(img, outDir() + "/step.png");
    // Plot area [90, 775] x [45, 440]: x -> 90 + x * 68.5, y -> 440 - y * 79.
    auto px = [](double x, double y)
    { return std::make_pair(static_cast<int>(90 + x * 68.5), static_cast<int>(440 - y * 79)); };
    for (const auto& [x, y] : {std::make_pair(2.0, 1.0), std::make_pair(7.0, 4.0),
                               std::make_pair(4.0, 2.5), std::make_pair(9.5, 4.0)})
    {
        const auto [u, v] = px(x, y);
        EXPECT_TRUE(locus::test::colorNear(img, u, v, *s.color, 1)) << x << "," << y;
    }
    for (const auto& [x, y] : {std::make_pair(2.0, 3.0), std::make_pair(7.0, 1.0)})
    {
        const auto [u, v] = px(x, y);
        EXPECT_FALSE(locus::test::colorNear(img, u, v, *s.color, 3)) << x << "," << y;
    }
    // Axis frame and tick labels are drawn: dark pixels left of the plot area and below it.
    int darkLeft = 0, darkBelow = 0;
    for (int y = 45; y < 440; y++)
        for (int x = 0; x < 88; x++) darkLeft += rgbAt(img, x, y).R < 128;
    for (int y = 442; y < 500; y++)
        for (int x = 90; x < 775; x++) darkBelow += rgbAt(img, x, y).R < 128;
    EXPECT_GT(darkLeft, 100);
    EXPECT_GT(darkBelow, 200);
    const auto st = locus::test::pixelStats(img, kWhite);
    EXPECT_GT(st.fractionNotBackground, 0.01);
    EXPECT_LT(st.fractionNotBackground, 0.5);
}

TEST(VizPlot, AutomaticRangesHoldAllDataAndEqualAspectKeepsScale)
{
    locus::PlotSeries s{"line", {-3, 7}, {100, 250}, std::nullopt, 2, false};
    locus::PlotAxes ax;
    locus::PlotOptions o;
    locus::plotSeries({s}, o, &ax);
    EXPECT_LE(ax.xMin, -3);
    EXPECT_GE(ax.xMax, 7);
    EXPECT_LT(ax.yMin, 100);
    EXPECT_GT(ax.yMax, 250);
    o.yIncludesZero = true;
    locus::plotSeries({s}, o, &ax);
    EXPECT_DOUBLE_EQ(ax.yMin, 0.0);
    // Equal aspect: the same units per pixel on both axes.
    o = locus::PlotOptions();
    o.equalAspect = true;
    locus::plotSeries({s}, o, &ax);
    const double ux = (ax.xMax - ax.xMin) / (ax.right - ax.left);
    const double uy = (ax.yMax - ax.yMin) / (ax.bottom - ax.top);
    EXPECT_NEAR(ux, uy, 1e-12);
    // Constant data still gets a non-empty range.
    locus::PlotSeries flat{"flat", {0, 1, 2}, {5, 5, 5}, std::nullopt, 2, false};
    locus::plotSeries({flat}, locus::PlotOptions(), &ax);
    EXPECT_LT(ax.yMin, 5);
    EXPECT_GT(ax.yMax, 5);
}

TEST(VizPlot, BadInputIsAnError)
{
    locus::PlotSeries bad{"bad", {1, 2, 3}, {1, 2}, std::nullopt, 2, false};
    EXPECT_THROW(locus::plotSeries({bad}, locus::PlotOptions()), locus::Error);
    locus::PlotOptions o;
    o.width = 50;
    EXPECT_THROW(locus::plotSeries({}, o), locus::Error);
    o = locus::PlotOptions();
    o.xRange = std::make_pair(3.0, 3.0);
    EXPECT_THROW(locus::plotSeries({}, o), locus::Error);
    o = locus::PlotOptions();
    o.marginLeft = 990;
    EXPECT_THROW(locus::plotSeries({}, o), locus::Error);
    // NaN values break lines but are not errors; empty series plot empty axes.
    locus::PlotSeries gaps{"gaps", {0, 1, 2, 3}, {1, NAN, 2, 3}, std::nullopt, 2, false};
    EXPECT_NO_THROW(locus::plotSeries({gaps}, locus::PlotOptions()));
    EXPECT_NO_THROW(locus::plotSeries({}, locus::PlotOptions()));
}

// The run plots: evaluation (trajectories + APE over time) and per-scan stats.
TEST(VizPlot, RunPlotsAreWrittenWithTheirSizes)
{
    locus::Trajectory gt, est;
    for (int i = 0; i <= 100; i++)
    {
        locus::StampedPose p;
        p.t = 1000 + 0.1 * i;
        const double a = 2 * M_PI * i / 100;
        p.T.translation() = Eigen::Vector3d(10 * std::cos(a), 10 * std::sin(a), 0);
        gt.push_back(p);
        p.T.translation() += Eigen::Vector3d(0.02 * i / 10.0, 0, 0);  // drift
        est.push_back(p);
    }
    const auto r = locus::evaluate(gt, est, {});
    const auto files = locus::writeEvalPlots(outDir() + "/eval", r);
    ASSERT_EQ(files.size(), 2u);
    for (const auto& f : files)
    {
        mrpt::img::CImage img;
        ASSERT_TRUE(img.loadFromFile(f.path)) << f.path;
        EXPECT_GT(locus::test::pixelStats(img, kWhite).fractionNotBackground, 0.02) << f.path;
        EXPECT_FALSE(f.caption.empty());
    }
    EXPECT_EQ(std::filesystem::path(files[0].path).filename(), "trajectory_topdown.png");
    EXPECT_EQ(std::filesystem::path(files[1].path).filename(), "ape_over_time.png");

    std::vector<locus::ScanStats> rows;
    for (int i = 0; i < 50; i++)
    {
        locus::ScanStats s;
        s.index = i;
        s.stamp = 1000 + 0.1 * i;
        s.pointsFiltered = 3000 + 100 * (i % 7);
        s.leafSize = 0.25 + 0.01 * (i % 5);
        s.msScanToScan = 5 + i % 3;
        s.msScanToMap = 8 + i % 4;
        s.msTotal = s.msScanToScan + s.msScanToMap + 3;
        s.skipped = i == 20;
        rows.push_back(s);
    }
    const auto sf = locus::writeStatsPlots(outDir() + "/stats", rows, 3000);
    ASSERT_EQ(sf.size(), 3u);
    for (const auto& f : sf)
    {
        mrpt::img::CImage img;
        ASSERT_TRUE(img.loadFromFile(f.path)) << f.path;
        EXPECT_EQ(img.getWidth(), 1000u);
        EXPECT_EQ(img.getHeight(), 560u);
        EXPECT_GT(locus::test::pixelStats(img, kWhite).fractionNotBackground, 0.02) << f.path;
    }
    EXPECT_THROW(locus::writeStatsPlots(outDir() + "/none", {}), locus::Error);
    EXPECT_THROW(locus::writeEvalPlots("/proc/no_such_dir/x", r), locus::Error);
}
