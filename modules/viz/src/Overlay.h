#pragma once
// Internal 2D drawing helpers shared by snapshots and plots (MRPT CImage primitives plus a few
// operations CImage lacks: alpha-blended boxes, vertical text, nice tick steps).
#include <mrpt/img/CImage.h>
#include <mrpt/img/TColor.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace locus::detail
{
/// One of MRPT's bitmap fonts with its cell size.
struct Font
{
    const char* name;
    int w, h;
};
/// A font readable at the given image width: 6x13 below 700 px, 9x15 below 1100 px, else 10x20.
Font fontForWidth(int imageWidth);

int textWidth(const std::string& s, const Font& f);
/// Draws `s` with its cell's top-left corner at (x, y).
void drawText(mrpt::img::CImage& img, int x, int y, const std::string& s,
              const mrpt::img::TColor& c, const Font& f);
/// Draws `s` rotated 90 degrees counter-clockwise (reading bottom-up), its bounding box's top-left
/// corner at (x, y); the box is f.h wide and textWidth(s) tall.
void drawTextVertical(mrpt::img::CImage& img, int x, int y, const std::string& s,
                      const mrpt::img::TColor& c, const Font& f);

/// Blends `c` over the pixels of the box [x0, x1] x [y0, y1] (clipped) with opacity `alpha`.
void blendBox(mrpt::img::CImage& img, int x0, int y0, int x1, int y1, const mrpt::img::TColor& c,
              double alpha);

/// A polyline through continuous pixel coordinates; non-finite points break the line.
void drawPolyline(mrpt::img::CImage& img, const std::vector<Eigen::Vector2d>& pts,
                  const mrpt::img::TColor& c, int width);
/// A filled disc (radius in pixels).
void fillDisc(mrpt::img::CImage& img, double cx, double cy, double radius,
              const mrpt::img::TColor& c);

/// 1, 2 or 5 times a power of ten, the smallest such value >= rough (rough > 0).
double niceStep(double rough);
/// `v` with as many decimals as `step` needs (e.g. step 0.25 -> 2 decimals).
std::string formatTick(double v, double step);

/// A legend entry: a line swatch (or a filled square) in `color`, then the label.
struct LegendEntry
{
    std::string label;
    mrpt::img::TColor color;
    bool square = false;
};
/// Width and height in pixels of the legend box drawLegend() draws.
Eigen::Vector2i legendSize(const std::vector<LegendEntry>& entries, const Font& f);
/// Draws a legend box with its top-left corner at (x, y) (or its top-right corner when
/// alignRight); returns the box height in pixels.
int drawLegend(mrpt::img::CImage& img, int x, int y, const std::vector<LegendEntry>& entries,
               const Font& f, const mrpt::img::TColor& text, const mrpt::img::TColor& background,
               double alpha, bool alignRight);

}  // namespace locus::detail
