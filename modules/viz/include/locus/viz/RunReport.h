#pragma once
// A self-contained report of an odometry run: DIR/report.md (Markdown, images next to it) and
// DIR/report.html (one file, images embedded), with the parameters, summary numbers, the plots and
// a map snapshot.
#include <locus/common/PointCloud.h>
#include <locus/common/Trajectory.h>
#include <locus/eval/Evaluate.h>
#include <locus/odometry/ScanStats.h>
#include <locus/viz/Snapshot.h>

#include <string>
#include <utility>
#include <vector>

namespace locus
{
struct RunReportInputs
{
    std::string title = "LOCUS odometry run";
    std::string paramsText;    ///< the parameter file used (shown verbatim); empty: left out
    std::string paramsSource;  ///< where it came from, e.g. its path
    /// Summary rows (name, value) written first, e.g. input file, scans, ms per scan, CPU.
    std::vector<std::pair<std::string, std::string>> summary;
    std::vector<ScanStats> stats;  ///< per-scan rows (e.g. readStatsCsv()); empty: no stats plots
    double desiredPoints = 0;      ///< adaptive filter target, drawn in the points plot if > 0
    Trajectory estimate;
    std::string estimateLabel = "estimate";
    Trajectory groundTruth;  ///< empty: no APE section
    EvalOptions eval;        ///< alignment etc. used against the ground truth
    /// Map to render as a top-down snapshot (nullptr: none), or an existing PNG to include.
    const PointCloud* map = nullptr;
    std::string snapshotPng;
    SnapshotOptions snapshot;
};

struct RunReportFiles
{
    std::string markdown, html;
    std::vector<std::string> images;
    /// Non-fatal problems (e.g. the estimate could not be matched to the ground truth); they are
    /// also written into the report.
    std::vector<std::string> warnings;
};

/// Writes the report into `dir` (created if needed). Throws locus::Error if the directory or a
/// file cannot be written, or the snapshot cannot be rendered.
RunReportFiles writeRunReport(const std::string& dir, const RunReportInputs& in);

}  // namespace locus
