// locus-odometry: batch LOCUS 2.0 lidar odometry over a rawlog.
//   locus-odometry --rawlog IN.rawlog --params P.yaml --out-tum OUT.tum [--out-stats OUT.csv]
//                  [--out-map OUT.ply] [--out-simplemap F.simplemap] [--out-rawlog F.rawlog]
//                  [--out-global-map F.ply|F.mm] [--threads N] [--quiet]
// Streams the rawlog (constant memory), writes the trajectory and stats incrementally (flushed per
// scan, so an interrupted run keeps every processed scan), and prints a summary. SIGINT/SIGTERM
// stop the run cleanly after the current scan. Bad input: one line "error: <file/key>: <problem>",
// exit 1.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>
#include <locus/common/Statistics.h>
#include <locus/common/Timing.h>
#include <locus/io/ActionOdometry.h>
#include <locus/io/RawlogReader.h>
#include <locus/odometry/LidarOdometry.h>
#include <locus/viz/RunReport.h>
#include <locus/viz/Snapshot.h>
#include <locus/viz/StatsCsv.h>
#include <sys/resource.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

#include "InputSelection.h"
#include "RunOutputs.h"

namespace
{
volatile std::sig_atomic_t gStop = 0;
void onSignal(int)
{
    gStop = 1;
}

double peakRssMB()
{
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss / 1024.0;
}

int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd("locus-odometry: LOCUS 2.0 lidar odometry over an MRPT rawlog", ' ', "0.1");
    TCLAP::ValueArg<std::string> rawlogArg("", "rawlog", "input rawlog (plain or gz)", true, "",
                                           "IN.rawlog", cmd);
    TCLAP::ValueArg<std::string> paramsArg(
        "", "params", "parameter file (YAML), e.g. params/default.yaml", true, "", "P.yaml", cmd);
    TCLAP::ValueArg<std::string> tumArg("", "out-tum", "output trajectory (TUM, T_world_body)",
                                        true, "", "OUT.tum", cmd);
    TCLAP::ValueArg<std::string> statsArg("", "out-stats", "per-scan statistics (CSV)", false, "",
                                          "OUT.csv", cmd);
    TCLAP::ValueArg<std::string> mapArg("", "out-map", "final local map (PLY with normals)", false,
                                        "", "OUT.ply", cmd);
    TCLAP::ValueArg<std::string> simplemapArg(
        "", "out-simplemap",
        "keyframes as an MRPT simplemap (pose PDF + body-frame cloud each; observations2map "
        "reads it)",
        false, "", "F.simplemap", cmd);
    TCLAP::ValueArg<std::string> simplemapObsArg(
        "", "simplemap-obs",
        "observation type of the simplemap's clouds: range3d (CObservation3DRangeScan, what MRPT "
        "2.5's maps insert at the right pose) or pointcloud (CObservationPointCloud, for MOLA)",
        false, "range3d", "range3d|pointcloud", cmd);
    TCLAP::ValueArg<std::string> outRawlogArg(
        "", "out-rawlog",
        "the input stream with a CObservationRobotPose (pose + covariance) after each posed scan",
        false, "", "F.rawlog", cmd);
    TCLAP::ValueArg<std::string> poseLabelArg("", "pose-label",
                                              "sensor label of the poses in --out-rawlog", false,
                                              "LOCUS_POSE", "LABEL", cmd);
    TCLAP::ValueArg<std::string> globalMapArg(
        "", "out-global-map",
        "the whole run's map (keyframes on a voxel grid, bounded memory): .ply or .mm (MRPT "
        "serialized CSimplePointsMap)",
        false, "", "F.ply|F.mm", cmd);
    TCLAP::ValueArg<double> globalResArg(
        "", "global-map-resolution", "voxel edge of --out-global-map (m)", false, 0.2, "M", cmd);
    TCLAP::ValueArg<int> globalMaxArg(
        "", "global-map-max-points",
        "memory bound of --out-global-map: past it the voxel edge doubles", false, 4000000, "N",
        cmd);
    TCLAP::ValueArg<std::string> labelArg(
        "", "sensor-label",
        "process only the lidar / range-scan observations whose sensor label matches this "
        "regular expression (whole label; other sensors always pass)",
        false, "", "REGEX", cmd);
    TCLAP::ValueArg<int> skipArg("", "skip-first-n",
                                 "drop the first N lidar observations (after --sensor-label)",
                                 false, 0, "N", cmd);
    TCLAP::ValueArg<int> onlyArg("", "only-first-n",
                                 "then process at most N lidar observations and stop", false, 0,
                                 "N", cmd);
    TCLAP::ValueArg<int> threadsArg("", "threads", "worker threads (overrides the params file)",
                                    false, 0, "N", cmd);
    TCLAP::SwitchArg quietArg("", "quiet", "no progress bar", cmd);
    TCLAP::ValueArg<int> snapEveryArg("", "snapshot-every",
                                      "render a top-down map snapshot every N scans (time-lapse)",
                                      false, 0, "N", cmd);
    TCLAP::ValueArg<std::string> snapDirArg("", "snapshot-dir", "folder of the time-lapse PNGs",
                                            false, "snapshots", "DIR", cmd);
    TCLAP::ValueArg<std::string> reportArg(
        "", "report",
        "write a self-contained run report (Markdown + HTML, plots, "
        "snapshot) into DIR",
        false, "", "DIR", cmd);
    TCLAP::ValueArg<std::string> gtArg("", "gt",
                                       "reference trajectory (TUM) for the report's APE section",
                                       false, "", "GT.tum", cmd);
    locus::OneLineErrorOutput out(
        "locus-odometry --rawlog run.rawlog --params params/default.yaml --out-tum run.tum "
        "--out-stats run.csv --out-global-map run.ply --out-simplemap run.simplemap");
    cmd.setOutput(&out);
    if (!cmd.parse(argc, argv)) return out.failed ? 1 : 0;

    locus::OdometryParams params = locus::loadOdometryParams(paramsArg.getValue());
    if (threadsArg.isSet())
    {
        if (threadsArg.getValue() < 1 || threadsArg.getValue() > 64)
            throw locus::Error("--threads: must be in [1, 64]");
        params.threads = threadsArg.getValue();
    }
    locus::MrptOutputOptions mo;
    mo.simplemap = simplemapArg.getValue();
    if (simplemapObsArg.getValue() == "pointcloud")
        mo.keyframeObservation = locus::KeyframeObservation::PointCloud;
    else if (simplemapObsArg.getValue() != "range3d")
        throw locus::Error("--simplemap-obs: '" + simplemapObsArg.getValue() +
                           "': use range3d or pointcloud");
    mo.rawlog = outRawlogArg.getValue();
    mo.poseLabel = poseLabelArg.getValue();
    if (mo.poseLabel.empty()) throw locus::Error("--pose-label: must not be empty");
    mo.globalMap = globalMapArg.getValue();
    mo.globalMapParams.resolution = globalResArg.getValue();
    if (globalMaxArg.getValue() < 1000)
        throw locus::Error("--global-map-max-points: must be >= 1000");
    mo.globalMapParams.max_points = std::size_t(globalMaxArg.getValue());
    try
    {
        mo.globalMapParams.validate();
    }
    catch (const locus::Error& e)
    {
        throw locus::Error(std::string("--global-map-resolution: ") + e.what());
    }
    if (skipArg.getValue() < 0) throw locus::Error("--skip-first-n: must be >= 0");
    if (onlyArg.getValue() < 0) throw locus::Error("--only-first-n: must be >= 0");
    locus::InputSelection selection(
        {labelArg.getValue(), std::size_t(skipArg.getValue()), std::size_t(onlyArg.getValue())});
    locus::ActionOdometry actionOdometry;
    locus::RawlogReader reader(rawlogArg.getValue());
    locus::MrptRunOutputs mrptOut(mo);  // a bad output path fails before the trajectory exists
    locus::TumWriter tum(tumArg.getValue());
    std::unique_ptr<locus::StatsCsvWriter> stats;
    if (statsArg.isSet()) stats = std::make_unique<locus::StatsCsvWriter>(statsArg.getValue());
    locus::LidarOdometry odom(params);
    std::unique_ptr<locus::SnapshotTimeLapse> timeLapse;
    if (snapEveryArg.isSet())
    {
        if (snapEveryArg.getValue() < 1) throw locus::Error("--snapshot-every: must be >= 1");
        timeLapse = std::make_unique<locus::SnapshotTimeLapse>(
            snapDirArg.getValue(), std::size_t(snapEveryArg.getValue()));
    }
    const bool keepRun = reportArg.isSet() || timeLapse;
    std::vector<locus::ScanStats> allStats;
    locus::Trajectory trajectory;
    locus::Trajectory gt;
    if (gtArg.isSet()) gt = locus::readTum(gtArg.getValue());  // fail early, before the run

    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    const auto wall0 = locus::MonotonicClock::now();
    const double cpu0 = locus::processCpuMs();
    std::vector<double> ms;
    std::size_t clouds = 0;
    mrpt::obs::CObservation::Ptr obs;
    const bool quiet = quietArg.getValue();
    bool endOfStream = false;
    while (!gStop && !endOfStream)
    {
        const std::size_t skippedBefore = odom.scansSkipped();
        bool posed;
        const bool more = reader.next(obs);
        const auto verdict = more ? selection.classify(*obs) : locus::InputSelection::Verdict::Stop;
        if (verdict != locus::InputSelection::Verdict::Stop)
        {
            if (mrptOut.isOwnPose(*obs)) continue;
            mrptOut.onInput(obs);
            // Odometry of the sensory-frame layout (actions) goes in before the frame's scans.
            if (const auto od = actionOdometry.update(reader.lastActions(), *obs)) odom.process(od);
            if (verdict == locus::InputSelection::Verdict::Drop) continue;
            posed = odom.process(obs);
        }
        else
        {
            endOfStream = true;  // a multi-lidar cycle may still be waiting for its lidars
            posed = odom.flush();
        }
        const bool wasScan = posed || odom.scansSkipped() != skippedBefore;
        if (!wasScan) continue;
        clouds++;
        const locus::ScanStats st = odom.lastStats();
        if (stats) stats->write(st);
        if (keepRun) allStats.push_back(st);
        if (posed)
        {
            tum.write(odom.currentPose());
            mrptOut.onPosed(odom, st);
            ms.push_back(st.msTotal);
            if (keepRun) trajectory.push_back(odom.currentPose());
            if (timeLapse && timeLapse->due(clouds))
            {
                locus::PointCloud m;
                odom.localMap().exportPoints(m);
                timeLapse->write(st.index, m, trajectory);
            }
        }
        else if (!quiet)
            std::fprintf(stderr, "\nscan %zu skipped: %s\n", st.index, st.skipReason.c_str());
        if (!quiet && clouds % 5 == 0)
        {
            const double el = locus::msSince(wall0) / 1e3;
            std::fprintf(stderr,
                         "\r[locus-odometry] %zu scans  %.1f scans/s  last %.1f ms  map %zu pts   ",
                         clouds, clouds / std::max(el, 1e-9), st.msTotal, st.mapPoints);
        }
    }
    const double wall = locus::msSince(wall0) / 1e3;
    if (actionOdometry.count() > 0)
        std::printf("odometry: %zu increments from the rawlog's actions\n", actionOdometry.count());
    if (selection.droppedByLabel() > 0)
        std::printf("input: %zu scans of other labels than '%s' not processed\n",
                    selection.droppedByLabel(), labelArg.getValue().c_str());
    if (!gStop && clouds == 0)
        throw locus::Error(rawlogArg.getValue() + ": no point-cloud observation" +
                           (labelArg.getValue().empty()
                                ? std::string()
                                : " labelled like --sensor-label '" + labelArg.getValue() + "'") +
                           " in " + std::to_string(reader.observationsRead()) + " observations");
    const double cpu = (locus::processCpuMs() - cpu0) / 1e3;
    if (!quiet) std::fprintf(stderr, "\n");
    if (gStop)
        std::fprintf(stderr, "[locus-odometry] interrupted: outputs hold every processed scan\n");
    for (const auto& e : odom.lidarEvents())
        std::printf("lidar %s %s at t=%.3f\n", e.label.c_str(),
                    e.alive ? "back" : "dropped (timeout)", e.stamp);

    if (mapArg.isSet())
    {
        locus::PointCloud map;
        odom.localMap().exportPoints(map);
        locus::writePlyWithNormals(mapArg.getValue(), map);
    }
    const std::vector<std::string> mrptFiles = mrptOut.finish();
    const double mean = locus::mean(ms);
    std::printf("scans: %zu processed, %zu skipped\n", odom.scansProcessed(), odom.scansSkipped());
    std::printf("ms per scan: mean %.2f  p95 %.2f  max %.2f\n", mean, locus::percentile(ms, 0.95),
                ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end()));
    std::printf("CPU: %.0f %% of one core over %.2f s wall; peak RSS %.1f MB\n",
                100.0 * cpu / std::max(wall, 1e-9), wall, peakRssMB());
    if (reportArg.isSet())
    {
        locus::PointCloud map;
        odom.localMap().exportPoints(map);
        locus::RunReportInputs in;
        in.title = "locus-odometry: " + rawlogArg.getValue();
        std::ifstream pf(paramsArg.getValue());
        std::stringstream ps;
        ps << pf.rdbuf();
        in.paramsText = ps.str();
        in.paramsSource = paramsArg.getValue();
        char buf[128];
        in.summary.push_back({"input", rawlogArg.getValue()});
        in.summary.push_back(
            {"scans processed / skipped",
             std::to_string(odom.scansProcessed()) + " / " + std::to_string(odom.scansSkipped())});
        std::snprintf(buf, sizeof(buf), "%.2f / %.2f / %.2f", mean, locus::percentile(ms, 0.95),
                      ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end()));
        in.summary.push_back({"ms per scan (mean / p95 / max)", buf});
        std::snprintf(buf, sizeof(buf), "%.0f %% of one core; peak RSS %.1f MB",
                      100.0 * cpu / std::max(wall, 1e-9), peakRssMB());
        in.summary.push_back({"CPU, memory", buf});
        in.stats = allStats;
        in.desiredPoints = params.preprocess.voxel.n_desired;
        in.estimate = trajectory;
        in.groundTruth = gt;
        in.map = &map;
        const auto f = locus::writeRunReport(reportArg.getValue(), in);
        for (const auto& w : f.warnings)
            std::fprintf(stderr, "[locus-odometry] report: %s\n", w.c_str());
        std::printf("report: %s\n", f.html.c_str());
    }
    if (timeLapse)
        std::printf("snapshots: %zu in %s\n", timeLapse->written().size(),
                    snapDirArg.getValue().c_str());
    std::printf("trajectory: %s\n", tumArg.getValue().c_str());
    if (statsArg.isSet()) std::printf("stats: %s\n", statsArg.getValue().c_str());
    if (mapArg.isSet()) std::printf("map: %s\n", mapArg.getValue().c_str());
    for (const auto& line : mrptFiles) std::printf("%s\n", line.c_str());
    return gStop ? 130 : 0;
}
}  // namespace

int main(int argc, char** argv)
{
    return locus::runApp(argc, argv, run);
}
