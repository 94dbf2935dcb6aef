#pragma once
// The standard plots of a run, written as PNG files: trajectories top-down (estimate vs ground
// truth), APE over time, per-scan timings and points after the adaptive filter (LOCUS 2.0,
// Fig. 3/4 style).
#include <locus/eval/Evaluate.h>
#include <locus/odometry/ScanStats.h>
#include <locus/viz/TrajectoryLayer.h>

#include <string>
#include <vector>

namespace locus
{
/// A written image and a one-line caption for reports.
struct PlotFile
{
    std::string path;
    std::string caption;
};

/// Creates `dir` (and parents); throws locus::Error naming it if that fails.
void ensureDirectory(const std::string& dir);

/// From an evaluation (its matched, aligned pose pairs):
///  - DIR/trajectory_topdown.png: ground truth and aligned estimate seen from above;
///  - DIR/ape_over_time.png: translation error |t_gt - t_est| over time with the RMSE level.
/// Throws locus::Error if the result has no matched pairs or a file cannot be written.
std::vector<PlotFile> writeEvalPlots(const std::string& dir, const EvalResult& r,
                                     const std::string& estLabel = "estimate",
                                     const std::string& gtLabel = "ground truth");

/// From per-scan stats (e.g. readStatsCsv()):
///  - DIR/timings.png: total callback, scan-to-scan and scan-to-submap milliseconds per scan;
///  - DIR/points_after_filter.png: points after the adaptive voxel filter (with the target count
///    as a dashed line when desiredPoints > 0);
///  - DIR/leaf_size.png: the adaptive voxel leaf size.
/// Time is seconds since the first scan; skipped scans leave gaps. Throws locus::Error if `rows`
/// is empty or a file cannot be written.
std::vector<PlotFile> writeStatsPlots(const std::string& dir, const std::vector<ScanStats>& rows,
                                      double desiredPoints = 0);

/// A top-down plot of trajectories only (no ground truth needed): DIR/<name>.
PlotFile writeTrajectoryPlot(const std::string& dir, const std::vector<TrajectoryLayer>& trajs,
                             const std::string& name = "trajectory_topdown.png");

}  // namespace locus
