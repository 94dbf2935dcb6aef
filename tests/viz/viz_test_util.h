#pragma once
// Pixel helpers for the visualisation tests.
#include <gtest/gtest.h>
#include <mrpt/img/CImage.h>
#include <mrpt/img/TColor.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <string>

namespace locus::test
{
/// RGB of pixel (x, y) (CImage stores BGR).
inline mrpt::img::TColor rgbAt(const mrpt::img::CImage& img, int x, int y)
{
    const auto* p = img.ptr<std::uint8_t>(x, y);
    return {p[2], p[1], p[0]};
}

inline bool sameRgb(const mrpt::img::TColor& a, const mrpt::img::TColor& b, int tol = 0)
{
    return std::abs(int(a.R) - int(b.R)) <= tol && std::abs(int(a.G) - int(b.G)) <= tol &&
           std::abs(int(a.B) - int(b.B)) <= tol;
}

inline std::string str(const mrpt::img::TColor& c)
{
    return "(" + std::to_string(c.R) + "," + std::to_string(c.G) + "," + std::to_string(c.B) + ")";
}

/// True if some pixel within `radius` of (x, y) has colour c.
inline bool colorNear(const mrpt::img::CImage& img, int x, int y, const mrpt::img::TColor& c,
                      int radius = 1, int tol = 0)
{
    for (int dy = -radius; dy <= radius; dy++)
        for (int dx = -radius; dx <= radius; dx++)
        {
            const int u = x + dx, v = y + dy;
            if (u < 0 || v < 0 || u >= int(img.getWidth()) || v >= int(img.getHeight())) continue;
            if (sameRgb(rgbAt(img, u, v), c, tol)) return true;
        }
    return false;
}

struct PixelStats
{
    double fractionNotBackground = 0;  ///< pixels that differ from the background colour
    std::size_t distinctColours = 0;   ///< (capped at 5000)
    double lumaStd = 0;                ///< standard deviation of the luma
};

inline PixelStats pixelStats(const mrpt::img::CImage& img, const mrpt::img::TColor& background)
{
    PixelStats s;
    std::set<std::uint32_t> colours;
    double sum = 0, sum2 = 0;
    std::size_t differ = 0;
    const std::size_t n = img.getWidth() * img.getHeight();
    for (int y = 0; y < int(img.getHeight()); y++)
        for (int x = 0; x < int(img.getWidth()); x++)
        {
            const auto c = rgbAt(img, x, y);
            if (!sameRgb(c, background)) differ++;
            if (colours.size() < 5000) colours.insert(c.R << 16 | c.G << 8 | c.B);
            const double l = 0.299 * c.R + 0.587 * c.G + 0.114 * c.B;
            sum += l;
            sum2 += l * l;
        }
    s.fractionNotBackground = double(differ) / n;
    s.distinctColours = colours.size();
    const double m = sum / n;
    s.lumaStd = std::sqrt(std::max(0.0, sum2 / n - m * m));
    return s;
}

/// Centroid of the pixels of colour c (within tol); returns the count.
inline std::size_t centroidOf(const mrpt::img::CImage& img, const mrpt::img::TColor& c, double& cx,
                              double& cy, int tol = 0)
{
    std::size_t n = 0;
    cx = cy = 0;
    for (int y = 0; y < int(img.getHeight()); y++)
        for (int x = 0; x < int(img.getWidth()); x++)
            if (sameRgb(rgbAt(img, x, y), c, tol))
            {
                cx += x + 0.5;
                cy += y + 0.5;
                n++;
            }
    if (n)
    {
        cx /= n;
        cy /= n;
    }
    return n;
}

}  // namespace locus::test
