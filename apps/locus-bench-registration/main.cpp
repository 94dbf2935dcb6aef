// locus-bench-registration: our GICP-from-normals, classic GICP and point-to-plane against PCL's
// and Open3D's generalized ICP on real scan pairs, in one run (issue "Performance").
//   locus-bench-registration [--data DIR] [--reps 15] [--threads 1,2] [--points 4000]
//                            [--max-distance 1.0] [--max-iterations 30] [--params P.yaml]
// Every method gets the same points (each cloud voxelized once by our adaptive voxel filter to
// about --points points), the same initial guess (identity), the same maximum correspondence
// distance and outer-iteration limit; everything else is each library's default. Repetitions are
// interleaved (rep r runs every method once) so that load changes on a shared machine hit all
// methods alike. Printed per pair: median wall ms, median process-CPU ms, error against the
// reference, and the speed-ups of our GICP-from-normals (peer median / ours median).
// PCL and Open3D rows exist only when the program was configured with them
// (-DLOCUS_BENCH_PEERS=ON and the Debian packages installed).
// Bad input: one line "error: ..." on stderr, exit 1.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/ScanReaders.h>
#include <locus/io/SequenceFiles.h>
#include <locus/odometry/LidarOdometry.h>
#include <locus/preprocess/AdaptiveVoxelFilter.h>
#include <locus/preprocess/NormalEstimator.h>
#include <locus/registration/Registration.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/system/datetime.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "BenchCommon.h"
#include "RegistrationMethod.h"

#ifndef LOCUS_BENCH_DEFAULT_DATA
#define LOCUS_BENCH_DEFAULT_DATA ""
#endif

namespace
{
using namespace locus::bench;
using locus::PointCloud;

struct Pair
{
    std::string name, sensor, referenceFrom;
    PointCloud source, target;  // voxelized, with normals
    std::size_t rawSource = 0, rawTarget = 0;
    Eigen::Isometry3d reference = Eigen::Isometry3d::Identity();  // T_target_source
};

Eigen::Isometry3d readMatrix4(const std::string& path)
{
    std::ifstream f(path);
    if (!f) throw locus::Error(path + ": cannot open");
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            if (!(f >> M(r, c))) throw locus::Error(path + ": expected 16 numbers (4x4 matrix)");
    if (!M.allFinite() || (M.topLeftCorner<3, 3>().transpose() * M.topLeftCorner<3, 3>() -
                           Eigen::Matrix3d::Identity())
                                  .norm() > 1e-3)
        throw locus::Error(path + ": not a rigid transform");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(M.topLeftCorner<3, 3>()).normalized().toRotationMatrix();
    T.translation() = M.topRightCorner<3, 1>();
    return T;
}

/// Our voxel filter to about nDesired points (a fresh controller, refined within the scan),
/// then PCA normals (k = 20, viewpoint = sensor origin): the pipeline's steps 4-5.
PointCloud prepare(const PointCloud& raw, int nDesired, int k)
{
    locus::AdaptiveVoxelFilterParams vp;
    vp.n_desired = nDesired;
    vp.max_passes = 6;
    vp.tolerance = 0.05;
    locus::AdaptiveVoxelFilter vf(vp);
    PointCloud out;
    vf.filter(raw, out);
    out.intensity.clear();
    out.time.clear();
    locus::NormalEstimator ne(locus::NormalEstimatorParams{k, 0.0, 1, false});
    ne.compute(out, Eigen::Vector3f::Zero());
    return out;
}

/// Reference poses of consecutive scans: our LidarOdometry over the first scans of the folder
/// (scan-to-scan + scan-to-submap, full pipeline), T_world_scan per scan.
std::vector<Eigen::Isometry3d> odometryPoses(const std::vector<std::string>& files,
                                             const locus::OdometryParams& params, std::size_t count)
{
    locus::LidarOdometry odom(params);
    std::vector<Eigen::Isometry3d> poses;
    PointCloud c;
    for (std::size_t i = 0; i < count && i < files.size(); i++)
    {
        locus::readCloud(files[i], "pcd", c);
        auto obs = mrpt::obs::CObservationPointCloud::Create();
        obs->pointcloud = locus::toPointsMap(c);
        obs->sensorLabel = "lidar";
        obs->timestamp = mrpt::Clock::fromDouble(1.0e9 + 0.1 * double(i));
        if (!odom.process(obs))
            throw locus::Error(files[i] + ": the reference odometry skipped this scan (" +
                               odom.lastStats().skipReason + ")");
        poses.push_back(odom.currentPose().T);
    }
    return poses;
}

struct Timing
{
    std::vector<double> wallMs, cpuMs;
    MethodRun last;
};

struct Row
{
    std::string label;
    int threads = 1;
    double wall = 0, cpu = 0, wallP90 = 0;
    PoseError err;
    int iterations = -1, converged = -1;
};

std::string methodLabel(const RegistrationMethod& m)
{
    return m.family() + " " + m.variant();
}

/// Runs every method `reps` times, interleaved, after one untimed warm-up each.
std::vector<Timing> timeMethods(std::vector<std::unique_ptr<RegistrationMethod>>& methods, int reps)
{
    std::vector<Timing> t(methods.size());
    for (auto& m : methods) m->run();
    for (int r = 0; r < reps; r++)
        for (std::size_t i = 0; i < methods.size(); i++)
        {
            const double c0 = processCpuMs();
            const auto w0 = Clock::now();
            t[i].last = methods[i]->run();
            const auto w1 = Clock::now();
            const double c1 = processCpuMs();
            t[i].wallMs.push_back(msBetween(w0, w1));
            t[i].cpuMs.push_back(c1 - c0);
        }
    return t;
}

const Row* findRow(const std::vector<Row>& rows, const std::string& label, int threads)
{
    for (const Row& r : rows)
        if (r.label == label && r.threads == threads) return &r;
    return nullptr;
}

/// One comparison of our GICP-from-normals with a peer row, across all pairs.
struct Comparison
{
    std::string title;
    std::string ours, peer;
    int oursThreads, peerThreads;
    double target;  // required speed-up (0: information only)
};

/// The speed-up table of our GICP from normals against each comparison row, on wall time (all
/// thread counts) or on process CPU time (single-threaded comparisons only: robust to the load of
/// a shared machine, since a preempted process accrues no CPU time).
void printSpeedups(const std::vector<Pair>& pairs, std::map<std::string, std::vector<Row>>& rowsOf,
                   const std::vector<Comparison>& cmp, bool cpu)
{
    std::printf(
        "\n== speed-up of our GICP from normals = peer median / ours median (%s; same run); "
        "error rule: ours <= peer + 0.005 m and + 0.05 deg\n",
        cpu ? "process CPU ms, 1-thread rows only" : "wall ms");
    std::printf("%-36s %4s", "comparison", "thr");
    for (const Pair& p : pairs) std::printf(" %13s", p.name.c_str());
    std::printf(" %8s %7s %s\n", "geomean", "target", "verdict");
    for (const Comparison& c : cmp)
    {
        if (cpu && (c.oursThreads != 1 || c.peerThreads != 1)) continue;
        std::printf("%-36s %4s", c.title.c_str(),
                    (std::to_string(c.oursThreads) + "/" + std::to_string(c.peerThreads)).c_str());
        double logSum = 0;
        int n = 0, slow = 0, worse = 0;
        for (const Pair& p : pairs)
        {
            const Row* a = findRow(rowsOf[p.name], c.ours, c.oursThreads);
            const Row* b = findRow(rowsOf[p.name], c.peer, c.peerThreads);
            const double ta = a ? (cpu ? a->cpu : a->wall) : 0;
            if (!a || !b || ta <= 0)
            {
                std::printf(" %13s", "-");
                continue;
            }
            const double sp = (cpu ? b->cpu : b->wall) / ta;
            const bool accurate = a->err.translation <= b->err.translation + 0.005 &&
                                  a->err.rotationDeg <= b->err.rotationDeg + 0.05;
            char cell[32];
            std::snprintf(cell, sizeof(cell), "%.2fx%s", sp, accurate ? "" : "*");
            std::printf(" %13s", cell);
            logSum += std::log(sp);
            n++;
            if (c.target > 0 && sp < c.target) slow++;
            if (!accurate) worse++;
        }
        std::printf(" %7.2fx", n ? std::exp(logSum / n) : 0.0);
        if (c.target <= 0 || n == 0)
        {
            std::printf(" %7s %s\n", "-", n ? "info" : "n/a");
            continue;
        }
        std::string verdict = slow == 0 ? "speed PASS"
                                        : "speed FAIL on " + std::to_string(slow) + "/" +
                                              std::to_string(n) + " pairs";
        if (worse) verdict += ", error worse on " + std::to_string(worse) + "/" + std::to_string(n);
        std::printf(" %6.2fx %s\n", c.target, verdict.c_str());
    }
    std::printf("(* = ours has a larger error than the peer on that pair, beyond the rule)\n");
}

int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd(
        "locus-bench-registration: our GICP variants vs PCL / Open3D GICP on real scan pairs", ' ',
        "0.1");
    TCLAP::ValueArg<std::string> dataArg("", "data", "shared data folder (default: LOCUS_DATA_DIR)",
                                         false, "", "DIR", cmd);
    TCLAP::ValueArg<int> repsArg("", "reps", "timed repetitions per method (median)", false, 15,
                                 "N", cmd);
    TCLAP::ValueArg<std::string> threadsArg("", "threads", "thread counts", false, "1,2", "LIST",
                                            cmd);
    TCLAP::ValueArg<int> pointsArg("", "points", "voxelize each cloud to about this many points",
                                   false, 4000, "N", cmd);
    TCLAP::ValueArg<double> distArg("", "max-distance", "max correspondence distance (m)", false,
                                    1.0, "M", cmd);
    TCLAP::ValueArg<int> iterArg("", "max-iterations", "outer iteration limit of every method",
                                 false, 30, "N", cmd);
    TCLAP::ValueArg<double> epsArg("", "ours-epsilon",
                                   "our transformation epsilon (0: RegistrationParams default)",
                                   false, 0, "E", cmd);
    TCLAP::ValueArg<int> solverArg("", "ours-solver-iterations",
                                   "our LM iterations per outer one (0: default)", false, 0, "N",
                                   cmd);
    TCLAP::ValueArg<std::string> paramsArg(
        "", "params", "odometry params (YAML) for the reference of consecutive scans", false, "",
        "P.yaml", cmd);
    locus::OneLineErrorOutput out("locus-bench-registration --reps 15 --threads 1");
    cmd.setOutput(&out);
    if (!cmd.parse(argc, argv)) return out.failed ? 1 : 0;

    const std::string data = resolveDataDir(dataArg.getValue(), LOCUS_BENCH_DEFAULT_DATA);
    const int reps = repsArg.getValue();
    if (reps < 1 || reps > 1000) throw locus::Error("--reps: must be in [1, 1000]");
    const std::vector<int> threadCounts = parseIntList(threadsArg.getValue(), "--threads");
    for (int t : threadCounts)
        if (t > 64) throw locus::Error("--threads: must be in [1, 64]");
    if (pointsArg.getValue() < 100) throw locus::Error("--points: must be >= 100");
    SharedLimits lim;
    lim.maxCorrespondenceDistance = distArg.getValue();
    lim.maxIterations = iterArg.getValue();
    if (!(lim.maxCorrespondenceDistance > 0)) throw locus::Error("--max-distance: must be > 0");
    if (lim.maxIterations < 1) throw locus::Error("--max-iterations: must be >= 1");
    const locus::OdometryParams odoParams = paramsArg.isSet()
                                                ? locus::loadOdometryParams(paramsArg.getValue())
                                                : locus::OdometryParams::defaults();
    const int nPts = pointsArg.getValue();

    // ---- the pairs -------------------------------------------------------------------------
    std::vector<Pair> pairs;
    pairs.reserve(8);  // addPair returns a pointer into it
    auto addPair = [&](const std::string& name, const std::string& sensor, const std::string& src,
                       const std::string& tgt, const std::string& fmt)
    {
        Pair p;
        p.name = name;
        p.sensor = sensor;
        const PointCloud rs = locus::readCloud(src, fmt), rt = locus::readCloud(tgt, fmt);
        p.rawSource = rs.size();
        p.rawTarget = rt.size();
        p.source = prepare(rs, nPts, lim.neighbours);
        p.target = prepare(rt, nPts, lim.neighbours);
        pairs.push_back(std::move(p));
        return &pairs.back();
    };
    const std::string rp = data + "/registration_pairs";
    Pair* sg = addPair("small_gicp", "HDL-32E", rp + "/small_gicp/source.ply",
                       rp + "/small_gicp/target.ply", "ply");
    sg->reference = readMatrix4(rp + "/small_gicp/T_target_source.txt");
    sg->referenceFrom = "small_gicp T_target_source.txt";
    Pair* fg = addPair("fast_gicp", "HDL-32E", rp + "/fast_gicp/251371071.pcd",
                       rp + "/fast_gicp/251370668.pcd", "pcd");
    fg->reference = readMatrix4(rp + "/fast_gicp/relative.txt");
    fg->referenceFrom = "fast_gicp relative.txt";
    const PoseError refGap = poseError(sg->reference, fg->reference);

    const std::string ud = data + "/udacity_kitti_raw_hdl64/data_1";
    const auto files = locus::listScanFiles(ud, "pcd");
    const std::vector<std::size_t> firsts = {0, 5, 10};
    const auto odo = odometryPoses(files, odoParams, firsts.back() + 2);
    for (std::size_t i : firsts)
    {
        // Source = scan i+1 registered into target = scan i: T_target_source = T_i^-1 T_i+1.
        Pair* p = addPair("udacity " + std::to_string(i) + "-" + std::to_string(i + 1), "HDL-64E",
                          files.at(i + 1), files.at(i), "pcd");
        p->reference = odo.at(i).inverse() * odo.at(i + 1);
        p->referenceFrom = "LidarOdometry (scan-to-submap), " +
                           std::string(paramsArg.isSet() ? paramsArg.getValue() : "defaults()");
    }

    std::printf(
        "locus-bench-registration: %d reps (interleaved, median), max distance %.2f m, "
        "max %d outer iterations, k = %d, guess = identity\n",
        reps, lim.maxCorrespondenceDistance, lim.maxIterations, lim.neighbours);
    const locus::RegistrationParams defaults;
    std::printf(
        "ours: RegistrationParams defaults (transformation epsilon %.0e, %d LM iterations "
        "per outer one, covariance eps %.0e) unless overridden: epsilon %s, LM %s\n",
        defaults.transformationEpsilon, defaults.solverIterations, defaults.covarianceEpsilon,
        epsArg.getValue() > 0 ? std::to_string(epsArg.getValue()).c_str() : "default",
        solverArg.getValue() > 0 ? std::to_string(solverArg.getValue()).c_str() : "default");
#ifdef LOCUS_BENCH_HAVE_PCL
    std::printf(
        "pcl: GeneralizedIterativeClosestPoint<PointXYZ> (PCL %s), defaults + shared "
        "limits, 1 thread (no thread option)\n",
        LOCUS_BENCH_PCL_VERSION);
#else
    std::printf("pcl: not built (configure with -DLOCUS_BENCH_PEERS=ON and libpcl-dev)\n");
#endif
#ifdef LOCUS_BENCH_HAVE_OPEN3D
    const char* waitPolicy = std::getenv("OMP_WAIT_POLICY");
    std::printf(
        "open3d: RegistrationGeneralizedICP (Open3D %s), defaults + shared limits, "
        "OpenMP threads, OMP_WAIT_POLICY=%s (spinning OpenMP workers would also steal the "
        "CPU of the methods timed after Open3D on a loaded machine)\n",
        LOCUS_BENCH_OPEN3D_VERSION, waitPolicy ? waitPolicy : "unset (libgomp default)");
#else
    std::printf("open3d: not built (configure with -DLOCUS_BENCH_PEERS=ON and libopen3d-dev)\n");
#endif
    std::printf(
        "timed per run: everything a registration from scratch costs with that method "
        "(target k-d tree; classic GICP: k-NN covariances of both clouds; PCL: its trees "
        "and covariances; Open3D 'own normals': its 20-NN normals of both clouds). "
        "'normal_gicp' uses the per-scan normals the pipeline computes anyway; "
        "'normal_gicp +normals' adds computing them for both clouds.\n");

    std::printf(
        "reference check: small_gicp and fast_gicp give two references for the same "
        "HDL-32E pair; they differ by %.4f m, %.3f deg (the references' own uncertainty)\n",
        refGap.translation, refGap.rotationDeg);
    // Self-consistency of the odometry reference: a long, tightly converged GICP from normals.
    for (const Pair& p : pairs)
    {
        if (p.name.rfind("udacity", 0) != 0) continue;
        locus::CloudTarget tgt(p.target);
        locus::RegistrationParams hp;
        hp.maxCorrespondenceDistance = lim.maxCorrespondenceDistance;
        hp.maxIterations = 200;
        hp.transformationEpsilon = 1e-7;
        locus::Registration reg(1);
        const auto r = reg.align(p.source, tgt, Eigen::Isometry3d::Identity(), hp);
        const PoseError e = poseError(r.T, p.reference);
        std::printf(
            "reference check %s: 200-iteration GICP-from-normals vs odometry reference: "
            "%.4f m, %.3f deg\n",
            p.name.c_str(), e.translation, e.rotationDeg);
    }

    // ---- timing -------------------------------------------------------------------------------
    std::map<std::string, std::vector<Row>> rowsOf;
    for (const Pair& p : pairs)
    {
        PairInput in{&p.source, &p.target, Eigen::Isometry3d::Identity()};
        const double load0 = loadAverage1();
        std::vector<Row> rows;
        for (int th : threadCounts)
        {
            std::vector<std::unique_ptr<RegistrationMethod>> methods;
            for (OursVariant v : {OursVariant::NormalGicp, OursVariant::NormalGicpWithNormals,
                                  OursVariant::ClassicGicp, OursVariant::PointToPlane})
                methods.push_back(
                    makeOurs(v, in, lim, th, epsArg.getValue(), solverArg.getValue()));
#ifdef LOCUS_BENCH_HAVE_PCL
            if (th == 1)
            {
                methods.push_back(makePclGicp(in, lim));
                methods.push_back(makePclGicp(in, lim, true));
            }
#endif
#ifdef LOCUS_BENCH_HAVE_OPEN3D
            methods.push_back(makeOpen3dGicp(in, lim, th, false));
            methods.push_back(makeOpen3dGicp(in, lim, th, true));
#endif
            const auto timings = timeMethods(methods, reps);
            for (std::size_t i = 0; i < methods.size(); i++)
            {
                Row r;
                r.label = methodLabel(*methods[i]);
                r.threads = methods[i]->threads();
                r.wall = median(timings[i].wallMs);
                r.wallP90 = percentile(timings[i].wallMs, 0.9);
                r.cpu = median(timings[i].cpuMs);
                r.err = poseError(timings[i].last.T, p.reference);
                r.iterations = timings[i].last.iterations;
                r.converged = timings[i].last.converged;
                rows.push_back(r);
            }
        }
        const double load1 = loadAverage1();
        std::printf(
            "\n== %s (%s): source %zu -> %zu pts, target %zu -> %zu pts; reference: %s; "
            "load avg (1 min) %.2f -> %.2f on %u cores\n",
            p.name.c_str(), p.sensor.c_str(), p.rawSource, p.source.size(), p.rawTarget,
            p.target.size(), p.referenceFrom.c_str(), load0, load1,
            std::thread::hardware_concurrency());
        std::printf("%-30s %3s %10s %10s %10s %10s %9s %5s %5s\n", "method", "thr", "median ms",
                    "p90 ms", "cpu ms", "err t (m)", "err (deg)", "iter", "conv");
        for (const Row& r : rows)
            std::printf("%-30s %3d %10.2f %10.2f %10.2f %10.4f %9.3f %5s %5s\n", r.label.c_str(),
                        r.threads, r.wall, r.wallP90, r.cpu, r.err.translation, r.err.rotationDeg,
                        r.iterations >= 0 ? std::to_string(r.iterations).c_str() : "-",
                        r.converged < 0 ? "-" : (r.converged ? "yes" : "no"));
        rowsOf[p.name] = rows;
    }

    // ---- summary: speed-ups of our GICP from normals ------------------------------------------
    const std::string ours = "ours normal_gicp", oursN = "ours normal_gicp +normals";
    std::vector<Comparison> cmp;
    for (int th : threadCounts)
    {
        cmp.push_back({"vs ours classic gicp", ours, "ours gicp (k-NN covs)", th, th, 1.15});
        cmp.push_back({"vs ours point_to_plane", ours, "ours point_to_plane", th, th, 0});
#ifdef LOCUS_BENCH_HAVE_PCL
        cmp.push_back({"vs pcl gicp (1 thr)", ours, "pcl gicp", th, 1, th == 1 ? 3.0 : 0});
        cmp.push_back(
            {"(+normals) vs pcl gicp (1 thr)", oursN, "pcl gicp", th, 1, th == 1 ? 3.0 : 0});
        // PCL's default epsilons stop it after 2-5 iterations; run to its minimum it lands where
        // ours does (info: the error of the same cost, not a speed target)
        if (th == 1) cmp.push_back({"vs pcl gicp converged", ours, "pcl gicp converged", 1, 1, 0});
#endif
#ifdef LOCUS_BENCH_HAVE_OPEN3D
        cmp.push_back(
            {"vs open3d gicp (own normals)", ours, "open3d gicp (own normals)", th, th, 1.5});
        cmp.push_back({"(+normals) vs open3d (own normals)", oursN, "open3d gicp (own normals)", th,
                       th, 1.5});
        cmp.push_back(
            {"vs open3d gicp (our normals)", ours, "open3d gicp (our normals)", th, th, 1.5});
#endif
    }
    printSpeedups(pairs, rowsOf, cmp, false);
    printSpeedups(pairs, rowsOf, cmp, true);
    std::printf("ratio ours/peer = 1 / speed-up. load avg (1 min) at the end: %.2f\n",
                loadAverage1());
    return 0;
}
}  // namespace

int main(int argc, char** argv)
{
    return locus::runApp(argc, argv, run);
}
