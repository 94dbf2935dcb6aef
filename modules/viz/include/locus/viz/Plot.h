#pragma once
// Line plots drawn with MRPT CImage primitives (no Python, no display): axes with round ticks,
// labels, a legend; and top-down trajectory plots with equal scale on both axes.
#include <locus/viz/ImageIO.h>
#include <locus/viz/TrajectoryLayer.h>
#include <mrpt/img/CImage.h>
#include <mrpt/img/TColor.h>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace locus
{
/// One line of a plot. Non-finite values break the line.
struct PlotSeries
{
    std::string label;
    std::vector<double> x, y;
    std::optional<mrpt::img::TColor> color;  ///< default: the palette colour of its position
    int lineWidth = 2;                       ///< pixels
    bool dashed = false;                     ///< e.g. a reference level
};

struct PlotOptions
{
    int width = 1000, height = 560;  ///< pixels
    std::string title, xLabel, yLabel;
    /// Fixed axis ranges; default: the data range (y padded by padFraction of its span).
    std::optional<std::pair<double, double>> xRange, yRange;
    double padFraction = 0.05;
    bool yIncludesZero = false;  ///< extend the automatic y range down (or up) to 0
    /// Same units per pixel on both axes (top-down maps); the automatic range grows on one axis.
    bool equalAspect = false;
    bool legend = true;
    // Plot area borders, pixels from the image edges.
    int marginLeft = 90, marginRight = 25, marginTop = 45, marginBottom = 60;
};

/// Where a drawn plot put its data: plot area [left, right] x [top, bottom] in continuous pixel
/// coordinates (origin top-left) showing [xMin, xMax] x [yMin, yMax].
struct PlotAxes
{
    double left = 0, top = 0, right = 0, bottom = 0;
    double xMin = 0, xMax = 1, yMin = 0, yMax = 1;
    Eigen::Vector2d toPixel(double x, double y) const;
};

/// Draws the series on a white canvas. Throws locus::Error for a size outside 100..8192 pixels,
/// margins that leave no plot area, mismatched x/y lengths or an empty/invalid fixed range.
mrpt::img::CImage plotSeries(const std::vector<PlotSeries>& series, const PlotOptions& opt,
                             PlotAxes* axes = nullptr);

/// Trajectories seen from above (x right, y up, metres, equal aspect), each with a start disc.
/// Labels and title default to "x [m]", "y [m]" and "Trajectories (top view)".
mrpt::img::CImage plotTrajectoriesTopDown(const std::vector<TrajectoryLayer>& trajs,
                                          PlotOptions opt = PlotOptions(),
                                          PlotAxes* axes = nullptr);

}  // namespace locus
