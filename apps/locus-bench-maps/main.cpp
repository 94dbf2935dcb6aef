// locus-bench-maps: sliding-window local maps on a long replay (LOCUS 2.0 Table II / Fig. 5b).
//   locus-bench-maps [--data DIR] [--short-km 1] [--long-km 10] [--quick] [--csv FILE]
//                    [--latency-only] [--odometry [--params P.yaml]]
// The world is a real hall (balm_os0_indoor scans merged at their reference poses) repeated along
// x; at keyframes along a long path (a gentle S-curve) a 3000-point scan is drawn from the world
// around the robot and inserted, the window slides, and every few keyframes a k-NN batch (k = 5,
// one query per scan point, as in registration) runs against the map. Every map run is a forked
// child process, so its RSS is its own. Printed: the Table II analogue (memory and CPU relative to
// an unbounded map, time per insert / delete / k-NN call), RSS and map memory vs distance with the
// slope after the window is full, the double-buffered map's k-NN batch time while rebuilds run
// (p99 vs median), and the ikd-tree's time per keyframe on the calling thread with its large
// rebuilds there and on the worker (median / p99 / max; map.ikd_background_rebuild_size). Bad
// input: one line "error: ..." on stderr, exit 1.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>
#include <locus/common/Statistics.h>
#include <locus/common/Timing.h>
#include <locus/io/ScanReaders.h>
#include <locus/io/SequenceFiles.h>
#include <locus/maps/DoubleBufferedMap.h>
#include <locus/maps/IncrementalKdTreeMap.h>
#include <locus/maps/MapAdapter.h>
#include <locus/maps/MapInspection.h>
#include <locus/odometry/LidarOdometry.h>
#include <locus/preprocess/AdaptiveVoxelFilter.h>
#include <locus/preprocess/NormalEstimator.h>
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#ifndef LOCUS_BENCH_DEFAULT_DATA
#define LOCUS_BENCH_DEFAULT_DATA ""
#endif
#ifndef LOCUS_BENCH_DEFAULT_PARAMS
#define LOCUS_BENCH_DEFAULT_PARAMS "params/default.yaml"
#endif

namespace
{
using Clock = locus::MonotonicClock;
using locus::LocalMapParams;
using locus::PointCloud;

double rssMB()
{
    std::ifstream f("/proc/self/statm");
    long pages = 0, resident = 0;
    f >> pages >> resident;
    return double(resident) * double(sysconf(_SC_PAGESIZE)) / 1e6;
}
/// Least-squares slope of y over x.
double slope(const std::vector<double>& x, const std::vector<double>& y)
{
    const double n = double(x.size());
    if (x.size() < 2) return 0;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); i++)
    {
        sx += x[i];
        sy += y[i];
        sxx += x[i] * x[i];
        sxy += x[i] * y[i];
    }
    const double d = n * sxx - sx * sx;
    return d != 0 ? (n * sxy - sx * sy) / d : 0;
}

// ---------------------------------------------------------------------------------------------
// Scans

/// The replayed world: one real "hall" (scans of balm_os0_indoor merged at their reference poses,
/// voxelized at 5 cm, PCA normals) repeated every `tile` metres along x, so that a long path keeps
/// seeing new but realistic structure. Each keyframe's scan is 3000 points drawn at random from the
/// world points within `range` of the robot, with 1 cm Gaussian noise: consecutive scans revisit
/// the same surfaces (as a real lidar does), which is what the maps' de-duplication acts on.
struct World
{
    PointCloud hall;  // with normals, x in [x0, x0 + tile)
    double x0 = 0, tile = 60, yCentre = 0, zCentre = 0;
    std::string source;

    void sampleScan(const Eigen::Vector3d& robot, double range, std::mt19937& rng,
                    PointCloud& out) const
    {
        out.clear();
        const long k0 = long(std::floor((robot.x() - range - x0) / tile));
        const long k1 = long(std::floor((robot.x() + range - x0) / tile));
        std::uniform_int_distribution<long> tileOf(k0, k1);
        std::uniform_int_distribution<std::size_t> pointOf(0, hall.size() - 1);
        std::normal_distribution<float> noise(0.0f, 0.01f);
        const double r2 = range * range;
        for (int attempt = 0; attempt < 200000 && out.size() < 3000; attempt++)
        {
            const long k = tileOf(rng);
            const std::size_t i = pointOf(rng);
            const double x = hall.x[i] + double(k) * tile, y = hall.y[i], z = hall.z[i];
            const double dx = x - robot.x(), dy = y - robot.y(), dz = z - robot.z();
            if (dx * dx + dy * dy + dz * dz > r2) continue;
            out.push_back(float(x) + noise(rng), float(y) + noise(rng), float(z) + noise(rng));
            out.nx.push_back(hall.nx[i]);
            out.ny.push_back(hall.ny[i]);
            out.nz.push_back(hall.nz[i]);
        }
    }
};

World realWorld(const std::string& dir, int scansUsed)
{
    const auto poses = locus::readKittiPoses(dir + "/poses_kitti.txt");
    PointCloud merged, raw;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int used = 0;
    const int step = std::max(1, int(poses.size()) / std::max(1, scansUsed));
    for (std::size_t i = 0; i < poses.size() && used < scansUsed; i += std::size_t(step))
    {
        char name[32];
        std::snprintf(name, sizeof(name), "scans/%06zu.bin", i);
        locus::readKittiBin(dir + "/" + name, raw);
        for (std::size_t j = 0; j < raw.size(); j++)
        {
            const Eigen::Vector3d p = poses[i] * raw.pointd(j);
            merged.push_back(float(p.x()), float(p.y()), float(p.z()));
        }
        mean += poses[i].translation();
        used++;
    }
    mean /= std::max(1, used);
    World w;
    w.source = std::to_string(used) + " real balm_os0_indoor scans merged at their reference poses";
    w.tile = 60.0;
    w.x0 = mean.x() - w.tile / 2;
    w.yCentre = mean.y();
    w.zCentre = mean.z();
    // One tile: the hall within +-30 m of the trajectory along x.
    PointCloud crop;
    for (std::size_t j = 0; j < merged.size(); j++)
        if (merged.x[j] >= w.x0 && merged.x[j] < w.x0 + w.tile)
            crop.push_back(merged.x[j], merged.y[j], merged.z[j]);
    locus::AdaptiveVoxelFilter voxel;
    voxel.voxelize(crop, 0.05, w.hall);
    locus::NormalEstimator normals;
    normals.compute(w.hall, mean.cast<float>());
    return w;
}

/// Fallback: a synthetic corridor tile (walls, floor, ceiling on a 5 cm grid), analytic normals.
World syntheticWorld()
{
    World w;
    w.source = "synthetic corridor (balm_os0_indoor not found)";
    w.tile = 60.0;
    w.x0 = -30;
    auto add = [&](float x, float y, float z, float nx, float ny, float nz)
    {
        w.hall.push_back(x, y, z);
        w.hall.nx.push_back(nx);
        w.hall.ny.push_back(ny);
        w.hall.nz.push_back(nz);
    };
    for (float x = -30; x < 30; x += 0.05f)
    {
        for (float z = -1; z <= 3; z += 0.05f)
        {
            add(x, -5, z, 0, 1, 0);
            add(x, 5, z, 0, -1, 0);
        }
        for (float y = -5; y <= 5; y += 0.05f)
        {
            add(x, y, -1, 0, 0, 1);
            add(x, y, 3, 0, 0, -1);
        }
    }
    return w;
}

/// Keyframe poses along a gentle S-curve through the tiles (x forward, y = A sin(2 pi x / P)),
/// every `spacing` m of travel, heading tangent to the path.
struct Keyframe
{
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    double distance;
};
std::vector<Keyframe> makePath(const World& w, double lengthM, double spacing)
{
    const double A = 8.0, P = 1500.0;
    std::vector<Keyframe> kf;
    double x = 0, travelled = 0, nextKf = 0;
    Eigen::Vector2d prev(0, 0);
    while (travelled <= lengthM)
    {
        const Eigen::Vector2d cur(x, A * std::sin(2 * M_PI * x / P));
        travelled += (cur - prev).norm();
        prev = cur;
        if (travelled >= nextKf)
        {
            const double dy = A * 2 * M_PI / P * std::cos(2 * M_PI * x / P);
            Keyframe k;
            k.R = Eigen::AngleAxisd(std::atan(dy), Eigen::Vector3d::UnitZ()).toRotationMatrix();
            k.t = Eigen::Vector3d(w.x0 + cur.x(), w.yCentre + cur.y(), w.zCentre);
            k.distance = travelled;
            kf.push_back(k);
            nextKf += spacing;
        }
        x += 0.05;
    }
    return kf;
}

// ---------------------------------------------------------------------------------------------
// One run (in a child process)

/// The scan points inside the window box: the queries registration would make (points outside
/// the window have no map neighbours).
void insideWindow(const PointCloud& scan, const Eigen::Vector3d& c, double h,
                  std::vector<Eigen::Vector3f>& out)
{
    out.clear();
    for (std::size_t j = 0; j < scan.size(); j++)
        if (std::abs(scan.x[j] - c.x()) <= h && std::abs(scan.y[j] - c.y()) <= h &&
            std::abs(scan.z[j] - c.z()) <= h)
            out.push_back(scan.point(j));
}

struct RunSpec
{
    std::string label;
    LocalMapParams params;
    double lengthM = 1000, spacing = 2;
    int knnEvery = 5;
    bool syncEachKeyframe = false;  // double-buffered, deterministic: one rebuild per keyframe
};

struct Sample
{
    double distance, rssMB, mapMB;
    std::size_t points;
};

struct RunResult
{
    double cpu = 0, wall = 0, peakMapMB = 0, peakRssMB = 0, baseRssMB = 0;
    double insertUs = 0, deleteMs = 0, knnUsPerQuery = 0, knnBatchMs = 0, rebuildWaitMs = 0,
           rebuildCpuS = 0;
    std::size_t inserts = 0, slides = 0, batches = 0, points = 0, rebuilds = 0;
    std::vector<Sample> samples;
};

RunResult runReplay(const RunSpec& spec, const World& world0)
{
    RunResult r;
    const auto path = makePath(world0, spec.lengthM, spec.spacing);
    std::mt19937 rng(42);  // the same scans for every map
    PointCloud world;
    std::vector<locus::MapNeighbor> nn;
    std::vector<Eigen::Vector3f> qs;
    malloc_trim(0);  // free heap pages back to the OS: the baseline is what is really in use
    r.baseRssMB = rssMB();
    const double cpu0 = locus::processCpuMs();
    const auto w0 = Clock::now();
    // The double-buffered map is built as its own type: its rebuild CPU time is reported too.
    std::unique_ptr<locus::InspectableMap> map;
    const locus::DoubleBufferedMap* db = nullptr;
    if (spec.params.type == locus::DoubleBufferedMap::kTypeName)
    {
        auto adapted = std::make_unique<locus::MapAdapter<locus::DoubleBufferedMap>>(spec.params);
        db = &adapted->map();
        map = std::move(adapted);
    }
    else
        map = locus::makeInspectableMap(spec.params);
    double insertCpuMs = 0, deleteCpuMs = 0, knnCpuMs = 0, waitWallMs = 0, queries = 0;
    double nextSample = 0;
    for (std::size_t i = 0; i < path.size(); i++)
    {
        const Keyframe& k = path[i];
        world0.sampleScan(k.t, 50.0, rng, world);
        const Eigen::Vector3d before = map->windowCenter();
        double c = locus::threadCpuMs();
        map->updateRobotPosition(k.t);
        const double dUpdateMs = locus::threadCpuMs() - c;
        if (map->windowCenter() != before && i > 0)
        {
            r.slides++;
            deleteCpuMs += dUpdateMs;
        }
        c = locus::threadCpuMs();
        map->insert(world);
        insertCpuMs += locus::threadCpuMs() - c;
        r.inserts++;
        if (spec.syncEachKeyframe)
        {
            const auto s0 = Clock::now();
            map->sync();
            waitWallMs += locus::msSince(s0);
        }
        if (spec.knnEvery > 0 && i % std::size_t(spec.knnEvery) == 0)
        {
            map->sync();  // time the search, not a pending rebuild
            insideWindow(world, map->windowCenter(), spec.params.windowHalfSize, qs);
            c = locus::threadCpuMs();
            for (const auto& q : qs) map->knn(q, 5, nn);
            knnCpuMs += locus::threadCpuMs() - c;
            queries += double(qs.size());
            r.batches++;
        }
        const double mapMB = double(map->memoryBytes()) / 1e6;
        r.peakMapMB = std::max(r.peakMapMB, mapMB);
        if (k.distance >= nextSample || i + 1 == path.size())
        {
            const double rss = rssMB() - r.baseRssMB;
            r.peakRssMB = std::max(r.peakRssMB, rss);
            r.samples.push_back({k.distance, rss, mapMB, map->size()});
            nextSample += 100.0;
        }
        else if (i % 20 == 0)
            r.peakRssMB = std::max(r.peakRssMB, rssMB() - r.baseRssMB);
    }
    map->sync();
    r.wall = locus::msSince(w0) / 1e3;
    r.cpu = (locus::processCpuMs() - cpu0) / 1e3;
    r.points = map->size();
    r.rebuilds = map->rebuilds();
    r.insertUs = 1e3 * insertCpuMs / double(std::max<std::size_t>(1, r.inserts));
    r.deleteMs = r.slides ? deleteCpuMs / double(r.slides) : 0;
    r.knnUsPerQuery = queries > 0 ? 1e3 * knnCpuMs / queries : 0;
    r.knnBatchMs = r.batches ? knnCpuMs / double(r.batches) : 0;
    r.rebuildWaitMs = spec.syncEachKeyframe ? waitWallMs / double(r.inserts) : 0;
    r.rebuildCpuS = db ? db->rebuildCpuSeconds() : 0;
    return r;
}

/// The double-buffered map in real-time mode: k-NN batches while its rebuilds run.
struct LatencyResult
{
    std::vector<double> wallMs, cpuMs;
    std::vector<bool> overlapped;
    std::size_t rebuilds = 0;
    std::size_t voluntary = 0, involuntary = 0;  // context switches of the searching thread
};
LatencyResult runLatency(const World& world0, const LocalMapParams& base)
{
    LocalMapParams p = base;
    p.deterministic = false;
    locus::DoubleBufferedMap map(p);
    const auto path = makePath(world0, 700, 2.0);
    std::mt19937 rng(43);
    PointCloud world;
    std::vector<locus::MapNeighbor> nn;
    std::vector<Eigen::Vector3f> qs;
    LatencyResult r;
    for (std::size_t i = 0; i < path.size(); i++)
    {
        world0.sampleScan(path[i].t, 50.0, rng, world);
        map.updateRobotPosition(path[i].t);
        map.insert(world);  // starts a rebuild; nothing waits for it
        if (i < 100)
        {
            map.sync();  // fill the window first
            continue;
        }
        insideWindow(world, map.windowCenter(), p.windowHalfSize, qs);
        const bool busy0 = map.rebuilding();
        rusage ru0{}, ru1{};
        getrusage(RUSAGE_THREAD, &ru0);
        const double c0 = locus::threadCpuMs();
        const auto w0 = Clock::now();
        for (const auto& q : qs) map.knn(q, 5, nn);
        r.wallMs.push_back(locus::msSince(w0));
        r.cpuMs.push_back(locus::threadCpuMs() - c0);
        getrusage(RUSAGE_THREAD, &ru1);
        r.overlapped.push_back(busy0 || map.rebuilding());
        r.voluntary += std::size_t(ru1.ru_nvcsw - ru0.ru_nvcsw);
        r.involuntary += std::size_t(ru1.ru_nivcsw - ru0.ru_nivcsw);
    }
    map.sync();
    r.rebuilds = map.rebuilds();
    return r;
}

/// ikd_tree, the calling thread's time per keyframe (updateRobotPosition + insert, where its
/// rebuilds run unless they go to the worker), the whole process's CPU, and a k-NN checksum of
/// the final map (the same live set answers the same, whichever thread rebuilt).
struct IkdLatencyResult
{
    std::vector<double> wallMs, cpuMs;
    double processCpuS = 0, knnChecksum = 0;
    std::size_t rebuilds = 0, background = 0, points = 0;
};
IkdLatencyResult runIkdLatency(const World& world0, const LocalMapParams& p, double lengthM)
{
    locus::IncrementalKdTreeMap map(p);
    const auto path = makePath(world0, lengthM, 2.0);
    std::mt19937 rng(44);
    PointCloud world;
    IkdLatencyResult r;
    const double cpu0 = locus::processCpuMs();
    for (std::size_t i = 0; i < path.size(); i++)
    {
        world0.sampleScan(path[i].t, 50.0, rng, world);
        const double c0 = locus::threadCpuMs();
        const auto w0 = Clock::now();
        map.updateRobotPosition(path[i].t);
        map.insert(world);
        r.wallMs.push_back(locus::msSince(w0));
        r.cpuMs.push_back(locus::threadCpuMs() - c0);
    }
    map.sync();
    r.processCpuS = (locus::processCpuMs() - cpu0) / 1e3;
    r.rebuilds = map.tree().rebuilds();
    r.background = map.tree().backgroundRebuilds();
    r.points = map.size();
    std::vector<locus::MapNeighbor> nn;
    for (std::size_t i = 0; i < world.size(); i += 7)
    {
        map.knn(Eigen::Vector3f(world.x[i], world.y[i], world.z[i]), 5, nn);
        for (const auto& m : nn) r.knnChecksum += double(m.dist2);
    }
    return r;
}

// ---------------------------------------------------------------------------------------------
// Child processes: results come back as text over a pipe.

std::string serialize(const RunResult& r)
{
    std::ostringstream o;
    o.precision(10);
    o << r.cpu << ' ' << r.wall << ' ' << r.peakMapMB << ' ' << r.peakRssMB << ' ' << r.baseRssMB
      << ' ' << r.insertUs << ' ' << r.deleteMs << ' ' << r.knnUsPerQuery << ' ' << r.knnBatchMs
      << ' ' << r.rebuildWaitMs << ' ' << r.rebuildCpuS << ' ' << r.inserts << ' ' << r.slides
      << ' ' << r.batches << ' ' << r.points << ' ' << r.rebuilds << ' ' << r.samples.size();
    for (const auto& s : r.samples)
        o << ' ' << s.distance << ' ' << s.rssMB << ' ' << s.mapMB << ' ' << s.points;
    return o.str();
}
RunResult deserialize(const std::string& text)
{
    std::istringstream in(text);
    RunResult r;
    std::size_t n = 0;
    in >> r.cpu >> r.wall >> r.peakMapMB >> r.peakRssMB >> r.baseRssMB >> r.insertUs >>
        r.deleteMs >> r.knnUsPerQuery >> r.knnBatchMs >> r.rebuildWaitMs >> r.rebuildCpuS >>
        r.inserts >> r.slides >> r.batches >> r.points >> r.rebuilds >> n;
    for (std::size_t i = 0; i < n && in; i++)
    {
        Sample s{};
        in >> s.distance >> s.rssMB >> s.mapMB >> s.points;
        r.samples.push_back(s);
    }
    if (!in) throw locus::Error("bench child: malformed result");
    return r;
}
std::string serialize(const LatencyResult& r)
{
    std::ostringstream o;
    o.precision(10);
    o << r.rebuilds << ' ' << r.voluntary << ' ' << r.involuntary << ' ' << r.wallMs.size();
    for (std::size_t i = 0; i < r.wallMs.size(); i++)
        o << ' ' << r.wallMs[i] << ' ' << r.cpuMs[i] << ' ' << int(r.overlapped[i]);
    return o.str();
}
std::string serialize(const IkdLatencyResult& r)
{
    std::ostringstream o;
    o.precision(17);
    o << r.processCpuS << ' ' << r.knnChecksum << ' ' << r.rebuilds << ' ' << r.background << ' '
      << r.points << ' ' << r.wallMs.size();
    for (std::size_t i = 0; i < r.wallMs.size(); i++) o << ' ' << r.wallMs[i] << ' ' << r.cpuMs[i];
    return o.str();
}
IkdLatencyResult deserializeIkd(const std::string& text)
{
    std::istringstream in(text);
    IkdLatencyResult r;
    std::size_t n = 0;
    in >> r.processCpuS >> r.knnChecksum >> r.rebuilds >> r.background >> r.points >> n;
    r.wallMs.resize(n);
    r.cpuMs.resize(n);
    for (std::size_t i = 0; i < n && in; i++) in >> r.wallMs[i] >> r.cpuMs[i];
    if (!in) throw locus::Error("bench: bad ikd latency result from the child process");
    return r;
}
LatencyResult deserializeLatency(const std::string& text)
{
    std::istringstream in(text);
    LatencyResult r;
    std::size_t n = 0;
    in >> r.rebuilds >> r.voluntary >> r.involuntary >> n;
    for (std::size_t i = 0; i < n && in; i++)
    {
        double w, c;
        int o;
        in >> w >> c >> o;
        r.wallMs.push_back(w);
        r.cpuMs.push_back(c);
        r.overlapped.push_back(o != 0);
    }
    if (!in) throw locus::Error("bench child: malformed latency result");
    return r;
}

/// Runs fn() in a forked child and returns what it wrote (its own RSS, its own threads).
template <class Fn>
std::string inChild(Fn&& fn)
{
    int fd[2];
    if (pipe(fd) != 0) throw locus::Error("bench: pipe() failed");
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid < 0) throw locus::Error("bench: fork() failed");
    if (pid == 0)
    {
        close(fd[0]);
        std::string out;
        int code = 0;
        try
        {
            out = fn();
        }
        catch (const std::exception& e)
        {
            out = std::string("ERROR ") + e.what();
            code = 1;
        }
        const char* p = out.data();
        std::size_t left = out.size();
        while (left > 0)
        {
            const ssize_t w = write(fd[1], p, left);
            if (w <= 0) break;
            p += w;
            left -= std::size_t(w);
        }
        close(fd[1]);
        _exit(code);
    }
    close(fd[1]);
    std::string text;
    char buf[65536];
    for (;;)
    {
        const ssize_t n = read(fd[0], buf, sizeof(buf));
        if (n <= 0) break;
        text.append(buf, std::size_t(n));
    }
    close(fd[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    if (text.rfind("ERROR ", 0) == 0) throw locus::Error(text.substr(6));
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw locus::Error("bench: a child run failed");
    return text;
}

// ---------------------------------------------------------------------------------------------

LocalMapParams mapParams(const std::string& type, double leaf, double window)
{
    LocalMapParams p;
    p.type = type;
    p.windowHalfSize = window;
    p.recenterDistance = window / 2;
    p.voxelLeaf = leaf;
    p.deterministic = true;
    return p;
}

/// The Table II run and the long memory run (each map in its own child process).
void runTableAndLong(const World& world, double shortM, double longM, double window,
                     double shortSpacing, double longSpacing, const std::string& csv)
{
    // ---- Table II run ----
    std::vector<RunSpec> specs;
    {
        RunSpec s;
        s.lengthM = shortM;
        s.spacing = shortSpacing;
        s.label = "unbounded ikd_tree 0.001";
        s.params = mapParams("ikd_tree", 0.001, 1e7);
        s.params.recenterDistance = 1e7;
        specs.push_back(s);
        s.label = "double_buffered 0.01";
        s.params = mapParams("double_buffered", 0.01, window);
        s.syncEachKeyframe = true;
        specs.push_back(s);
        s.label = "double_buffered 0.1";
        s.params = mapParams("double_buffered", 0.1, window);
        specs.push_back(s);
        s.syncEachKeyframe = false;
        s.label = "ikd_tree 0.1";
        s.params = mapParams("ikd_tree", 0.1, window);
        specs.push_back(s);
        s.label = "voxel_hash 1.0/20/0.1";
        s.params = mapParams("voxel_hash", 0.1, window);
        specs.push_back(s);
    }
    std::vector<RunResult> results;
    for (const auto& s : specs)
    {
        results.push_back(deserialize(inChild([&] { return serialize(runReplay(s, world)); })));
        std::fprintf(stderr, "[bench] %-26s %.1f s\n", s.label.c_str(), results.back().wall);
    }
    const RunResult& ref = results[0];
    std::printf(
        "\n== Table II analogue: %.1f km, keyframe every %.1f m (%zu inserts of one scan), "
        "k-NN batch (k=5, one query per scan point inside the window) every %d keyframes ==\n",
        shortM / 1000, specs[0].spacing, ref.inserts, specs[0].knnEvery);
    std::printf("%-26s %9s %8s %8s %6s %7s %6s %9s %9s %8s %9s\n", "map (leaf m)", "points",
                "map MB", "RSS MB", "mem %", "CPU s", "CPU %", "insert us", "slide ms", "kNN us",
                "rebuild ms");
    for (std::size_t i = 0; i < results.size(); i++)
    {
        const auto& r = results[i];
        const double rebuildMs = r.rebuilds ? 1e3 * r.rebuildCpuS / double(r.rebuilds) : 0;
        std::printf("%-26s %9zu %8.1f %8.1f %6.0f %7.2f %6.0f %9.0f %9.2f %8.2f %9.1f\n",
                    specs[i].label.c_str(), r.points, r.peakMapMB, r.peakRssMB,
                    100.0 * r.peakMapMB / ref.peakMapMB, r.cpu, 100.0 * r.cpu / ref.cpu, r.insertUs,
                    r.deleteMs, r.knnUsPerQuery, rebuildMs);
    }
    std::printf(
        "(map MB: peak of LocalMap::memoryBytes(); RSS MB: peak process RSS above the "
        "pre-map baseline; mem %% and CPU %% relative to the unbounded map; CPU s: whole "
        "process incl. background rebuilds; insert: one %d-point scan, thread CPU; slide: "
        "updateRobotPosition() calls that re-centred (the crop; background for "
        "double_buffered); kNN: per query; rebuild: background CPU per rebuild)\n",
        3000);

    // ---- Long run: RSS vs distance ----
    std::vector<RunSpec> longSpecs;
    for (std::size_t i : {std::size_t(2), std::size_t(3), std::size_t(4)})
    {
        RunSpec s = specs[i];
        s.lengthM = longM;
        s.spacing = longSpacing;
        s.knnEvery = 0;
        longSpecs.push_back(s);
    }
    std::vector<RunResult> longResults;
    for (const auto& s : longSpecs)
    {
        longResults.push_back(deserialize(inChild([&] { return serialize(runReplay(s, world)); })));
        std::fprintf(stderr, "[bench] long %-21s %.1f s\n", s.label.c_str(),
                     longResults.back().wall);
    }
    auto printSeries = [&](const std::vector<RunSpec>& ss, const std::vector<RunResult>& rs,
                           double lengthM, double every)
    {
        std::printf("%8s", "dist m");
        for (const auto& s : ss) std::printf(" | %-28s", s.label.c_str());
        std::printf("\n%8s", "");
        for (std::size_t i = 0; i < ss.size(); i++)
            std::printf(" | %9s %9s %8s", "RSS MB", "map MB", "points");
        std::printf("\n");
        const std::size_t n = rs[0].samples.size();
        for (std::size_t j = 0; j < n; j++)
        {
            const double d = rs[0].samples[j].distance;
            const bool last = j + 1 == n;
            if (!last && std::fmod(d + 1e-6, every) > 1.0 && j != 0) continue;
            std::printf("%8.0f", d);
            for (const auto& r : rs)
            {
                if (j >= r.samples.size()) continue;
                const auto& s = r.samples[j];
                std::printf(" | %9.1f %9.1f %8zu", s.rssMB, s.mapMB, s.points);
            }
            std::printf("\n");
        }
        // Slope once the window is full (after 3 window sizes of travel).
        const double from = std::min(lengthM / 2, 6 * window);
        std::printf("%8s", "slope");
        for (const auto& r : rs)
        {
            std::vector<double> x, yr, ym;
            for (const auto& s : r.samples)
                if (s.distance >= from)
                {
                    x.push_back(s.distance / 1000);
                    yr.push_back(s.rssMB);
                    ym.push_back(s.mapMB);
                }
            std::printf(" | %6.2f MB/km RSS %6.2f map", slope(x, yr), slope(x, ym));
        }
        std::printf("\n%8s", "CPU s");
        for (const auto& r : rs) std::printf(" | %-28.2f", r.cpu);
        std::printf("\n(slope: least squares over the samples after %.0f m)\n", from);
    };
    std::printf("\n== Memory vs distance, %.1f km run (every 100 m) ==\n", shortM / 1000);
    std::vector<RunSpec> shortShown(specs.begin() + 2, specs.end());
    std::vector<RunResult> shortRes(results.begin() + 2, results.end());
    shortShown.insert(shortShown.begin(), specs[0]);
    shortRes.insert(shortRes.begin(), results[0]);
    printSeries(shortShown, shortRes, shortM, 100.0);
    std::printf(
        "\n== Memory vs distance, %.1f km run, keyframe every %.1f m (printed every %.0f "
        "m, sampled every 100 m) ==\n",
        longM / 1000, longSpecs[0].spacing, longM >= 5000 ? 1000.0 : 200.0);
    printSeries(longSpecs, longResults, longM, longM >= 5000 ? 1000.0 : 200.0);

    if (!csv.empty())
    {
        std::ofstream f(csv);
        if (!f) throw locus::Error(csv + ": cannot write");
        f << "run,map,distance_m,rss_mb,map_mb,points\n";
        auto dump =
            [&](const char* run, const std::vector<RunSpec>& ss, const std::vector<RunResult>& rs)
        {
            for (std::size_t i = 0; i < ss.size(); i++)
                for (const auto& s : rs[i].samples)
                    f << run << ',' << ss[i].label << ',' << s.distance << ',' << s.rssMB << ','
                      << s.mapMB << ',' << s.points << '\n';
        };
        dump("short", specs, results);
        dump("long", longSpecs, longResults);
        std::printf("\nsamples: %s\n", csv.c_str());
    }
}

/// Odometry with each map type on the real sequence with a reference trajectory (the issue's
/// "accuracy within 10 % of the best map" target): translation APE after aligning the first pose.
void runOdometry(const std::string& hallDir, const std::string& paramsPath)
{
    const auto ref = locus::readKittiPoses(hallDir + "/poses_kitti.txt");
    const auto times = locus::readTimesFile(hallDir + "/times.txt");
    const auto files = locus::listScanFiles(hallDir + "/scans", "bin");
    const std::size_t n = std::min({ref.size(), times.size(), files.size()});
    std::vector<PointCloud> scans(n);
    for (std::size_t i = 0; i < n; i++) locus::readKittiBin(files[i], scans[i]);
    std::printf("\n== Odometry (%s) on balm_os0_indoor, %zu scans, with each map type ==\n",
                paramsPath.c_str(), n);
    std::printf("%-16s %10s %10s %10s %10s %10s %9s\n", "map", "APE rmse m", "APE max m", "final m",
                "ms/scan", "map pts", "map MB");
    for (const char* type : {"double_buffered", "ikd_tree", "voxel_hash"})
    {
        const std::string text = inChild(
            [&]
            {
                locus::OdometryParams prm = locus::loadOdometryParams(paramsPath);
                prm.map.type = type;
                // map.refine_normals is a double_buffered option: the others run without it.
                if (prm.map.type != "double_buffered") prm.map.refineNormalsK = 0;
                locus::LidarOdometry odom(prm);
                double se = 0, mx = 0, last = 0, ms = 0;
                std::size_t posed = 0;
                for (std::size_t i = 0; i < n; i++)
                {
                    if (!odom.processBodyCloud(scans[i], times[i], Eigen::Vector3f::Zero()))
                        continue;
                    const Eigen::Vector3d e = odom.currentPose().T.translation() -
                                              (ref[0].inverse() * ref[i]).translation();
                    se += e.squaredNorm();
                    mx = std::max(mx, e.norm());
                    last = e.norm();
                    ms += odom.lastStats().msTotal;
                    posed++;
                }
                odom.localMap().sync();
                std::ostringstream o;
                o << std::sqrt(se / double(std::max<std::size_t>(1, posed))) << ' ' << mx << ' '
                  << last << ' ' << ms / double(std::max<std::size_t>(1, posed)) << ' '
                  << odom.localMap().size() << ' ' << double(odom.localMap().memoryBytes()) / 1e6
                  << ' ' << posed;
                return o.str();
            });
        std::istringstream in(text);
        double rmse, mx, last, ms, mb;
        std::size_t pts, posed;
        in >> rmse >> mx >> last >> ms >> pts >> mb >> posed;
        std::printf("%-16s %10.3f %10.3f %10.3f %10.1f %10zu %9.1f%s\n", type, rmse, mx, last, ms,
                    pts, mb, posed == n ? "" : "  (scans skipped)");
    }
}

int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd("locus-bench-maps: sliding-window local maps on a long replay", ' ', "0.1");
    TCLAP::ValueArg<std::string> dataArg(
        "", "data", "shared data folder (uses balm_os0_indoor/scans; synthetic corridor if absent)",
        false, "", "DIR", cmd);
    TCLAP::ValueArg<double> shortArg("", "short-km", "length of the Table II run", false, 1.0, "KM",
                                     cmd);
    TCLAP::ValueArg<double> longArg("", "long-km", "length of the memory run", false, 10.0, "KM",
                                    cmd);
    TCLAP::ValueArg<double> shortSpacingArg(
        "", "short-spacing", "keyframe spacing (m), Table II run", false, 2.0, "M", cmd);
    TCLAP::ValueArg<double> longSpacingArg("", "long-spacing", "keyframe spacing (m), long run",
                                           false, 10.0, "M", cmd);
    TCLAP::ValueArg<double> windowArg("", "window", "window half-size (m)", false, 50.0, "M", cmd);
    TCLAP::ValueArg<int> scansArg("", "scans", "real scans merged into the world", false, 20, "N",
                                  cmd);
    TCLAP::ValueArg<std::string> csvArg("", "csv", "write every 100 m sample (CSV)", false, "",
                                        "FILE", cmd);
    TCLAP::SwitchArg quickArg("", "quick", "0.3 km / 2 km (smoke run)", cmd);
    TCLAP::SwitchArg odomArg("", "odometry",
                             "also run the odometry with each map type on balm_os0_indoor", cmd);
    TCLAP::ValueArg<std::string> paramsArg("", "params", "odometry parameters for --odometry",
                                           false, LOCUS_BENCH_DEFAULT_PARAMS, "P.yaml", cmd);
    TCLAP::SwitchArg latencyArg(
        "", "latency-only", "only the latency sections (double-buffered k-NN, ikd-tree updates)",
        cmd);
    locus::OneLineErrorOutput out("locus-bench-maps --quick --csv maps.csv");
    cmd.setOutput(&out);
    if (!cmd.parse(argc, argv)) return out.failed ? 1 : 0;

    const auto t0 = Clock::now();
    double shortM = 1000 * shortArg.getValue(), longM = 1000 * longArg.getValue();
    if (quickArg.getValue())
    {
        shortM = 300;
        longM = 2000;
    }
    const double window = windowArg.getValue();
    if (!(shortM > 0) || !(longM > 0)) throw locus::Error("--short-km/--long-km: must be > 0");
    if (!(window > 1)) throw locus::Error("--window: must be > 1 m");
    if (!(shortSpacingArg.getValue() > 0.1) || !(longSpacingArg.getValue() > 0.1))
        throw locus::Error("--short-spacing/--long-spacing: must be > 0.1 m");
    if (scansArg.getValue() < 1 || scansArg.getValue() > 80)
        throw locus::Error("--scans: must be in [1, 80]");

    std::string data = dataArg.getValue();
    if (data.empty())
    {
        const char* env = std::getenv("LOCUS_DATA_DIR");
        data = env && *env ? env : LOCUS_BENCH_DEFAULT_DATA;
    }
    const std::string hallDir = data + "/balm_os0_indoor";
    World world;
    if (std::filesystem::exists(hallDir + "/poses_kitti.txt"))
        world = realWorld(hallDir, scansArg.getValue());
    else
    {
        if (dataArg.isSet()) throw locus::Error("--data: no balm_os0_indoor in " + data);
        world = syntheticWorld();
    }
    std::printf(
        "world: %s; one %.0f m tile of %zu points (5 cm voxels, PCA normals), "
        "repeated along x\n",
        world.source.c_str(), world.tile, world.hall.size());
    std::printf("scans: 3000 points drawn from the world within 50 m of the robot, 1 cm noise\n");
    std::printf(
        "path: S-curve through the tiles (amplitude 8 m, period 1.5 km); window +-%.0f m, "
        "re-centre %.0f m\n",
        window, window / 2);

    if (!latencyArg.getValue())
        runTableAndLong(world, shortM, longM, window, shortSpacingArg.getValue(),
                        longSpacingArg.getValue(), csvArg.getValue());

    // ---- Double-buffered latency while rebuilding ----
    const LatencyResult lat = deserializeLatency(inChild(
        [&] { return serialize(runLatency(world, mapParams("double_buffered", 0.1, window))); }));
    std::vector<double> wallOv, cpuOv;
    for (std::size_t i = 0; i < lat.wallMs.size(); i++)
        if (lat.overlapped[i])
        {
            wallOv.push_back(lat.wallMs[i]);
            cpuOv.push_back(lat.cpuMs[i]);
        }
    std::printf(
        "\n== double_buffered (leaf 0.1, real-time mode): k-NN batches (one query per scan point "
        "inside the window, k = 5) while the background rebuild runs ==\n");
    std::printf(
        "batches: %zu (%zu overlapped a rebuild), rebuilds: %zu; context switches of the "
        "searching thread: %zu voluntary (a wait on a lock would be one), %zu involuntary "
        "(preemption)\n",
        lat.wallMs.size(), wallOv.size(), lat.rebuilds, lat.voluntary, lat.involuntary);
    auto line = [](const char* what, const std::vector<double>& v)
    {
        const double med = locus::percentile(v, 0.5), p99 = locus::percentile(v, 0.99);
        std::printf("%-34s median %7.2f ms  p99 %7.2f ms  p99/median %.2f\n", what, med, p99,
                    med > 0 ? p99 / med : 0.0);
    };
    line("wall, all batches", lat.wallMs);
    line("wall, batches overlapping a rebuild", wallOv);
    line("thread CPU, overlapping a rebuild", cpuOv);
    std::printf(
        "(wall includes preemption by other processes on a shared machine; thread CPU is "
        "the search work itself)\n");

    // ---- ikd_tree: rebuilds on the calling thread vs the worker ----
    {
        const double ikdM = quickArg.getValue() ? 300.0 : 1000.0;
        std::printf(
            "\n== ikd_tree (leaf 0.1): the calling thread's time per keyframe (updateRobotPosition "
            "+ insert of one 3000-point scan, keyframe every 2 m, %.1f km), rebuilds of subtrees "
            ">= N live points on a worker (N = 0: all on the calling thread) ==\n",
            ikdM / 1000);
        std::printf("%-10s %9s %9s %9s %9s %9s %9s %8s %8s %8s %9s  %s\n", "N", "wall med",
                    "wall p99", "wall max", "cpu med", "cpu p99", "cpu max", "proc s", "rebuilds",
                    "on wrkr", "points", "k-NN checksum of the final map");
        for (const int n : {0, 1500, 0, 1500})  // twice, interleaved: timings are noisy here
        {
            LocalMapParams p = mapParams("ikd_tree", 0.1, window);
            p.ikdBackgroundRebuildSize = n;
            const IkdLatencyResult r =
                deserializeIkd(inChild([&] { return serialize(runIkdLatency(world, p, ikdM)); }));
            const auto pc = [](const std::vector<double>& v, double q)
            { return locus::percentile(v, q); };
            std::printf("%-10d %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f %8.2f %8zu %8zu %9zu  %.9g\n", n,
                        pc(r.wallMs, 0.5), pc(r.wallMs, 0.99), pc(r.wallMs, 1.0), pc(r.cpuMs, 0.5),
                        pc(r.cpuMs, 0.99), pc(r.cpuMs, 1.0), r.processCpuS, r.rebuilds,
                        r.background, r.points, r.knnChecksum);
        }
        std::printf(
            "(ms; cpu: the calling thread's CPU time; proc s: the whole process's CPU incl. the "
            "worker; the same live set gives the same checksum)\n");
    }

    if (odomArg.getValue())
    {
        if (!std::filesystem::exists(hallDir + "/poses_kitti.txt"))
            throw locus::Error("--odometry: needs " + hallDir);
        runOdometry(hallDir, paramsArg.getValue());
    }
    std::printf("\ntotal wall time %.1f s\n", locus::msSince(t0) / 1e3);
    return 0;
}
}  // namespace

int main(int argc, char** argv)
{
    return locus::runApp(argc, argv, run);
}
