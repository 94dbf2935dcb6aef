// locus-snapshot: renders a point map and trajectories to a PNG, headless (off-screen OpenGL).
//   locus-snapshot --map MAP.ply --out OUT.png [--traj A.tum[:label]]... [--view
//   top|side|perspective] locus-snapshot --rawlog IN.rawlog --tum EST.tum[:label] --out OUT.png
//   [--voxel 0.1] ...
// With --rawlog the map is re-assembled from the scans placed along the --tum trajectory
// (voxel-decimated), and that trajectory is drawn too. Bad input prints one line
// "error: <file or option>: <problem>" on stderr and exits 1.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>
#include <locus/common/Timing.h>
#include <locus/common/Trajectory.h>
#include <locus/io/ScanReaders.h>
#include <locus/viz/MapAssembly.h>
#include <locus/viz/Snapshot.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
/// "PATH[:label]" -> layer (label defaults to the file name without extension).
locus::TrajectoryLayer readLayer(const std::string& spec)
{
    std::string path = spec, label;
    const auto colon = spec.rfind(':');
    if (colon != std::string::npos && spec.find('/', colon) == std::string::npos)
    {
        path = spec.substr(0, colon);
        label = spec.substr(colon + 1);
    }
    if (label.empty()) label = std::filesystem::path(path).stem().string();
    locus::TrajectoryLayer l{label, locus::readTum(path), std::nullopt};
    if (l.poses.empty()) throw locus::Error(path + ": no poses in file");
    return l;
}

void parseSize(const std::string& s, int& w, int& h)
{
    const auto x = s.find('x');
    char *e1 = nullptr, *e2 = nullptr;
    if (x != std::string::npos)
    {
        const std::string a = s.substr(0, x), b = s.substr(x + 1);
        w = static_cast<int>(std::strtol(a.c_str(), &e1, 10));
        h = static_cast<int>(std::strtol(b.c_str(), &e2, 10));
        if (!a.empty() && !b.empty() && *e1 == '\0' && *e2 == '\0' && w >= 16 && h >= 16 &&
            w <= 8192 && h <= 8192)
            return;
    }
    throw locus::Error("--size: '" + s + "' is not WxH with 16..8192 pixels (e.g. 1280x960)");
}

Eigen::Vector3d parseVector(const std::string& s, const char* option)
{
    std::stringstream ss(s);
    std::string item;
    std::vector<double> v;
    while (std::getline(ss, item, ','))
    {
        char* end = nullptr;
        const double d = std::strtod(item.c_str(), &end);
        if (item.empty() || *end != '\0' || !std::isfinite(d))
            throw locus::Error(std::string(option) + ": '" + s + "' is not X,Y,Z in metres");
        v.push_back(d);
    }
    if (v.size() != 3)
        throw locus::Error(std::string(option) + ": '" + s + "' is not X,Y,Z in metres");
    return {v[0], v[1], v[2]};
}

int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd("locus-snapshot: off-screen map and trajectory snapshot to PNG", ' ', "0.1");
    TCLAP::ValueArg<std::string> mapArg("", "map",
                                        "point map (PLY from locus-odometry --out-map; "
                                        "also PCD or KITTI .bin)",
                                        false, "", "MAP.ply", cmd);
    TCLAP::ValueArg<std::string> rawlogArg(
        "", "rawlog", "re-assemble the map from this rawlog's scans along --tum", false, "",
        "IN.rawlog", cmd);
    TCLAP::ValueArg<std::string> tumArg("", "tum", "trajectory that places the --rawlog scans",
                                        false, "", "EST.tum[:label]", cmd);
    TCLAP::MultiArg<std::string> trajArg("", "traj", "trajectory to draw (repeatable)", false,
                                         "A.tum[:label]", cmd);
    std::vector<std::string> views = {"top", "side", "perspective"};
    TCLAP::ValuesConstraint<std::string> viewC(views);
    TCLAP::ValueArg<std::string> viewArg("", "view", "view (default top)", false, "top", &viewC,
                                         cmd);
    TCLAP::ValueArg<std::string> sizeArg("", "size", "image size (default 1280x960)", false,
                                         "1280x960", "WxH", cmd);
    TCLAP::ValueArg<float> pointSizeArg("", "point-size", "point size in pixels (default 2)", false,
                                        2.0f, "PX", cmd);
    std::vector<std::string> colors = {"height", "intensity"};
    TCLAP::ValuesConstraint<std::string> colorC(colors);
    TCLAP::ValueArg<std::string> colorArg("", "color", "point colouring (default height)", false,
                                          "height", &colorC, cmd);
    TCLAP::ValueArg<std::string> outArg("", "out", "output image (PNG), required", false, "",
                                        "OUT.png", cmd);
    TCLAP::ValueArg<std::string> titleArg("", "title", "caption drawn at the top", false, "",
                                          "TEXT", cmd);
    TCLAP::ValueArg<double> azArg("", "azimuth", "perspective view azimuth, deg (default -60)",
                                  false, -60, "DEG", cmd);
    TCLAP::ValueArg<double> elArg("", "elevation", "perspective view elevation, deg (default 35)",
                                  false, 35, "DEG", cmd);
    TCLAP::ValueArg<double> distArg(
        "", "distance", "perspective eye distance, m (default: fit the map)", false, 0, "M", cmd);
    TCLAP::ValueArg<std::string> targetArg("", "target", "look-at point (default: map centre)",
                                           false, "", "X,Y,Z", cmd);
    TCLAP::ValueArg<double> mppArg(
        "", "metres-per-pixel", "top/side view scale (default: fit the map)", false, 0, "M", cmd);
    TCLAP::ValueArg<double> voxelArg("", "voxel",
                                     "--rawlog: keep one point per voxel of this size, m "
                                     "(default 0.1; 0 keeps all)",
                                     false, 0.1, "M", cmd);
    TCLAP::ValueArg<int> stepArg("", "scan-step", "--rawlog: use every N-th scan (default 1)",
                                 false, 1, "N", cmd);
    TCLAP::ValueArg<double> maxDtArg("", "max-dt",
                                     "--rawlog: max scan-to-pose time difference, s (default "
                                     "0.05)",
                                     false, 0.05, "S", cmd);
    TCLAP::ValueArg<long> maxPointsArg(
        "", "max-points", "draw at most this many points (default 0 = all)", false, 0, "N", cmd);
    locus::OneLineErrorOutput out(
        "locus-snapshot --map run.ply --traj run.tum:locus --out run.png");
    cmd.setOutput(&out);
    if (!cmd.parse(argc, argv)) return out.failed ? 1 : 0;

    if (!outArg.isSet()) throw locus::Error("--out: missing (the PNG to write)");
    if (mapArg.isSet() == rawlogArg.isSet())
        throw locus::Error("command line: give exactly one of --map or --rawlog");
    if (rawlogArg.isSet() && !tumArg.isSet())
        throw locus::Error("--rawlog: needs --tum, the trajectory that places the scans");
    if (tumArg.isSet() && !rawlogArg.isSet())
        throw locus::Error("--tum: only used with --rawlog (draw trajectories with --traj)");
    if (stepArg.getValue() < 1) throw locus::Error("--scan-step: must be at least 1");
    if (maxPointsArg.getValue() < 0) throw locus::Error("--max-points: must be >= 0");

    locus::SnapshotOptions opt;
    parseSize(sizeArg.getValue(), opt.width, opt.height);
    opt.view = locus::parseSnapshotView(viewArg.getValue());
    opt.coloring = locus::parsePointColoring(colorArg.getValue());
    opt.pointSize = pointSizeArg.getValue();
    if (!(opt.pointSize > 0 && opt.pointSize <= 64))
        throw locus::Error("--point-size: must be in (0, 64] pixels");
    opt.title = titleArg.getValue();
    opt.azimuthDeg = azArg.getValue();
    opt.elevationDeg = elArg.getValue();
    if (!(std::abs(opt.elevationDeg) <= 90))
        throw locus::Error("--elevation: must be in [-90, 90] degrees");
    opt.distance = distArg.getValue();
    opt.metresPerPixel = mppArg.getValue();
    if (distArg.isSet() && !(opt.distance > 0)) throw locus::Error("--distance: must be > 0");
    if (mppArg.isSet() && !(opt.metresPerPixel > 0))
        throw locus::Error("--metres-per-pixel: must be > 0");
    if (targetArg.isSet()) opt.target = parseVector(targetArg.getValue(), "--target");
    opt.maxPoints = static_cast<std::size_t>(maxPointsArg.getValue());

    std::vector<locus::TrajectoryLayer> layers;
    locus::PointCloud map;
    const auto t0 = locus::MonotonicClock::now();
    std::string source;
    if (mapArg.isSet())
    {
        locus::readCloud(mapArg.getValue(), "auto", map);
        source = mapArg.getValue();
    }
    else
    {
        layers.push_back(readLayer(tumArg.getValue()));
        locus::MapAssemblyOptions mo;
        mo.voxel = voxelArg.getValue();
        mo.scanStep = static_cast<std::size_t>(stepArg.getValue());
        mo.maxDt = maxDtArg.getValue();
        if (!(mo.voxel >= 0)) throw locus::Error("--voxel: must be >= 0");
        if (!(mo.maxDt >= 0)) throw locus::Error("--max-dt: must be >= 0");
        locus::MapAssemblyStats ms;
        map = locus::assembleMapFromRawlog(rawlogArg.getValue(), layers.front().poses, mo, &ms);
        std::printf("assembled %zu of %zu scans (%zu without a pose): %zu points -> %zu\n",
                    ms.scansUsed, ms.scansRead, ms.scansWithoutPose, ms.pointsIn, ms.pointsOut);
        source = rawlogArg.getValue();
    }
    if (opt.coloring == locus::PointColoring::Intensity && !map.empty() && !map.hasIntensity())
        throw locus::Error(source + ": --color intensity: the map has no intensity channel");
    for (const auto& spec : trajArg.getValue()) layers.push_back(readLayer(spec));
    const auto t1 = locus::MonotonicClock::now();

    locus::SnapshotInfo info;
    const mrpt::img::CImage img = locus::renderMapSnapshot(map, layers, opt, &info);
    const auto t2 = locus::MonotonicClock::now();
    locus::saveImage(img, outArg.getValue());
    const auto t3 = locus::MonotonicClock::now();
    std::printf("wrote %s (%dx%d, %s view, %zu points, %zu trajectories)\n",
                outArg.getValue().c_str(), opt.width, opt.height, locus::toString(opt.view),
                info.pointsDrawn, layers.size());
    std::printf("time: load %.3f s, render %.3f s, save %.3f s\n", locus::msBetween(t0, t1) / 1e3,
                locus::msBetween(t1, t2) / 1e3, locus::msBetween(t2, t3) / 1e3);
    return 0;
}
}  // namespace

int main(int argc, char** argv)
{
    return locus::runApp(argc, argv, run);
}
