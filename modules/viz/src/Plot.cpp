#include <locus/common/Error.h>
#include <locus/viz/Colormap.h>
#include <locus/viz/Plot.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "Overlay.h"

namespace locus
{
namespace
{
const mrpt::img::TColor kWhite(255, 255, 255), kBlack(0, 0, 0), kGrid(225, 225, 225),
    kAxis(60, 60, 60);

struct Range
{
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    void add(double v)
    {
        if (!std::isfinite(v)) return;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    bool valid() const { return lo <= hi; }
};

/// An automatic range: data span, a non-zero extent for constant data, padded.
std::pair<double, double> autoRange(Range r, double pad)
{
    if (!r.valid()) return {0.0, 1.0};
    if (r.hi - r.lo < 1e-12)
    {
        const double h = std::max(0.5, 0.1 * std::abs(r.lo));
        return {r.lo - h, r.hi + h};
    }
    const double p = pad * (r.hi - r.lo);
    return {r.lo - p, r.hi + p};
}

void checkRange(const std::pair<double, double>& r, const char* axis)
{
    if (!std::isfinite(r.first) || !std::isfinite(r.second) || !(r.second > r.first))
        throw Error(std::string("plot ") + axis + " range: must be finite with min < max");
}

/// Dashed polyline: 8 px on, 6 px off along the path.
void drawDashed(mrpt::img::CImage& img, const std::vector<Eigen::Vector2d>& pts,
                const mrpt::img::TColor& c, int width)
{
    std::vector<Eigen::Vector2d> seg(2);
    for (std::size_t i = 1; i < pts.size(); i++)
    {
        const Eigen::Vector2d a = pts[i - 1], b = pts[i];
        if (!a.allFinite() || !b.allFinite()) continue;
        const double len = (b - a).norm();
        for (double s = 0; s < len; s += 14)
        {
            seg[0] = a + (b - a) * (s / len);
            seg[1] = a + (b - a) * (std::min(len, s + 8) / len);
            detail::drawPolyline(img, seg, c, width);
        }
    }
}

/// Finite data extent of all series; throws if a series has mismatched x and y lengths.
void dataExtent(const std::vector<PlotSeries>& series, Range& rx, Range& ry)
{
    for (const auto& s : series)
    {
        if (s.x.size() != s.y.size())
            throw Error("plot series '" + s.label + "': " + std::to_string(s.x.size()) +
                        " x values but " + std::to_string(s.y.size()) + " y values");
        for (std::size_t i = 0; i < s.x.size(); i++)
            if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
            {
                rx.add(s.x[i]);
                ry.add(s.y[i]);
            }
    }
}

/// Grows the range whose units per pixel are smaller, around its centre.
void equalizeScale(const PlotAxes& ax, std::pair<double, double>& xr, std::pair<double, double>& yr)
{
    const double ux = (xr.second - xr.first) / (ax.right - ax.left);
    const double uy = (yr.second - yr.first) / (ax.bottom - ax.top);
    const double u = std::max(ux, uy);
    const double cx = 0.5 * (xr.first + xr.second), cy = 0.5 * (yr.first + yr.second);
    xr = {cx - 0.5 * u * (ax.right - ax.left), cx + 0.5 * u * (ax.right - ax.left)};
    yr = {cy - 0.5 * u * (ax.bottom - ax.top), cy + 0.5 * u * (ax.bottom - ax.top)};
}

/// The plot area (from the margins) and the data ranges shown in it; throws on bad options.
PlotAxes fitAxes(const std::vector<PlotSeries>& series, const PlotOptions& opt)
{
    if (opt.width < 100 || opt.height < 100 || opt.width > 8192 || opt.height > 8192)
        throw Error("plot size: " + std::to_string(opt.width) + "x" + std::to_string(opt.height) +
                    " is outside 100x100 .. 8192x8192");
    PlotAxes ax;
    ax.left = opt.marginLeft;
    ax.top = opt.marginTop;
    ax.right = opt.width - opt.marginRight;
    ax.bottom = opt.height - opt.marginBottom;
    if (opt.marginLeft < 0 || opt.marginRight < 0 || opt.marginTop < 0 || opt.marginBottom < 0 ||
        ax.right - ax.left < 20 || ax.bottom - ax.top < 20)
        throw Error("plot margins: leave no plot area");
    Range rx, ry;
    dataExtent(series, rx, ry);
    if (opt.yIncludesZero && ry.valid()) ry.add(0.0);
    auto xr = opt.xRange ? *opt.xRange : autoRange(rx, opt.equalAspect ? opt.padFraction : 0.0);
    auto yr = opt.yRange ? *opt.yRange : autoRange(ry, opt.padFraction);
    if (opt.yIncludesZero && !opt.yRange && ry.valid() && ry.lo >= 0) yr.first = 0;
    checkRange(xr, "x");
    checkRange(yr, "y");
    if (opt.equalAspect) equalizeScale(ax, xr, yr);
    ax.xMin = xr.first;
    ax.xMax = xr.second;
    ax.yMin = yr.first;
    ax.yMax = yr.second;
    return ax;
}

/// The plot area's frame in whole pixels (inclusive).
struct PixelFrame
{
    int L, R, T, B;
};

PixelFrame pixelFrame(const PlotAxes& ax)
{
    return {static_cast<int>(ax.left), static_cast<int>(ax.right) - 1, static_cast<int>(ax.top),
            static_cast<int>(ax.bottom) - 1};
}

/// Grid lines and labelled ticks at round values, and the frame; returns the widest y tick
/// label (pixels).
int drawGridAndTicks(mrpt::img::CImage& img, const PlotAxes& ax, const detail::Font& font)
{
    const auto [L, R, T, B] = pixelFrame(ax);
    const double xs = detail::niceStep((ax.xMax - ax.xMin) / std::max(2.0, (R - L) / 110.0));
    const double ys = detail::niceStep((ax.yMax - ax.yMin) / std::max(2.0, (B - T) / 70.0));
    // A tick within a pixel of the frame (e.g. at the range end) is drawn on the frame.
    auto tickPixel = [](double p, int lo, int hi, int& out)
    {
        const int i = static_cast<int>(std::floor(p));
        if (i < lo - 1 || i > hi + 1) return false;
        out = std::clamp(i, lo, hi);
        return true;
    };
    int x = 0, y = 0, yTickW = 0;
    for (double v = std::ceil(ax.xMin / xs) * xs; v <= ax.xMax + 1e-9 * xs; v += xs)
    {
        if (!tickPixel(ax.toPixel(v, 0).x(), L, R, x)) continue;
        img.line(x, T, x, B, kGrid, 1);
        img.line(x, B, x, B + 5, kAxis, 1);
        const std::string s = detail::formatTick(v, xs);
        detail::drawText(img, x - detail::textWidth(s, font) / 2, B + 8, s, kAxis, font);
    }
    for (double v = std::ceil(ax.yMin / ys) * ys; v <= ax.yMax + 1e-9 * ys; v += ys)
    {
        if (!tickPixel(ax.toPixel(0, v).y(), T, B, y)) continue;
        img.line(L, y, R, y, kGrid, 1);
        img.line(L - 5, y, L, y, kAxis, 1);
        const std::string s = detail::formatTick(v, ys);
        yTickW = std::max(yTickW, detail::textWidth(s, font));
        detail::drawText(img, L - 8 - detail::textWidth(s, font), y - font.h / 2, s, kAxis, font);
    }
    img.rectangle(L, T, R, B, kAxis, 1);
    return yTickW;
}

/// The series, clipped to the plot area by drawing on a copy of the area only; returns the
/// legend entries of the labelled ones.
std::vector<detail::LegendEntry> drawSeries(mrpt::img::CImage& img,
                                            const std::vector<PlotSeries>& series,
                                            const PlotAxes& ax)
{
    const auto [L, R, T, B] = pixelFrame(ax);
    std::vector<Eigen::Vector2d> px;
    std::vector<detail::LegendEntry> legend;
    mrpt::img::CImage area(R - L + 1, B - T + 1, mrpt::img::CH_RGB);
    img.extract_patch(area, L, T, R - L + 1, B - T + 1);
    for (std::size_t k = 0; k < series.size(); k++)
    {
        const auto& s = series[k];
        const mrpt::img::TColor c = s.color ? *s.color : seriesColorOnLight(k);
        px.clear();
        for (std::size_t i = 0; i < s.x.size(); i++)
        {
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]))
                px.emplace_back(std::numeric_limits<double>::quiet_NaN(), 0.0);
            else
                px.push_back(ax.toPixel(s.x[i], s.y[i]) - Eigen::Vector2d(L, T));
        }
        if (s.dashed)
            drawDashed(area, px, c, s.lineWidth);
        else
            detail::drawPolyline(area, px, c, s.lineWidth);
        if (!s.label.empty()) legend.push_back({s.label, c});
    }
    img.drawImage(L, T, area);
    img.rectangle(L, T, R, B, kAxis, 1);
    return legend;
}

/// Title above the plot area, x label below it, y label left of the tick labels.
void drawAxisLabels(mrpt::img::CImage& img, const PlotOptions& opt, const PlotAxes& ax, int yTickW,
                    const detail::Font& font)
{
    const auto [L, R, T, B] = pixelFrame(ax);
    if (!opt.title.empty())
        detail::drawText(img, (opt.width - detail::textWidth(opt.title, font)) / 2,
                         std::max(2, T / 2 - font.h / 2), opt.title, kBlack, font);
    if (!opt.xLabel.empty())
        detail::drawText(img, (L + R - detail::textWidth(opt.xLabel, font)) / 2,
                         std::min(opt.height - font.h - 2, B + 12 + font.h), opt.xLabel, kBlack,
                         font);
    if (!opt.yLabel.empty())
        detail::drawTextVertical(img, std::max(2, L - 16 - yTickW - font.h),
                                 (T + B - detail::textWidth(opt.yLabel, font)) / 2, opt.yLabel,
                                 kBlack, font);
}

/// The legend in the corner of the plot area whose box would hide the fewest data pixels.
void drawLegendInEmptiestCorner(mrpt::img::CImage& img,
                                const std::vector<detail::LegendEntry>& legend, const PlotAxes& ax,
                                const detail::Font& lf)
{
    const auto [L, R, T, B] = pixelFrame(ax);
    const Eigen::Vector2i size = detail::legendSize(legend, lf);
    const int m = 8;
    const int xs0[2] = {L + m, R - m - size.x()}, ys0[2] = {T + m, B - m - size.y()};
    int bestX = xs0[1], bestY = ys0[0];
    long best = -1;
    for (const int cy : {ys0[0], ys0[1]})
        for (const int cx : {xs0[1], xs0[0]})
        {
            long covered = 0;
            for (int v = std::max(cy, T); v < std::min(cy + size.y(), B); v++)
                for (int u = std::max(cx, L); u < std::min(cx + size.x(), R); u++)
                {
                    const auto* p = img.ptr<std::uint8_t>(u, v);
                    covered += (p[0] != p[1] || p[1] != p[2] || p[0] < 200);  // data colour
                }
            if (best < 0 || covered < best)
            {
                best = covered;
                bestX = cx;
                bestY = cy;
            }
        }
    detail::drawLegend(img, bestX, bestY, legend, lf, kBlack, kWhite, 0.85, false);
}
}  // namespace

Eigen::Vector2d PlotAxes::toPixel(double x, double y) const
{
    return {left + (x - xMin) / (xMax - xMin) * (right - left),
            bottom - (y - yMin) / (yMax - yMin) * (bottom - top)};
}

mrpt::img::CImage plotSeries(const std::vector<PlotSeries>& series, const PlotOptions& opt,
                             PlotAxes* axesOut)
{
    const PlotAxes ax = fitAxes(series, opt);
    mrpt::img::CImage img(opt.width, opt.height, mrpt::img::CH_RGB);
    img.filledRectangle(0, 0, opt.width - 1, opt.height - 1, kWhite);
    const detail::Font font = detail::fontForWidth(std::max(opt.width, 700));
    const detail::Font small = {"6x13", 6, 13};
    const int yTickW = drawGridAndTicks(img, ax, font);
    const std::vector<detail::LegendEntry> legend = drawSeries(img, series, ax);
    drawAxisLabels(img, opt, ax, yTickW, font);
    if (opt.legend && !legend.empty())
        drawLegendInEmptiestCorner(img, legend, ax, opt.width < 500 ? small : font);
    if (axesOut) *axesOut = ax;
    return img;
}

mrpt::img::CImage plotTrajectoriesTopDown(const std::vector<TrajectoryLayer>& trajs,
                                          PlotOptions opt, PlotAxes* axesOut)
{
    if (opt.title.empty()) opt.title = "Trajectories (top view)";
    if (opt.xLabel.empty()) opt.xLabel = "x [m]";
    if (opt.yLabel.empty()) opt.yLabel = "y [m]";
    opt.equalAspect = true;
    std::vector<PlotSeries> series;
    for (std::size_t k = 0; k < trajs.size(); k++)
    {
        PlotSeries s;
        s.label = trajs[k].label;
        s.color = trajs[k].color ? *trajs[k].color : seriesColorOnLight(k);
        for (const auto& p : trajs[k].poses)
        {
            s.x.push_back(p.T.translation().x());
            s.y.push_back(p.T.translation().y());
        }
        series.push_back(std::move(s));
    }
    PlotAxes ax;
    mrpt::img::CImage img = plotSeries(series, opt, &ax);
    // Start of each trajectory: a disc with a white rim.
    for (const auto& s : series)
    {
        if (s.x.empty()) continue;
        const Eigen::Vector2d p = ax.toPixel(s.x.front(), s.y.front());
        detail::fillDisc(img, p.x(), p.y(), 6, kWhite);
        detail::fillDisc(img, p.x(), p.y(), 4.5, *s.color);
    }
    if (axesOut) *axesOut = ax;
    return img;
}

}  // namespace locus
