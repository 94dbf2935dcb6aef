// Off-screen map snapshots: the camera model matches what MRPT renders, images have the requested
// size and content, and a known trajectory lands on the computed pixels.
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/viz/Colormap.h>
#include <locus/viz/Snapshot.h>

#include <cmath>
#include <filesystem>

#include "locus_test_data.h"
#include "viz_test_util.h"

using locus::test::rgbAt;
using locus::test::sameRgb;
using locus::test::str;

namespace
{
const mrpt::img::TColor kBg(20, 22, 28);

/// A flat 40 m x 40 m grid of points (0.5 m spacing) at z = 0, plus a 2 m high ridge along y = -15.
locus::PointCloud gridMap()
{
    locus::PointCloud c;
    for (int i = -40; i <= 40; i++)
        for (int j = -40; j <= 40; j++) c.push_back(0.5f * i, 0.5f * j, j == -30 ? 2.0f : 0.0f);
    return c;
}

/// A closed square of side `s` from the origin (counter-clockwise), poses every 0.5 m.
locus::Trajectory square(double s)
{
    locus::Trajectory t;
    const Eigen::Vector2d corners[5] = {{0, 0}, {s, 0}, {s, s}, {0, s}, {0, 0}};
    double time = 0;
    for (int k = 0; k < 4; k++)
    {
        const int steps = static_cast<int>(s / 0.5);
        for (int i = 0; i < steps; i++)
        {
            const Eigen::Vector2d p =
                corners[k] + (corners[k + 1] - corners[k]) * (double(i) / steps);
            locus::StampedPose sp;
            sp.t = time;
            time += 0.1;
            sp.T.translation() = Eigen::Vector3d(p.x(), p.y(), 0.0);
            t.push_back(sp);
        }
    }
    locus::StampedPose last;
    last.t = time;
    t.push_back(last);
    return t;
}

locus::SnapshotOptions bare(locus::SnapshotView v, int w, int h)
{
    locus::SnapshotOptions o;
    o.view = v;
    o.width = w;
    o.height = h;
    o.legend = o.colorBar = o.scaleBar = false;
    return o;
}

/// A fresh directory per test (tests may run in parallel processes under ctest -j).
std::string outDir()
{
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    static std::string dir, forTest;
    if (forTest != test)
    {
        dir = locus::test::scratchDir("viz_snapshot_" + test);
        forTest = test;
    }
    return dir;
}
}  // namespace

// The overlay projection (ViewCamera::project) must agree with where MRPT's OpenGL pipeline puts
// a point, for every view type: a single fat point is rendered and its pixel centroid measured.
TEST(VizSnapshot, CameraProjectionMatchesRenderedPointInEveryView)
{
    locus::PointCloud one;
    one.push_back(3.0f, -2.0f, 0.5f);
    // A second, far point frames the automatic camera so the first is off-centre.
    one.push_back(-6.0f, 7.0f, -1.0f);
    one.intensity = {10.0f, 10.0f};
    locus::SnapshotRenderer r;
    for (const auto v : {locus::SnapshotView::TopDown, locus::SnapshotView::Side,
                         locus::SnapshotView::Perspective})
    {
        locus::SnapshotOptions o = bare(v, 640, 480);
        o.pointSize = 9;
        // Both points get the top colour of the map (yellow), distinct from the grey grid.
        o.coloring = locus::PointColoring::Intensity;
        o.colorMin = 0;
        o.colorMax = 10;
        locus::SnapshotInfo info;
        const auto img = r.render(one, {}, o, &info);
        locus::saveImage(img, outDir() + "/projection_" + locus::toString(v) + ".png");
        const mrpt::img::TColor c = rgbAt(img, 0, 0);
        ASSERT_TRUE(sameRgb(c, kBg)) << str(c);
        for (std::size_t i = 0; i < 2; i++)
        {
            Eigen::Vector2d px;
            ASSERT_TRUE(info.camera.project(one.pointd(i), px));
            ASSERT_GT(px.x(), 10);
            ASSERT_LT(px.x(), 630);
            // Measure the centroid of the pixels of the point's colour in a 31x31 window around
            // the prediction: the point must be there, centred within one pixel.
            const mrpt::img::TColor pc = locus::colormapMap(1.0);
            double sx = 0, sy = 0;
            int n = 0;
            for (int y = int(px.y()) - 15; y <= int(px.y()) + 15; y++)
                for (int x = int(px.x()) - 15; x <= int(px.x()) + 15; x++)
                    if (x >= 0 && y >= 0 && x < 640 && y < 480 && sameRgb(rgbAt(img, x, y), pc, 2))
                    {
                        sx += x + 0.5;
                        sy += y + 0.5;
                        n++;
                    }
            ASSERT_GE(n, 60) << locus::toString(v) << " point " << i << " not rendered near "
                             << px.transpose() << " camera target "
                             << info.camera.target.transpose() << " dist " << info.camera.distance
                             << " near " << info.camera.zNear << " far " << info.camera.zFar;
            EXPECT_LE(n, 100) << "a 9 px point covers about 81 pixels";
            EXPECT_NEAR(sx / n, px.x(), 1.0) << locus::toString(v) << " point " << i;
            EXPECT_NEAR(sy / n, px.y(), 1.0) << locus::toString(v) << " point " << i;
        }
    }
}

// A 10 m square trajectory drawn over a fixed top-down camera (0.05 m per pixel centred on the
// square) appears on exactly the pixels computed by hand.
TEST(VizSnapshot, SquareTrajectoryAppearsAtComputedPixelsTopDown)
{
    locus::SnapshotOptions o;
    o.width = 640;
    o.height = 480;
    o.target = Eigen::Vector3d(5, 5, 0);
    o.metresPerPixel = 0.05;
    o.trajectoryWidth = 3;
    const mrpt::img::TColor magenta(255, 0, 255);
    locus::SnapshotInfo info;
    const auto img =
        locus::renderMapSnapshot(gridMap(), {{"square", square(10), magenta}}, o, &info);
    locus::saveImage(img, outDir() + "/square_top.png");
    ASSERT_EQ(img.getWidth(), 640u);
    ASSERT_EQ(img.getHeight(), 480u);
    EXPECT_DOUBLE_EQ(info.camera.metresPerPixel(), 0.05);
    // u = 320 + (x - 5) / 0.05, v = 240 - (y - 5) / 0.05
    struct P
    {
        int u, v;
    };
    for (const P p :
         {P{320, 340} /* (5, 0) */, P{420, 240} /* (10, 5) */, P{320, 140} /* (5, 10) */,
          P{220, 240} /* (0, 5) */, P{270, 340} /* (2.5, 0) */, P{420, 190}})
        EXPECT_TRUE(sameRgb(rgbAt(img, p.u, p.v), magenta))
            << "(" << p.u << "," << p.v << ") is " << str(rgbAt(img, p.u, p.v));
    // Inside and outside the square there is map, not trajectory.
    for (const P p : {P{320, 240}, P{320, 300}, P{260, 200}, P{470, 240}, P{320, 390}})
        EXPECT_FALSE(locus::test::colorNear(img, p.u, p.v, magenta, 3))
            << "(" << p.u << "," << p.v << ")";
    // The start disc at (0, 0) -> (220, 340).
    EXPECT_TRUE(sameRgb(rgbAt(img, 220 + 3, 340 + 3), magenta));
    // The scale bar: 0.12 * 640 px * 0.05 m = 3.84 m -> a 5 m bar of 100 px.
    EXPECT_DOUBLE_EQ(info.scaleBarMetres, 5.0);
}

TEST(VizSnapshot, ImagesHaveRequestedSizeAndAreNotBlank)
{
    const locus::PointCloud map = gridMap();
    locus::SnapshotRenderer r;
    struct Case
    {
        locus::SnapshotView view;
        int w, h;
    };
    // Odd widths check that rows are read back without padding skew.
    for (const Case c :
         {Case{locus::SnapshotView::TopDown, 800, 600},
          Case{locus::SnapshotView::Perspective, 333, 222},
          Case{locus::SnapshotView::Side, 517, 301}, Case{locus::SnapshotView::TopDown, 300, 500}})
    {
        locus::SnapshotOptions o;
        o.view = c.view;
        o.width = c.w;
        o.height = c.h;
        o.title = "test";
        const auto img = r.render(map, {{"square", square(10), std::nullopt}}, o);
        locus::saveImage(
            img, outDir() + "/size_" + std::to_string(c.w) + "x" + std::to_string(c.h) + ".png");
        ASSERT_EQ(int(img.getWidth()), c.w);
        ASSERT_EQ(int(img.getHeight()), c.h);
        const auto s = locus::test::pixelStats(img, kBg);
        EXPECT_GT(s.fractionNotBackground, 0.05) << c.w << "x" << c.h;
        EXPECT_GT(s.distinctColours, 20u);
        EXPECT_GT(s.lumaStd, 10.0);
        // The image reads back straight: the top-left pixel is the background, not a sheared row.
        EXPECT_TRUE(sameRgb(rgbAt(img, c.w - 1, c.h - 1), kBg))
            << str(rgbAt(img, c.w - 1, c.h - 1));
    }
    // The saved PNG has the size too.
    mrpt::img::CImage back;
    ASSERT_TRUE(back.loadFromFile(outDir() + "/size_333x222.png"));
    EXPECT_EQ(back.getWidth(), 333u);
    EXPECT_EQ(back.getHeight(), 222u);
}

// Height colouring: low points get the low end of the colour map, high points the high end.
TEST(VizSnapshot, PointsAreColouredByHeightOrIntensity)
{
    locus::PointCloud c;
    c.push_back(-5, 0, 0);
    c.push_back(5, 0, 10);
    c.intensity = {100, 0};
    locus::SnapshotOptions o = bare(locus::SnapshotView::TopDown, 400, 300);
    o.pointSize = 7;
    o.metresPerPixel = 0.05;
    o.target = Eigen::Vector3d(0, 0, 0);
    locus::SnapshotInfo info;
    auto img = locus::renderMapSnapshot(c, {}, o, &info);
    EXPECT_DOUBLE_EQ(info.colorMin, 0);
    EXPECT_DOUBLE_EQ(info.colorMax, 10);
    // (-5, 0) -> (100, 150); (5, 0) -> (300, 150)
    EXPECT_TRUE(sameRgb(rgbAt(img, 100, 150), locus::colormapMap(0), 1))
        << str(rgbAt(img, 100, 150));
    EXPECT_TRUE(sameRgb(rgbAt(img, 300, 150), locus::colormapMap(1), 1))
        << str(rgbAt(img, 300, 150));
    o.coloring = locus::PointColoring::Intensity;
    img = locus::renderMapSnapshot(c, {}, o, &info);
    EXPECT_TRUE(sameRgb(rgbAt(img, 100, 150), locus::colormapMap(1), 1))
        << str(rgbAt(img, 100, 150));
    EXPECT_TRUE(sameRgb(rgbAt(img, 300, 150), locus::colormapMap(0), 1))
        << str(rgbAt(img, 300, 150));
}

TEST(VizSnapshot, BadOptionsAreOneLineErrors)
{
    locus::PointCloud c = gridMap();
    locus::SnapshotOptions o;
    o.coloring = locus::PointColoring::Intensity;
    try
    {
        locus::renderMapSnapshot(c, {}, o);
        FAIL() << "no error";
    }
    catch (const locus::Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("no intensity"), std::string::npos) << e.what();
    }
    o = locus::SnapshotOptions();
    o.width = 4;
    EXPECT_THROW(locus::renderMapSnapshot(c, {}, o), locus::Error);
    o = locus::SnapshotOptions();
    o.pointSize = 0;
    EXPECT_THROW(locus::renderMapSnapshot(c, {}, o), locus::Error);
    EXPECT_THROW(locus::parseSnapshotView("front"), locus::Error);
    EXPECT_THROW(locus::parsePointColoring("rgb"), locus::Error);
    EXPECT_THROW(locus::saveImage(mrpt::img::CImage(10, 10), "/nonexistent/dir/x.png"),
                 locus::Error);
}

TEST(VizSnapshot, EmptyMapWithTrajectoryStillRenders)
{
    const auto img = locus::renderMapSnapshot({}, {{"square", square(4), std::nullopt}},
                                              bare(locus::SnapshotView::TopDown, 320, 240));
    const auto s = locus::test::pixelStats(img, kBg);
    EXPECT_GT(s.fractionNotBackground, 0.005);
}

TEST(VizSnapshot, TimeLapseWritesNumberedFrames)
{
    const std::string dir = outDir() + "/timelapse";
    locus::SnapshotOptions o;
    o.width = 320;
    o.height = 240;
    locus::SnapshotTimeLapse tl(dir, 5, o);
    EXPECT_FALSE(tl.due(0));
    EXPECT_FALSE(tl.due(4));
    EXPECT_TRUE(tl.due(5));
    EXPECT_TRUE(tl.due(10));
    const auto traj = square(10);
    const std::string p = tl.write(42, gridMap(), traj);
    EXPECT_EQ(std::filesystem::path(p).filename().string(), "snapshot_000042.png");
    mrpt::img::CImage back;
    ASSERT_TRUE(back.loadFromFile(p));
    EXPECT_EQ(back.getWidth(), 320u);
    EXPECT_THROW(locus::SnapshotTimeLapse(dir, 0, o), locus::Error);
}

TEST(VizSnapshot, NonFinitePointsDoNotBreakFramingOrRendering)
{
    locus::PointCloud c = gridMap();
    c.push_back(NAN, 0, 0);
    c.push_back(0, INFINITY, 0);
    locus::SnapshotInfo info;
    const auto img =
        locus::renderMapSnapshot(c, {}, bare(locus::SnapshotView::TopDown, 320, 240), &info);
    EXPECT_TRUE(std::isfinite(info.camera.metresPerPixel()));
    EXPECT_TRUE(info.camera.target.allFinite());
    EXPECT_TRUE(std::isfinite(info.camera.zFar));
    // The 40 m grid fills the fitted view (0.05 margin): most pixels are map points.
    EXPECT_GT(locus::test::pixelStats(img, kBg).fractionNotBackground, 0.2);
}
