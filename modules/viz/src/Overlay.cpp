#include "Overlay.h"

#include <locus/common/Error.h>
#include <locus/viz/ImageIO.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace locus::detail
{
Font fontForWidth(int imageWidth)
{
    if (imageWidth < 700) return {"6x13", 6, 13};
    if (imageWidth < 1100) return {"9x15", 9, 15};
    return {"10x20", 10, 20};
}

int textWidth(const std::string& s, const Font& f)
{
    return static_cast<int>(s.size()) * f.w;
}

void drawText(mrpt::img::CImage& img, int x, int y, const std::string& s,
              const mrpt::img::TColor& c, const Font& f)
{
    img.selectTextFont(f.name);
    img.textOut(x, y, s, c);
}

void drawTextVertical(mrpt::img::CImage& img, int x, int y, const std::string& s,
                      const mrpt::img::TColor& c, const Font& f)
{
    const int w = std::max(1, textWidth(s, f)), h = f.h;
    // Render horizontally on a black scratch image, then copy the lit pixels rotated by 90 deg.
    mrpt::img::CImage tmp(w, h, mrpt::img::CH_GRAY);
    tmp.filledRectangle(0, 0, w - 1, h - 1, mrpt::img::TColor(0, 0, 0));
    tmp.selectTextFont(f.name);
    tmp.textOut(0, 0, s, mrpt::img::TColor(255, 255, 255));
    for (int v = 0; v < h; v++)
    {
        const auto* row = tmp.ptrLine<std::uint8_t>(v);
        for (int u = 0; u < w; u++)
            if (row[u] > 127) img.setPixel(x + v, y + (w - 1 - u), c.R << 16 | c.G << 8 | c.B);
    }
}

void blendBox(mrpt::img::CImage& img, int x0, int y0, int x1, int y1, const mrpt::img::TColor& c,
              double alpha)
{
    const int W = static_cast<int>(img.getWidth()), H = static_cast<int>(img.getHeight());
    x0 = std::max(0, x0);
    y0 = std::max(0, y0);
    x1 = std::min(W - 1, x1);
    y1 = std::min(H - 1, y1);
    const double a = std::clamp(alpha, 0.0, 1.0);
    const double bgr[3] = {double(c.B), double(c.G), double(c.R)};  // CImage stores BGR
    for (int y = y0; y <= y1; y++)
    {
        auto* p = img.ptr<std::uint8_t>(x0, y);
        for (int x = x0; x <= x1; x++, p += 3)
            for (int k = 0; k < 3; k++)
                p[k] = static_cast<std::uint8_t>(std::lround((1 - a) * p[k] + a * bgr[k]));
    }
}

void drawPolyline(mrpt::img::CImage& img, const std::vector<Eigen::Vector2d>& pts,
                  const mrpt::img::TColor& c, int width)
{
    // Far-away vertices are clamped to a generous frame so the integer line code stays exact.
    const double lim = 4.0 * std::max(img.getWidth(), img.getHeight());
    auto ok = [&](const Eigen::Vector2d& p)
    {
        return std::isfinite(p.x()) && std::isfinite(p.y()) && std::abs(p.x()) < lim &&
               std::abs(p.y()) < lim;
    };
    if (pts.size() == 1 && ok(pts[0]))
    {
        fillDisc(img, pts[0].x(), pts[0].y(), 0.5 * width, c);
        return;
    }
    for (std::size_t i = 1; i < pts.size(); i++)
    {
        if (!ok(pts[i - 1]) || !ok(pts[i])) continue;
        img.line(static_cast<int>(std::floor(pts[i - 1].x())),
                 static_cast<int>(std::floor(pts[i - 1].y())),
                 static_cast<int>(std::floor(pts[i].x())), static_cast<int>(std::floor(pts[i].y())),
                 c, static_cast<unsigned>(std::max(1, width)));
    }
}

void fillDisc(mrpt::img::CImage& img, double cx, double cy, double radius,
              const mrpt::img::TColor& c)
{
    const int W = static_cast<int>(img.getWidth()), H = static_cast<int>(img.getHeight());
    const int x0 = std::max(0, static_cast<int>(std::floor(cx - radius)));
    const int x1 = std::min(W - 1, static_cast<int>(std::ceil(cx + radius)));
    const int y0 = std::max(0, static_cast<int>(std::floor(cy - radius)));
    const int y1 = std::min(H - 1, static_cast<int>(std::ceil(cy + radius)));
    const double r2 = radius * radius;
    for (int y = y0; y <= y1; y++)
    {
        auto* p = img.ptr<std::uint8_t>(0, y);
        for (int x = x0; x <= x1; x++)
        {
            const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
            if (dx * dx + dy * dy > r2) continue;
            p[3 * x] = c.B;
            p[3 * x + 1] = c.G;
            p[3 * x + 2] = c.R;
        }
    }
}

double niceStep(double rough)
{
    if (!(rough > 0) || !std::isfinite(rough)) return 1.0;
    const double p = std::pow(10.0, std::floor(std::log10(rough)));
    for (const double m : {1.0, 2.0, 5.0, 10.0})
        if (m * p >= rough * (1 - 1e-9)) return m * p;
    return 10.0 * p;
}

std::string formatTick(double v, double step)
{
    int decimals = 0;
    if (step > 0 && std::isfinite(step))
        decimals = std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 9);
    if (std::abs(v) < 0.5 * step) v = 0;  // no "-0"
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
    return buf;
}

Eigen::Vector2i legendSize(const std::vector<LegendEntry>& entries, const Font& f)
{
    if (entries.empty()) return {0, 0};
    const int pad = f.h / 2, swatch = 3 * f.w, rowH = f.h + f.h / 3;
    int maxText = 0;
    for (const auto& e : entries) maxText = std::max(maxText, textWidth(e.label, f));
    return {pad + swatch + f.w + maxText + pad,
            pad + static_cast<int>(entries.size()) * rowH - (rowH - f.h) + pad};
}

int drawLegend(mrpt::img::CImage& img, int x, int y, const std::vector<LegendEntry>& entries,
               const Font& f, const mrpt::img::TColor& text, const mrpt::img::TColor& background,
               double alpha, bool alignRight)
{
    if (entries.empty()) return 0;
    const int pad = f.h / 2, swatch = 3 * f.w, rowH = f.h + f.h / 3;
    const Eigen::Vector2i size = legendSize(entries, f);
    const int boxW = size.x(), boxH = size.y();
    const int x0 = alignRight ? x - boxW : x;
    blendBox(img, x0, y, x0 + boxW - 1, y + boxH - 1, background, alpha);
    for (std::size_t i = 0; i < entries.size(); i++)
    {
        const int ty = y + pad + static_cast<int>(i) * rowH;
        const int my = ty + f.h / 2;
        const auto& e = entries[i];
        if (e.square)
            img.filledRectangle(x0 + pad, ty + 1, x0 + pad + swatch - 1, ty + f.h - 2, e.color);
        else
            img.filledRectangle(x0 + pad, my - 1, x0 + pad + swatch - 1, my + 1, e.color);
        drawText(img, x0 + pad + swatch + f.w, ty, e.label, text, f);
    }
    return boxH;
}

}  // namespace locus::detail

namespace locus
{
void saveImage(const mrpt::img::CImage& img, const std::string& path)
{
    bool ok = false;
    try
    {
        ok = img.saveToFile(path);
    }
    catch (const std::exception& e)
    {
        const std::string m = e.what();
        throw Error(path + ": cannot write image: " + m.substr(0, m.find('\n')));
    }
    if (!ok) throw Error(path + ": cannot write image (missing directory or no permission?)");
}

}  // namespace locus
