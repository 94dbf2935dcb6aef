// locus-viewer for real under a virtual X server: it starts, renders the scene (checked on an X
// screenshot taken with xwd), and quits on the q key or after --quit-after.
#include <gtest/gtest.h>
#include <locus/common/Timing.h>
#include <locus/viz/ImageIO.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "XwdReader.h"
#include "locus_test_data.h"
#include "viz_test_util.h"

using locus::test::rgbAt;
using locus::test::sameRgb;

namespace
{
bool onPath(const std::string& exe)
{
    return std::system(("command -v " + exe + " >/dev/null 2>&1").c_str()) == 0;
}

std::string slurp(const std::string& p)
{
    std::ifstream f(p);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

#define REQUIRE_X_TOOLS()                                                        \
    do                                                                           \
    {                                                                            \
        for (const char* t : {"xvfb-run", "xwd", "xdotool"})                     \
            if (!onPath(t))                                                      \
            {                                                                    \
                if (locus::test::inCI()) FAIL() << t << " missing in CI";        \
                GTEST_SKIP() << t << " not installed (scripts/install_deps.sh)"; \
            }                                                                    \
        if (!std::filesystem::exists(locus::test::binPath("locus-viewer")))      \
            GTEST_SKIP() << "locus-viewer not built";                            \
    } while (0)

struct Inputs
{
    std::string rawlog = locus::test::sourcePath("sample/balm_os0_indoor_30.rawlog");
    std::string params = locus::test::sourcePath("params/default.yaml");
    bool ok() const { return std::filesystem::exists(rawlog) && std::filesystem::exists(params); }
};
}  // namespace

TEST(VizViewer, RendersUnderXvfbAndQuitsOnKeyQ)
{
    REQUIRE_X_TOOLS();
    const Inputs in;
    if (!in.ok()) GTEST_SKIP() << "sample rawlog or params not found";
    const std::string dir = locus::test::scratchDir("viz_viewer");
    const std::string ready = dir + "/ready.txt", shot = dir + "/shot.xwd";
    // The viewer would stay open 60 s after the last scan: only the q key can end it in time.
    const std::string viewer = locus::test::binPath("locus-viewer") + " --rawlog " + in.rawlog +
                               " --params " + in.params +
                               " --max-scans 6 --quit-after 60 --size 800x600 --ready-file " +
                               ready + " >" + dir + "/viewer.out 2>" + dir + "/viewer.err";
    // Screenshot, then key 1 (hide the scan layer) and a second screenshot, then q.
    const std::string win = "W=$(xdotool search --onlyvisible --name locus-viewer: | head -1); ";
    const std::string script = viewer + " & P=$!; i=0; while [ ! -f " + ready +
                               " ] && [ $i -lt 600 ]; do sleep 0.1; i=$((i+1)); done; xwd -root "
                               "-silent -out " +
                               shot + "; " + win +
                               "xdotool windowfocus --sync $W key 1; sleep 1.5; xwd -root -silent "
                               "-out " +
                               dir + "/noscan.xwd; xdotool key q; wait $P; echo $? >" + dir +
                               "/viewer.rc";
    const auto t0 = locus::MonotonicClock::now();
    const int rc = std::system(
        ("xvfb-run -a -s '-screen 0 1024x768x24' sh -c '" + script + "' >" + dir + "/xvfb.log 2>&1")
            .c_str());
    const double secs = locus::msSince(t0) / 1e3;
    ASSERT_EQ(rc, 0) << slurp(dir + "/xvfb.log");
    EXPECT_EQ(slurp(dir + "/viewer.rc"), "0\n") << slurp(dir + "/viewer.err");
    EXPECT_EQ(slurp(ready), "scans 6\n");
    EXPECT_NE(slurp(dir + "/viewer.out").find("6 scans (6 posed, 0 skipped)"), std::string::npos);
    EXPECT_LT(secs, 50) << "the viewer did not quit on the q key";

    const mrpt::img::CImage img = locus::test::readXwd(shot);
    locus::saveImage(img, dir + "/shot.png");
    ASSERT_EQ(img.getWidth(), 1024u);  // the whole virtual screen
    ASSERT_EQ(img.getHeight(), 768u);
    // The window (800x600 at the top-left corner) shows the dark background, the orange scan
    // points and white text; outside it the root window is black.
    const mrpt::img::TColor background(20, 23, 28), orange(255, 140, 0);
    std::size_t bg = 0, scan = 0, text = 0, outside = 0;
    for (int y = 0; y < 600; y++)
        for (int x = 0; x < 800; x++)
        {
            const auto c = rgbAt(img, x, y);
            bg += sameRgb(c, background, 3);
            scan += sameRgb(c, orange, 10);
            text += (y < 80 && c.R > 200 && c.G > 200 && c.B > 200);
        }
    for (int y = 620; y < 768; y++)
        for (int x = 0; x < 1024; x++) outside += rgbAt(img, x, y).R > 0;
    EXPECT_GT(bg, 800u * 600u / 4) << "background";
    EXPECT_GT(scan, 500u) << "scan points";
    EXPECT_GT(text, 200u) << "status text";
    EXPECT_EQ(outside, 0u);

    // Key 1 hid the scan layer.
    const mrpt::img::CImage hidden = locus::test::readXwd(dir + "/noscan.xwd");
    locus::saveImage(hidden, dir + "/noscan.png");
    std::size_t scanAfter = 0;
    for (int y = 0; y < 600; y++)
        for (int x = 0; x < 800; x++) scanAfter += sameRgb(rgbAt(hidden, x, y), orange, 10);
    EXPECT_LT(scanAfter, scan / 20) << "before " << scan << " after " << scanAfter;
}

// Started paused, the viewer processes nothing until s (step) is pressed: two presses finish a
// two-scan run.
TEST(VizViewer, PausedViewerStepsOneScanPerKeyS)
{
    REQUIRE_X_TOOLS();
    const Inputs in;
    if (!in.ok()) GTEST_SKIP() << "sample rawlog or params not found";
    const std::string dir = locus::test::scratchDir("viz_viewer_step");
    const std::string ready = dir + "/ready.txt";
    const std::string script =
        locus::test::binPath("locus-viewer") + " --rawlog " + in.rawlog + " --params " + in.params +
        " --paused --max-scans 2 --quit-after 0.5 --size 320x240 --ready-file " + ready + " >" +
        dir + "/out.txt 2>&1 & P=$!; sleep 3; test -f " + ready + " && echo early >" + dir +
        "/early.txt; W=; for i in $(seq 100); do W=$(xdotool search --onlyvisible --name "
        "locus-viewer: | head -1); [ -n \"$W\" ] && break; sleep 0.3; done; "
        "xdotool windowfocus --sync $W key s; sleep 1; xdotool key s; "
        "wait $P; echo $? >" +
        dir + "/rc.txt";
    const int rc = std::system(
        ("timeout 60 xvfb-run -a sh -c '" + script + "' >" + dir + "/xvfb.log 2>&1").c_str());
    ASSERT_EQ(rc, 0) << slurp(dir + "/xvfb.log");
    EXPECT_FALSE(std::filesystem::exists(dir + "/early.txt")) << "ran while paused";
    EXPECT_EQ(slurp(dir + "/rc.txt"), "0\n") << slurp(dir + "/out.txt");
    EXPECT_EQ(slurp(ready), "scans 2\n");
    EXPECT_NE(slurp(dir + "/out.txt").find("2 scans"), std::string::npos)
        << slurp(dir + "/out.txt");
}

TEST(VizViewer, QuitsByItselfAfterQuitAfter)
{
    REQUIRE_X_TOOLS();
    const Inputs in;
    if (!in.ok()) GTEST_SKIP() << "sample rawlog or params not found";
    const std::string dir = locus::test::scratchDir("viz_viewer_quit");
    const int rc =
        std::system(("xvfb-run -a " + locus::test::binPath("locus-viewer") + " --rawlog " +
                     in.rawlog + " --params " + in.params +
                     " --max-scans 2 --quit-after 0.2 --size 320x240 >" + dir + "/out.txt 2>&1")
                        .c_str());
    EXPECT_EQ(rc, 0) << slurp(dir + "/out.txt");
    EXPECT_NE(slurp(dir + "/out.txt").find("2 scans"), std::string::npos);
}

TEST(VizViewer, BadInputIsOneErrorLineBeforeAnyWindow)
{
    if (!std::filesystem::exists(locus::test::binPath("locus-viewer")))
        GTEST_SKIP() << "locus-viewer not built";
    const Inputs in;
    const std::string dir = locus::test::scratchDir("viz_viewer_err");
    struct Case
    {
        std::string args, want;
    };
    for (const Case& c :
         {Case{"--params " + in.params, "--rawlog"},
          Case{"--rawlog " + dir + "/none.rawlog --params " + in.params, "none.rawlog"},
          Case{"--rawlog " + in.rawlog + " --params " + dir + "/none.yaml", "none.yaml"},
          Case{"--rawlog " + in.rawlog + " --params " + in.params + " --size 9x9", "--size"},
          Case{"--rawlog " + in.rawlog + " --params " + in.params, "DISPLAY"}})
    {
        // No DISPLAY: a bad input must be reported before a window is needed.
        const int rc = std::system(("env -u DISPLAY " + locus::test::binPath("locus-viewer") + " " +
                                    c.args + " >/dev/null 2>" + dir + "/err.txt")
                                       .c_str());
        const std::string err = slurp(dir + "/err.txt");
        EXPECT_EQ(WEXITSTATUS(rc), 1) << c.args;
        EXPECT_EQ(err.rfind("error: ", 0), 0u) << err;
        EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
        EXPECT_NE(err.find(c.want), std::string::npos) << c.args << " -> " << err;
    }
}
