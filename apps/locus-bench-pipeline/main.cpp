// locus-bench-pipeline: the LOCUS 2.0 latency budget of locus::LidarOdometry on real sequences
// (issue "Performance"), like the paper's Fig. 6.
//   locus-bench-pipeline [--data DIR] [--params P.yaml] [--threads 1,2]
//                        [--n-desired 1000,2000,3000,5000,10000] [--datasets udacity,balm]
//                        [--loops 1] [--csv FILE] [--no-voxel-check]
// For every dataset x thread count x N_desired: the whole sequence through LidarOdometry::process
// (scans preloaded as CObservationPointCloud, so no disk I/O is timed), the per-scan stats
// (preprocessing, scan-to-scan, scan-to-submap, map update, total: median and p99), and, in a
// separate pass with the same parameters, the split of preprocessing into voxel filter and
// normals (ObservationProcessor timings; ScanStats has one preprocessing time). Then: thread
// scaling, the N_desired curve (ms per scan and APE on balm_os0_indoor against its reference,
// aligned at the origin), the latency targets, and the adaptive voxel filter's count check on
// every shared dataset folder. Bad input: one line "error: ..." on stderr, exit 1.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>
#include <locus/eval/Evaluate.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/ScanReaders.h>
#include <locus/io/SequenceFiles.h>
#include <locus/odometry/LidarOdometry.h>
#include <locus/preprocess/ObservationProcessor.h>
#include <locus/preprocess/RangeFilter.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/system/datetime.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "BenchCommon.h"

#ifndef LOCUS_BENCH_DEFAULT_DATA
#define LOCUS_BENCH_DEFAULT_DATA ""
#endif

namespace
{
using namespace locus::bench;
using locus::PointCloud;

/// A preloaded sequence: clouds (sensor = body frame), their observations and stamps.
struct Sequence
{
    std::string name, sensor, dir, format;
    std::vector<PointCloud> clouds;
    std::vector<mrpt::obs::CObservation::Ptr> obs;
    std::vector<double> stamps;
    locus::Trajectory groundTruth;  // empty: none
};

Sequence loadSequence(const std::string& name, const std::string& sensor, const std::string& dir,
                      const std::string& format, const std::string& timesFile,
                      const std::string& gtFile)
{
    Sequence s;
    s.name = name;
    s.sensor = sensor;
    s.dir = dir;
    s.format = format;
    const auto files = locus::listScanFiles(dir, format);
    if (!timesFile.empty()) s.stamps = locus::readTimesFile(timesFile);
    if (!s.stamps.empty() && s.stamps.size() < files.size())
        throw locus::Error(timesFile + ": " + std::to_string(s.stamps.size()) + " times for " +
                           std::to_string(files.size()) + " scans");
    if (s.stamps.empty())
        for (std::size_t i = 0; i < files.size(); i++) s.stamps.push_back(1.0e9 + 0.1 * double(i));
    s.stamps.resize(files.size());  // 10 Hz when the folder has no times file
    for (std::size_t i = 0; i < files.size(); i++)
    {
        s.clouds.push_back(locus::readCloud(files[i], format));
        auto o = mrpt::obs::CObservationPointCloud::Create();
        o->pointcloud = locus::toPointsMap(s.clouds.back());
        o->sensorLabel = "lidar";
        o->timestamp = mrpt::Clock::fromDouble(s.stamps[i]);
        s.obs.push_back(o);
    }
    if (!gtFile.empty()) s.groundTruth = locus::readTum(gtFile);
    return s;
}

/// Per-scan numbers of one run.
struct ScanRow
{
    locus::ScanStats st;
    double msVoxel = 0, msNormals = 0, msRange = 0;  // from the separate preprocessing pass
    double cpuMs = 0;        // process CPU time of LidarOdometry::process (all threads)
    double minorFaults = 0;  // process minor page faults during process() (all threads)
};

/// Per-scan minimum of every time over the loops (load on a shared machine only adds time; our
/// own slow scans repeat in every loop since the pipeline is deterministic).
std::vector<ScanRow> minOverLoops(const std::vector<std::vector<ScanRow>>& loops)
{
    std::vector<ScanRow> out = loops.front();
    for (std::size_t l = 1; l < loops.size(); l++)
        for (std::size_t i = 0; i < out.size() && i < loops[l].size(); i++)
        {
            ScanRow& a = out[i];
            const ScanRow& b = loops[l][i];
            a.msVoxel = std::min(a.msVoxel, b.msVoxel);
            a.msNormals = std::min(a.msNormals, b.msNormals);
            a.msRange = std::min(a.msRange, b.msRange);
            a.cpuMs = std::min(a.cpuMs, b.cpuMs);
            a.minorFaults = b.minorFaults;  // the last loop's: the allocator's steady state
            a.st.msPreprocess = std::min(a.st.msPreprocess, b.st.msPreprocess);
            a.st.msScanToScan = std::min(a.st.msScanToScan, b.st.msScanToScan);
            a.st.msScanToMap = std::min(a.st.msScanToMap, b.st.msScanToMap);
            a.st.msMapUpdate = std::min(a.st.msMapUpdate, b.st.msMapUpdate);
            a.st.msTotal = std::min(a.st.msTotal, b.st.msTotal);
        }
    return out;
}

struct RunResult
{
    const Sequence* seq = nullptr;
    std::string dataset;
    int threads = 1, nDesired = 0, loops = 1;
    std::vector<std::vector<ScanRow>> loopRows;  // per loop, per scan
    std::vector<ScanRow> scans;                  // per scan, minimum over the loops
    locus::Trajectory trajectory;                // the first loop
    double loadBefore = 0, loadAfter = 0, wallS = 0, cpuS = 0;
    bool haveApe = false;
    locus::EvalResult ape;
};

locus::OdometryParams withSettings(locus::OdometryParams p, int threads, int nDesired)
{
    p.threads = threads;
    p.preprocess.normals.threads = threads;
    p.preprocess.voxel.threads = threads;
    p.preprocess.voxel.n_desired = nDesired;
    p.validate();
    return p;
}

/// One more loop of `seq` with the run's settings: its per-scan rows are appended to r.loopRows.
void runLoop(const locus::OdometryParams& base, bool splitPass, RunResult& r)
{
    const Sequence& seq = *r.seq;
    const locus::OdometryParams p = withSettings(base, r.threads, r.nDesired);
    const bool first = r.loopRows.empty();
    if (first) r.loadBefore = loadAverage1();
    const double cpu0 = processCpuMs();
    const auto w0 = Clock::now();
    {
        locus::LidarOdometry odom(p);
        std::vector<ScanRow>& rows = r.loopRows.emplace_back();
        for (std::size_t i = 0; i < seq.obs.size(); i++)
        {
            const double c0 = processCpuMs();
            const long f0 = locus::processMinorFaults();
            const bool posed = odom.process(seq.obs[i]);
            ScanRow row;
            row.cpuMs = processCpuMs() - c0;
            row.minorFaults = double(locus::processMinorFaults() - f0);
            row.st = odom.lastStats();
            rows.push_back(row);
            if (posed && first) r.trajectory.push_back(odom.currentPose());
        }
        // The split of preprocessing (same parameters, same scans, separate pass).
        if (splitPass)
        {
            locus::RangeFilter range(p.preprocess.range);
            locus::ObservationProcessor pre(p.preprocess);
            PointCloud work, out;
            for (std::size_t i = 0; i < seq.clouds.size(); i++)
            {
                work = seq.clouds[i];
                const auto t0 = Clock::now();
                range.filter(work);
                const auto t1 = Clock::now();
                pre.processBodyCloud(work, Eigen::Vector3f::Zero(), out);
                ScanRow& row = rows[i];
                row.msRange = msBetween(t0, t1);
                row.msVoxel = pre.lastStats().t_voxel_ms;
                row.msNormals = pre.lastStats().t_normals_ms;
            }
        }
    }
    r.wallS += msBetween(w0, Clock::now()) / 1e3;
    r.cpuS += (processCpuMs() - cpu0) / 1e3;
    r.loadAfter = loadAverage1();
}

/// After the last loop: per-scan minimum over the loops and APE of the first loop's trajectory.
void finishRun(RunResult& r)
{
    const Sequence& seq = *r.seq;
    r.loops = int(r.loopRows.size());
    r.scans = minOverLoops(r.loopRows);
    if (!seq.groundTruth.empty())
    {
        locus::EvalOptions opt;
        opt.alignment = locus::Alignment::Origin;
        r.ape = locus::evaluate(seq.groundTruth, r.trajectory, opt);
        r.haveApe = true;
    }
}

/// Median and p99 of one per-scan quantity; registration stages only over scans that ran them.
struct Stat
{
    double med = 0, p99 = 0, mean = 0;
};
Stat statOf(const RunResult& r, double (*get)(const ScanRow&), bool registrationOnly)
{
    std::vector<double> v;
    for (const ScanRow& s : r.scans)
    {
        if (s.st.skipped) continue;
        if (registrationOnly && s.st.msScanToScan <= 0 && s.st.msScanToMap <= 0) continue;
        v.push_back(get(s));
    }
    return {median(v), percentile(v, 0.99), mean(v)};
}

double pointsOf(const ScanRow& s)
{
    return double(s.st.pointsFiltered);
}
double totalOf(const ScanRow& s)
{
    return s.st.msTotal;
}
double cpuOf(const ScanRow& s)
{
    return s.cpuMs;
}

std::string cell(const Stat& s)
{
    char b[32];
    std::snprintf(b, sizeof(b), "%.2f/%.2f", s.med, s.p99);
    return b;
}

bool sameTrajectory(const locus::Trajectory& a, const locus::Trajectory& b)
{
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); i++)
        if (a[i].t != b[i].t || !(a[i].T.matrix().array() == b[i].T.matrix().array()).all())
            return false;
    return true;
}

/// One folder of the voxel-count check.
struct CheckFolder
{
    std::string name, dir, format;
};

/// Adaptive voxel filter alone (the odometry's preprocessing parameters, no normals) fed the
/// folder's scans cyclically for `scans` scans; returns the output counts and the input counts.
void cycleFilter(const std::vector<PointCloud>& clouds, const locus::OdometryParams& p,
                 std::size_t scans, std::vector<std::size_t>& outCounts,
                 std::vector<std::size_t>& inCounts)
{
    locus::ObservationProcessorParams pp = p.preprocess;
    pp.compute_normals = false;
    locus::RangeFilter range(pp.range);
    locus::ObservationProcessor pre(pp);
    PointCloud work, out;
    outCounts.clear();
    inCounts.clear();
    for (std::size_t i = 0; i < scans; i++)
    {
        work = clouds[i % clouds.size()];
        range.filter(work);
        pre.processBodyCloud(work, Eigen::Vector3f::Zero(), out);
        outCounts.push_back(out.size());
        inCounts.push_back(work.size());
    }
}

int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd(
        "locus-bench-pipeline: LidarOdometry latency budget, thread scaling and the "
        "N_desired curve on real sequences",
        ' ', "0.1");
    TCLAP::ValueArg<std::string> dataArg("", "data", "shared data folder (default: LOCUS_DATA_DIR)",
                                         false, "", "DIR", cmd);
    TCLAP::ValueArg<std::string> paramsArg("", "params", "odometry params (YAML)", false, "",
                                           "P.yaml", cmd);
    TCLAP::ValueArg<std::string> threadsArg("", "threads", "thread counts", false, "1,2", "LIST",
                                            cmd);
    TCLAP::ValueArg<std::string> nArg("", "n-desired", "voxel filter targets", false,
                                      "1000,2000,3000,5000,10000", "LIST", cmd);
    TCLAP::ValueArg<std::string> dsArg("", "datasets", "sequences: udacity (HDL-64E), balm (OS0)",
                                       false, "udacity,balm", "LIST", cmd);
    TCLAP::ValueArg<int> loopsArg("", "loops",
                                  "runs of each sequence, interleaved (per-scan minimum over them)",
                                  false, 1, "N", cmd);
    TCLAP::ValueArg<std::string> csvArg("", "csv", "per-scan rows of every run (CSV)", false, "",
                                        "FILE", cmd);
    TCLAP::SwitchArg noCheckArg("", "no-voxel-check", "skip the voxel count check", cmd);
    TCLAP::SwitchArg noSplitArg("", "no-split",
                                "skip the separate voxel/normals timing pass (for profiling)", cmd);
    locus::OneLineErrorOutput out(
        "locus-bench-pipeline --threads 1 --n-desired 3000 --datasets udacity");
    cmd.setOutput(&out);
    if (!cmd.parse(argc, argv)) return out.failed ? 1 : 0;

    const std::string data = resolveDataDir(dataArg.getValue(), LOCUS_BENCH_DEFAULT_DATA);
    const locus::OdometryParams base = paramsArg.isSet()
                                           ? locus::loadOdometryParams(paramsArg.getValue())
                                           : locus::OdometryParams::defaults();
    const std::vector<int> threadCounts = parseIntList(threadsArg.getValue(), "--threads");
    for (int t : threadCounts)
        if (t > 64) throw locus::Error("--threads: must be in [1, 64]");
    const std::vector<int> nList = parseIntList(nArg.getValue(), "--n-desired");
    const int loops = loopsArg.getValue();
    if (loops < 1 || loops > 100) throw locus::Error("--loops: must be in [1, 100]");
    std::vector<std::string> dsNames;
    {
        const std::string& s = dsArg.getValue();
        std::size_t b = 0;
        while (b <= s.size())
        {
            const std::size_t e = std::min(s.find(',', b), s.size());
            const std::string n = s.substr(b, e - b);
            if (n != "udacity" && n != "balm")
                throw locus::Error("--datasets: unknown sequence '" + n + "' (udacity, balm)");
            dsNames.push_back(n);
            b = e + 1;
        }
    }

    std::vector<Sequence> seqs;
    for (const std::string& n : dsNames)
    {
        if (n == "udacity")
            seqs.push_back(loadSequence("udacity", "HDL-64E",
                                        data + "/udacity_kitti_raw_hdl64/data_1", "pcd", "", ""));
        else
            seqs.push_back(loadSequence("balm", "OS0-64", data + "/balm_os0_indoor/scans", "bin",
                                        data + "/balm_os0_indoor/times.txt",
                                        data + "/balm_os0_indoor/poses_tum.txt"));
    }
    std::printf("locus-bench-pipeline: params %s, loops %d, %u hardware threads\n",
                paramsArg.isSet() ? paramsArg.getValue().c_str() : "OdometryParams::defaults()",
                loops, std::thread::hardware_concurrency());
    for (const Sequence& s : seqs)
        std::printf("  %s: %zu scans (%s) from %s\n", s.name.c_str(), s.clouds.size(),
                    s.sensor.c_str(), s.dir.c_str());

    // ---- runs -------------------------------------------------------------------------------
    std::vector<RunResult> runs;
    // Loops are interleaved (every run once, then every run again, ...): the per-scan minimum
    // over the loops then comes from different minutes, so a burst of load on this shared machine
    // does not make one setting look slow.
    for (const Sequence& s : seqs)
        for (int n : nList)
            for (int th : threadCounts)
            {
                RunResult& r = runs.emplace_back();
                r.seq = &s;
                r.dataset = s.name;
                r.threads = th;
                r.nDesired = n;
            }
    for (int loop = 0; loop < loops; loop++)
        for (RunResult& r : runs) runLoop(base, !noSplitArg.getValue(), r);
    for (RunResult& r : runs) finishRun(r);

    if (csvArg.isSet())
    {
        std::ofstream f(csvArg.getValue());
        if (!f) throw locus::Error(csvArg.getValue() + ": cannot write");
        f << "dataset,threads,n_desired,loop,index,points_in,points_filtered,leaf,"
             "ms_range,ms_voxel,ms_normals,ms_preprocess,ms_scan_to_scan,ms_scan_to_map,"
             "ms_map_update,ms_total,cpu_ms,s2s_iterations,s2m_iterations,keyframe,skipped,"
             "recovered,hypotheses,map_points,minor_faults\n";
        for (const RunResult& r : runs)
            for (std::size_t l = 0; l < r.loopRows.size(); l++)
                for (const ScanRow& s : r.loopRows[l])
                    f << r.dataset << ',' << r.threads << ',' << r.nDesired << ',' << l << ','
                      << s.st.index << ',' << s.st.pointsIn << ',' << s.st.pointsFiltered << ','
                      << s.st.leafSize << ',' << s.msRange << ',' << s.msVoxel << ',' << s.msNormals
                      << ',' << s.st.msPreprocess << ',' << s.st.msScanToScan << ','
                      << s.st.msScanToMap << ',' << s.st.msMapUpdate << ',' << s.st.msTotal << ','
                      << s.cpuMs << ',' << s.st.s2sIterations << ',' << s.st.s2mIterations << ','
                      << int(s.st.keyframe) << ',' << int(s.st.skipped) << ','
                      << int(s.st.recovered) << ',' << s.st.hypotheses << ',' << s.st.mapPoints
                      << ',' << s.minorFaults << '\n';
        if (!f) throw locus::Error(csvArg.getValue() + ": write failed");
    }

    // ---- per-scan breakdown -----------------------------------------------------------------
    struct Column
    {
        const char* name;
        double (*get)(const ScanRow&);
        bool registrationOnly;
    };
    static const Column kColumns[] = {
        {"voxel", [](const ScanRow& s) { return s.msVoxel; }, false},
        {"normals", [](const ScanRow& s) { return s.msNormals; }, false},
        {"preproc", [](const ScanRow& s) { return s.st.msPreprocess; }, false},
        {"scan2scan", [](const ScanRow& s) { return s.st.msScanToScan; }, true},
        {"scan2map", [](const ScanRow& s) { return s.st.msScanToMap; }, true},
        {"map upd", [](const ScanRow& s) { return s.st.msMapUpdate; }, false},
        {"total", [](const ScanRow& s) { return s.st.msTotal; }, false},
        {"cpu", [](const ScanRow& s) { return s.cpuMs; }, false},
        {"faults", [](const ScanRow& s) { return s.minorFaults; }, false},
    };
    std::printf(
        "\n== per-scan breakdown, ms as median/p99 over scans of the per-scan minimum over "
        "%d loop(s) (wall; registration stages over scans 1..; 'preproc' = the odometry's "
        "whole preprocessing incl. extraction and range filter; 'voxel', 'normals' from a "
        "separate pass with the same params; 'cpu' = process CPU time of process(), all "
        "threads, robust to load; 'faults' = minor page faults of the process during "
        "process(), the last loop's)\n",
        loops);
    std::printf("%-8s %3s %6s %6s", "dataset", "thr", "N_des", "pts");
    for (const Column& c : kColumns) std::printf(" %12s", c.name);
    std::printf(" %13s\n", "load avg");
    for (const RunResult& r : runs)
    {
        const Stat pts = statOf(r, pointsOf, false);
        std::printf("%-8s %3d %6d %6.0f", r.dataset.c_str(), r.threads, r.nDesired, pts.mean);
        for (const Column& c : kColumns)
            std::printf(" %12s", cell(statOf(r, c.get, c.registrationOnly)).c_str());
        std::printf(" %6.2f-%6.2f\n", r.loadBefore, r.loadAfter);
    }

    // ---- thread scaling -----------------------------------------------------------------------
    auto find = [&](const std::string& ds, int th, int n) -> const RunResult*
    {
        for (const RunResult& r : runs)
            if (r.dataset == ds && r.threads == th && r.nDesired == n) return &r;
        return nullptr;
    };
    auto total = [](const RunResult& r) { return statOf(r, totalOf, false); };
    auto cpu = [](const RunResult& r) { return statOf(r, cpuOf, false); };
    if (threadCounts.size() > 1)
    {
        std::printf(
            "\n== thread scaling: total ms per scan (median), speed-up vs %d thread(s); "
            "CPU = process CPU over the run / wall (100 %% = one core)\n",
            threadCounts.front());
        std::printf("%-8s %6s", "dataset", "N_des");
        for (int th : threadCounts) std::printf("   %2d thr ms  CPU %%", th);
        std::printf("  %8s  %s\n", "speed-up", "trajectory identical to 1st thread count");
        for (const Sequence& s : seqs)
            for (int n : nList)
            {
                const RunResult* a = find(s.name, threadCounts.front(), n);
                std::printf("%-8s %6d", s.name.c_str(), n);
                for (int th : threadCounts)
                {
                    const RunResult* r = find(s.name, th, n);
                    std::printf("   %9.2f %6.0f", total(*r).med,
                                100.0 * r->cpuS / std::max(r->wallS, 1e-9));
                }
                const RunResult* b = find(s.name, threadCounts.back(), n);
                bool same = true;
                for (int th : threadCounts)
                    same = same && sameTrajectory(a->trajectory, find(s.name, th, n)->trajectory);
                std::printf("  %7.2fx  %s\n", total(*a).med / std::max(total(*b).med, 1e-9),
                            same ? "yes (bit-identical)" : "NO");
            }
    }

    // ---- N_desired curve (Fig. 6) -------------------------------------------------------------
    std::printf(
        "\n== N_desired curve (LOCUS 2.0 Fig. 6): ms per scan (wall total; cpu = process "
        "CPU) and APE (balm vs poses_tum.txt, align origin)\n");
    std::printf("%-8s %3s %6s %7s %9s %9s %9s %9s %9s %11s %10s %13s\n", "dataset", "thr", "N_des",
                "pts", "ms med", "ms mean", "ms p99", "cpu med", "cpu p99", "APE rmse m",
                "APE max m", "load avg");
    for (const Sequence& s : seqs)
        for (int th : threadCounts)
            for (int n : nList)
            {
                const RunResult* r = find(s.name, th, n);
                const Stat t = total(*r), c = cpu(*r);
                const Stat pts = statOf(*r, pointsOf, false);
                char ape[32] = "-", apeMax[32] = "-";
                if (r->haveApe)
                {
                    std::snprintf(ape, sizeof(ape), "%.4f", r->ape.ape.transRmse);
                    std::snprintf(apeMax, sizeof(apeMax), "%.4f", r->ape.ape.transMax);
                }
                std::printf(
                    "%-8s %3d %6d %7.0f %9.2f %9.2f %9.2f %9.2f %9.2f %11s %10s "
                    "%6.2f-%6.2f\n",
                    s.name.c_str(), th, n, pts.mean, t.med, t.mean, t.p99, c.med, c.p99, ape,
                    apeMax, r->loadBefore, r->loadAfter);
            }

    // ---- latency targets ----------------------------------------------------------------------
    if (const RunResult* r = find("udacity", 1, 3000))
    {
        const Stat t = total(*r), c = cpu(*r);
        std::printf(
            "\n== target (issue 15): HDL-64E, 1 thread, N_desired 3000, median <= 10 ms, "
            "p99 <= 2x median per scan; load avg %.2f-%.2f on %u cores\n",
            r->loadBefore, r->loadAfter, std::thread::hardware_concurrency());
        std::printf("   wall:        median %6.2f ms %s, p99 %6.2f ms (%.2fx) %s\n", t.med,
                    t.med <= 10 ? "PASS" : "FAIL", t.p99, t.p99 / std::max(t.med, 1e-9),
                    t.p99 <= 2 * t.med ? "PASS" : "FAIL");
        std::printf(
            "   process CPU: median %6.2f ms %s, p99 %6.2f ms (%.2fx) %s  (what an unloaded "
            "core would take)\n",
            c.med, c.med <= 10 ? "PASS" : "FAIL", c.p99, c.p99 / std::max(c.med, 1e-9),
            c.p99 <= 2 * c.med ? "PASS" : "FAIL");
    }
    // ---- page faults in steady state (issue 15: <= 50 minor faults per scan) -------------------
    std::printf(
        "\n== minor page faults per scan in steady state (scans 10.. of the last loop, whole "
        "process; target <= 50): median / p99 / max\n");
    for (const RunResult& r : runs)
    {
        std::vector<double> f;
        for (std::size_t i = 10; i < r.loopRows.back().size(); i++)
            f.push_back(r.loopRows.back()[i].minorFaults);
        if (f.empty()) continue;
        const double mx = *std::max_element(f.begin(), f.end());
        std::printf("%-8s %3d thr N_des %6d: %6.0f / %6.0f / %6.0f  %s\n", r.dataset.c_str(),
                    r.threads, r.nDesired, median(f), percentile(f, 0.99), mx,
                    median(f) <= 50 ? "PASS" : "FAIL");
    }

    // ---- adaptive voxel filter count check ----------------------------------------------------
    if (noCheckArg.getValue()) return 0;
    std::printf(
        "\n== adaptive voxel filter: registered points within +-10 %% of N_desired from "
        "scan 10 on (odometry runs for the sequences; other folders: filter alone, "
        "scans fed cyclically to 20)\n");
    std::printf("%-40s %6s %6s %8s %8s %8s  %s\n", "folder", "scans", "N_des", "min", "max",
                "max dev", "verdict");
    int failures = 0;
    for (const Sequence& s : seqs)
        for (int n : nList)
        {
            const RunResult* r = find(s.name, threadCounts.front(), n);
            std::size_t lo = SIZE_MAX, hi = 0, count = 0;
            for (std::size_t i = 10; i < s.clouds.size() && i < r->scans.size(); i++)
            {
                lo = std::min(lo, r->scans[i].st.pointsFiltered);
                hi = std::max(hi, r->scans[i].st.pointsFiltered);
                count++;
            }
            const double dev =
                count ? std::max(std::abs(double(lo) - n), std::abs(double(hi) - n)) / double(n)
                      : 0;
            const bool ok = count && dev <= 0.10;
            if (!ok) failures++;
            std::printf("%-40s %6zu %6d %8zu %8zu %7.1f%%  %s\n", (s.name + " (odometry)").c_str(),
                        s.clouds.size(), n, lo, hi, 100 * dev, ok ? "PASS" : "FAIL");
        }
    const std::vector<CheckFolder> folders = {
        {"nebula_static_vlp16_hesai/velodyne_vlp16", "nebula_static_vlp16_hesai/velodyne_vlp16",
         "pcd"},
        {"nebula_static_vlp16_hesai/hesai_pandarqt64", "nebula_static_vlp16_hesai/hesai_pandarqt64",
         "pcd"},
        {"nebula_static_vlp16_hesai/hesai_pandarxt32m",
         "nebula_static_vlp16_hesai/hesai_pandarxt32m", "pcd"},
        {"nebula_static_vlp16_hesai/hesai_pandar40p", "nebula_static_vlp16_hesai/hesai_pandar40p",
         "pcd"},
        {"ouster_os1_128_3frames/decoded_pcd", "ouster_os1_128_3frames/decoded_pcd", "pcd"},
        {"argoverse2_sweep_pair/decoded", "argoverse2_sweep_pair/decoded", "pcd"},
        {"gtsam_points_kitti_newer/kitti_00_pair", "gtsam_points_kitti_newer/kitti_00_pair",
         "bin3"},
        {"registration_pairs/small_gicp", "registration_pairs/small_gicp", "ply"},
        {"registration_pairs/fast_gicp", "registration_pairs/fast_gicp", "pcd"},
        {"registration_pairs/locus_garage", "registration_pairs/locus_garage", "pcd"},
    };
    for (const CheckFolder& cf : folders)
    {
        const std::string dir = data + "/" + cf.dir;
        if (!std::filesystem::is_directory(dir))
        {
            std::printf("%-40s missing (skipped)\n", cf.name.c_str());
            continue;
        }
        std::vector<PointCloud> clouds;
        for (const auto& f : locus::listScanFiles(dir, cf.format))
            clouds.push_back(locus::readCloud(f, cf.format));
        for (int n : nList)
        {
            std::vector<std::size_t> outC, inC;
            cycleFilter(clouds, withSettings(base, 1, n), 20, outC, inC);
            std::size_t lo = SIZE_MAX, hi = 0, minIn = SIZE_MAX;
            for (std::size_t i = 10; i < outC.size(); i++)
            {
                lo = std::min(lo, outC[i]);
                hi = std::max(hi, outC[i]);
                minIn = std::min(minIn, inC[i]);
            }
            const double dev =
                std::max(std::abs(double(lo) - n), std::abs(double(hi) - n)) / double(n);
            std::string verdict;
            if (minIn < std::size_t(n))
                verdict = "n/a (a scan has only " + std::to_string(minIn) + " points in range)";
            else if (dev <= 0.10)
                verdict = "PASS";
            else
            {
                verdict = "FAIL";
                failures++;
            }
            std::printf("%-40s %6zu %6d %8zu %8zu %7.1f%%  %s\n", cf.name.c_str(), clouds.size(), n,
                        lo, hi, 100 * dev, verdict.c_str());
        }
    }
    std::printf(
        "registration_pairs/libpointmatcher: CSV/VTK scans (no reader in locus::io), not "
        "checked\n");
    std::printf("voxel count check: %s\n",
                failures ? (std::to_string(failures) + " FAIL").c_str() : "all PASS (or n/a)");
    return 0;
}
}  // namespace

int main(int argc, char** argv)
{
    return locus::runApp(argc, argv, run);
}
