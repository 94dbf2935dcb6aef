#include <locus/common/Error.h>
#include <locus/viz/Plot.h>
#include <locus/viz/RunPlots.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "Overlay.h"

namespace locus
{
namespace
{
std::string join(const std::string& dir, const std::string& name)
{
    return (std::filesystem::path(dir) / name).string();
}
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

void ensureDirectory(const std::string& dir)
{
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir))
        throw Error(dir + ": cannot create directory" + (ec ? ": " + ec.message() : std::string()));
}

std::vector<PlotFile> writeEvalPlots(const std::string& dir, const EvalResult& r,
                                     const std::string& estLabel, const std::string& gtLabel)
{
    if (r.aligned.empty()) throw Error("plots: the evaluation has no matched poses");
    ensureDirectory(dir);
    std::vector<PlotFile> out;

    TrajectoryLayer gt{gtLabel, {}, std::nullopt}, est{estLabel, {}, std::nullopt};
    for (const auto& p : r.aligned)
    {
        gt.poses.push_back(p.gt);
        est.poses.push_back(p.est);
    }
    PlotOptions topt;
    topt.title =
        std::string("Trajectories (top view, ") + alignmentName(r.alignment) + " alignment)";
    topt.width = 900;
    topt.height = 800;
    // Ground truth black underneath, the estimate in blue on top.
    gt.color = mrpt::img::TColor(0, 0, 0);
    est.color = mrpt::img::TColor(31, 119, 180);
    out.push_back({join(dir, "trajectory_topdown.png"),
                   "Trajectories seen from above: " + gtLabel + " and " + estLabel + " (" +
                       alignmentName(r.alignment) + " alignment)"});
    saveImage(plotTrajectoriesTopDown({gt, est}, topt), out.back().path);

    PlotSeries err;
    err.label = "translation error";
    const double t0 = r.aligned.front().gt.t;
    for (const auto& p : r.aligned)
    {
        err.x.push_back(p.gt.t - t0);
        err.y.push_back((p.gt.T.translation() - p.est.T.translation()).norm());
    }
    char buf[96];
    std::snprintf(buf, sizeof(buf), "RMSE %.3g m", r.ape.transRmse);
    PlotSeries rmse;
    rmse.label = buf;
    rmse.x = {err.x.front(), err.x.back()};
    rmse.y = {r.ape.transRmse, r.ape.transRmse};
    rmse.dashed = true;
    rmse.color = mrpt::img::TColor(214, 39, 40);
    PlotOptions aopt;
    aopt.title =
        std::string("Absolute pose error over time (") + alignmentName(r.alignment) + " alignment)";
    aopt.xLabel = "time [s]";
    aopt.yLabel = "APE [m]";
    aopt.yIncludesZero = true;
    out.push_back({join(dir, "ape_over_time.png"),
                   "Absolute translation error of " + estLabel + " over time, with its RMSE"});
    saveImage(plotSeries({err, rmse}, aopt), out.back().path);
    return out;
}

std::vector<PlotFile> writeStatsPlots(const std::string& dir, const std::vector<ScanStats>& rows,
                                      double desiredPoints)
{
    if (rows.empty()) throw Error("plots: no per-scan stats rows");
    ensureDirectory(dir);
    std::vector<PlotFile> out;
    const double t0 = rows.front().stamp;
    PlotSeries total, s2s, s2m, pts, leaf;
    total.label = "total (callback)";
    s2s.label = "scan-to-scan";
    s2m.label = "scan-to-submap";
    pts.label = "points after filter";
    leaf.label = "leaf size";
    for (const auto& r : rows)
    {
        const double t = r.stamp - t0;
        for (PlotSeries* s : {&total, &s2s, &s2m, &pts, &leaf}) s->x.push_back(t);
        total.y.push_back(r.skipped ? kNaN : r.msTotal);
        s2s.y.push_back(r.skipped ? kNaN : r.msScanToScan);
        s2m.y.push_back(r.skipped ? kNaN : r.msScanToMap);
        pts.y.push_back(r.skipped ? kNaN : double(r.pointsFiltered));
        leaf.y.push_back(r.skipped ? kNaN : r.leafSize);
    }
    PlotOptions o;
    o.xLabel = "time [s]";
    o.yIncludesZero = true;

    o.title = "Computation time per scan";
    o.yLabel = "time [ms]";
    out.push_back({join(dir, "timings.png"),
                   "Per-scan computation time: total callback, scan-to-scan and scan-to-submap"});
    saveImage(plotSeries({total, s2s, s2m}, o), out.back().path);

    o.title = "Points after the adaptive voxel filter";
    o.yLabel = "points";
    std::vector<PlotSeries> ps = {pts};
    if (desiredPoints > 0)
    {
        PlotSeries target;
        target.label = "target " + detail::formatTick(desiredPoints, 1.0);
        target.x = {pts.x.front(), pts.x.back()};
        target.y = {desiredPoints, desiredPoints};
        target.dashed = true;
        target.color = mrpt::img::TColor(214, 39, 40);
        ps.push_back(target);
    }
    out.push_back(
        {join(dir, "points_after_filter.png"), "Points per scan after the adaptive voxel filter"});
    saveImage(plotSeries(ps, o), out.back().path);

    o.title = "Adaptive voxel leaf size";
    o.yLabel = "leaf [m]";
    out.push_back({join(dir, "leaf_size.png"), "Leaf size of the adaptive voxel filter"});
    saveImage(plotSeries({leaf}, o), out.back().path);
    return out;
}

PlotFile writeTrajectoryPlot(const std::string& dir, const std::vector<TrajectoryLayer>& trajs,
                             const std::string& name)
{
    ensureDirectory(dir);
    PlotOptions o;
    o.width = 900;
    o.height = 800;
    PlotFile f{join(dir, name), "Trajectory seen from above"};
    saveImage(plotTrajectoriesTopDown(trajs, o), f.path);
    return f;
}

}  // namespace locus
