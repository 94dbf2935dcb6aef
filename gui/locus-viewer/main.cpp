// locus-viewer: runs the LOCUS 2.0 odometry over a rawlog and shows it live in a 3D window: the
// current scan, the local map, the trajectory, and the leaf size / timings of the last scan.
//   locus-viewer --rawlog IN.rawlog --params P.yaml [--max-scans N] [--quit-after S]
// Keys: space pause/resume, s step one scan (while paused), f follow the robot with the camera,
// 1/2/3 toggle scan/map/trajectory, q quit. Needs an X display (e.g. xvfb-run -a for tests).
// Bad input prints one line "error: <file or option>: <problem>" on stderr and exits 1.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>
#include <locus/common/Timing.h>
#include <locus/io/RawlogReader.h>
#include <locus/odometry/LidarOdometry.h>
#include <mrpt/gui/CDisplayWindow3D.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <thread>

#include "ViewerScene.h"

namespace
{
using Clock = locus::MonotonicClock;

void parseSize(const std::string& s, int& w, int& h)
{
    char* e = nullptr;
    const auto x = s.find('x');
    if (x != std::string::npos)
    {
        // Named strings: strtol's end pointer must not point into a destroyed temporary (ASan:
        // stack-use-after-scope with short strings).
        const std::string ws = s.substr(0, x), hs = s.substr(x + 1);
        w = static_cast<int>(std::strtol(ws.c_str(), &e, 10));
        const bool okW = !ws.empty() && *e == '\0';
        h = static_cast<int>(std::strtol(hs.c_str(), &e, 10));
        if (okW && !hs.empty() && *e == '\0' && w >= 64 && h >= 64 && w <= 8192 && h <= 8192)
            return;
    }
    throw locus::Error("--size: '" + s + "' is not WxH with 64..8192 pixels (e.g. 1024x768)");
}

std::string statusLine(const locus::ScanStats& s, std::size_t processed, std::size_t skipped)
{
    char buf[256];
    std::snprintf(buf, sizeof(buf), "scan %zu   (%zu posed, %zu skipped)", s.index, processed,
                  skipped);
    return buf;
}

std::string filterLine(const locus::ScanStats& s)
{
    char buf[256];
    std::snprintf(buf, sizeof(buf), "leaf %.3f m   points %zu -> %zu   map %zu points", s.leafSize,
                  s.pointsIn, s.pointsFiltered, s.mapPoints);
    return buf;
}

std::string timingLine(const locus::ScanStats& s)
{
    char buf[256];
    std::snprintf(buf, sizeof(buf),
                  "ms: total %.1f  prep %.1f  s2s %.1f  s2submap %.1f  map %.1f%s", s.msTotal,
                  s.msPreprocess, s.msScanToScan, s.msScanToMap, s.msMapUpdate,
                  s.skipped ? ("   SKIPPED: " + s.skipReason).c_str() : "");
    return buf;
}

/// MRPT 2.5.8 workaround (the one place): tearing down a CDisplayWindow3D and MRPT's wxWidgets
/// thread at the end of the process sometimes aborts with "free(): invalid pointer" (exit code
/// 134) after all the work was done — seen once in ~40 runs of the paused-step test here and in a
/// CI run; never before the window closes. The viewer has nothing left to save at that point (the
/// ready file is closed, stdout is flushed), so it ends the process without running the window's
/// and the libraries' destructors; the X connection is closed by the kernel.
[[noreturn]] void exitWithoutTeardown()
{
    std::fflush(stdout);
    std::fflush(stderr);
    std::_Exit(0);
}

int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd("locus-viewer: live 3D view of the LOCUS odometry over a rawlog", ' ',
                       "0.1");
    TCLAP::ValueArg<std::string> rawlogArg("", "rawlog", "input rawlog (plain or gz)", false, "",
                                           "IN.rawlog", cmd);
    TCLAP::ValueArg<std::string> paramsArg("", "params", "parameter file (YAML)", false, "",
                                           "P.yaml", cmd);
    TCLAP::ValueArg<long> maxScansArg("", "max-scans", "stop after N scans (default 0 = all)",
                                      false, 0, "N", cmd);
    TCLAP::ValueArg<double> quitAfterArg(
        "", "quit-after",
        "close the window S seconds after the last scan is shown (default: stay open until q)",
        false, -1, "S", cmd);
    TCLAP::ValueArg<std::string> sizeArg("", "size", "window size (default 1024x768)", false,
                                         "1024x768", "WxH", cmd);
    TCLAP::ValueArg<int> mapEveryArg(
        "", "map-every", "refresh the map layer every N scans (default 5)", false, 5, "N", cmd);
    TCLAP::ValueArg<std::string> readyArg(
        "", "ready-file",
        "write this file once the last scan is on screen (for scripted screenshots)", false, "",
        "PATH", cmd);
    TCLAP::SwitchArg pausedArg("", "paused", "start paused (space resumes, s steps)", cmd);
    locus::OneLineErrorOutput out("locus-viewer --rawlog run.rawlog --params params/default.yaml");
    cmd.setOutput(&out);
    if (!cmd.parse(argc, argv)) return out.failed ? 1 : 0;
    if (!rawlogArg.isSet()) throw locus::Error("--rawlog: missing (the rawlog to run)");
    if (!paramsArg.isSet())
        throw locus::Error("--params: missing (a parameter file, e.g. params/default.yaml)");
    if (maxScansArg.getValue() < 0) throw locus::Error("--max-scans: must be >= 0");
    if (mapEveryArg.getValue() < 1) throw locus::Error("--map-every: must be at least 1");
    int W = 0, H = 0;
    parseSize(sizeArg.getValue(), W, H);

    // Every input is checked before a window opens.
    const locus::OdometryParams params = locus::loadOdometryParams(paramsArg.getValue());
    locus::RawlogReader reader(rawlogArg.getValue());
    locus::LidarOdometry odom(params);
    if (!std::getenv("DISPLAY"))
        throw locus::Error(
            "no X display (DISPLAY is not set); run under xvfb-run -a for headless use");

    mrpt::gui::CDisplayWindow3D win("locus-viewer: " + rawlogArg.getValue(), W, H);
    std::unique_ptr<locus::ViewerScene> view;
    {
        auto& scene = win.get3DSceneAndLock();
        view = std::make_unique<locus::ViewerScene>(*scene);
        win.unlockAccess3DScene();
    }
    win.setCameraZoom(60);
    win.setCameraElevationDeg(50);
    win.setCameraAzimuthDeg(-120);
    mrpt::opengl::TFontParams font;
    font.vfont_scale = 12;
    font.draw_shadow = true;
    mrpt::opengl::TFontParams help = font;
    help.vfont_scale = 11;
    help.color = mrpt::img::TColorf(0.8f, 0.8f, 0.8f);
    const std::string keys =
        "space pause   s step   f follow   1 scan   2 map   3 trajectory   q quit";
    win.addTextMessage(0.01, 0.96, "locus-viewer: waiting for the first scan", 1, font);
    win.addTextMessage(0.01, 0.925, "", 2, font);
    win.addTextMessage(0.01, 0.89, "", 4, font);
    win.addTextMessage(0.01, 0.02, keys, 3, help);
    win.forceRepaint();

    bool paused = pausedArg.getValue(), stepOnce = false, follow = true, finished = false;
    bool readyWritten = false;
    locus::ViewerLayers layers;
    std::size_t scans = 0;
    const std::size_t maxScans = static_cast<std::size_t>(maxScansArg.getValue());
    Clock::time_point doneAt;
    locus::PointCloud map;
    mrpt::obs::CObservation::Ptr obs;
    while (win.isOpen())
    {
        bool quit = false;
        while (win.keyHit())
        {
            const int k = std::tolower(win.getPushedKey());
            if (k == 'q' || k == 27)
                quit = true;
            else if (k == ' ')
                paused = !paused;
            else if (k == 's')
                stepOnce = true;
            else if (k == 'f')
                follow = !follow;
            else if (k == '1')
                layers.scan = !layers.scan;
            else if (k == '2')
                layers.map = !layers.map;
            else if (k == '3')
                layers.trajectory = !layers.trajectory;
            {
                auto& scene = win.get3DSceneAndLock();
                (void)scene;
                view->setLayers(layers);
                win.unlockAccess3DScene();
            }
            win.updateTextMessage(
                3, keys + (paused ? "   [PAUSED]" : "") + (follow ? "" : "   [camera free]"));
            win.forceRepaint();
        }
        if (quit) break;

        if (!finished && (!paused || stepOnce))
        {
            stepOnce = false;
            // Feed observations until one scan was processed (posed or skipped) or the end.
            bool gotScan = false, posed = false;
            while (!gotScan)
            {
                if (!reader.next(obs))
                {
                    finished = true;
                    break;
                }
                const std::size_t skippedBefore = odom.scansSkipped();
                posed = odom.process(obs);
                gotScan = posed || odom.scansSkipped() != skippedBefore;
            }
            if (gotScan)
            {
                scans++;
                const locus::ScanStats st = odom.lastStats();
                const locus::StampedPose pose = odom.currentPose();
                const bool refreshMap = st.keyframe || scans % mapEveryArg.getValue() == 0;
                if (refreshMap) odom.localMap().exportPoints(map);
                {
                    auto& scene = win.get3DSceneAndLock();
                    (void)scene;
                    if (posed)
                    {
                        view->setScan(odom.lastScan(), pose.T);
                        view->addPose(pose.T);
                    }
                    if (refreshMap) view->setMap(map);
                    win.unlockAccess3DScene();
                }
                if (follow)
                {
                    const Eigen::Vector3d p = pose.T.translation();
                    win.setCameraPointingToPoint(float(p.x()), float(p.y()), float(p.z()));
                }
                win.updateTextMessage(1,
                                      statusLine(st, odom.scansProcessed(), odom.scansSkipped()));
                win.updateTextMessage(2, filterLine(st));
                win.updateTextMessage(4, timingLine(st));
                win.forceRepaint();
                if (maxScans > 0 && scans >= maxScans) finished = true;
            }
            if (finished)
            {
                doneAt = Clock::now();
                std::printf("locus-viewer: %zu scans (%zu posed, %zu skipped)\n", scans,
                            odom.scansProcessed(), odom.scansSkipped());
                std::fflush(stdout);
                // The final map, so the last frame shows everything.
                odom.localMap().exportPoints(map);
                auto& scene = win.get3DSceneAndLock();
                (void)scene;
                view->setMap(map);
                win.unlockAccess3DScene();
                win.forceRepaint();
            }
            continue;
        }
        if (finished)
        {
            // Repaints are asynchronous: give the window a moment before announcing the frame.
            if (!readyWritten && locus::msSince(doneAt) > 1e3)
            {
                readyWritten = true;
                doneAt = Clock::now();
                if (readyArg.isSet())
                {
                    std::ofstream f(readyArg.getValue());
                    f << "scans " << scans << "\n";
                    if (!f) throw locus::Error(readyArg.getValue() + ": cannot write");
                }
            }
            if (readyWritten && quitAfterArg.getValue() >= 0 &&
                locus::msSince(doneAt) > 1e3 * quitAfterArg.getValue())
                break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    exitWithoutTeardown();
}
}  // namespace

int main(int argc, char** argv)
{
    return locus::runApp(argc, argv, run);
}
