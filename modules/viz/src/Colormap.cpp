#include <locus/viz/Colormap.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace locus
{
namespace
{
struct Anchor
{
    double t;
    double r, g, b;
};
// Anchors of the viridis colour map (van der Walt and Smith, 2015), interpolated linearly.
constexpr std::array<Anchor, 9> kViridis = {{{0.000, 68, 1, 84},
                                             {0.125, 71, 44, 122},
                                             {0.250, 59, 81, 139},
                                             {0.375, 44, 113, 142},
                                             {0.500, 33, 144, 141},
                                             {0.625, 39, 173, 129},
                                             {0.750, 92, 200, 99},
                                             {0.875, 170, 220, 50},
                                             {1.000, 253, 231, 37}}};

std::uint8_t toByte(double v)
{
    return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}
}  // namespace

mrpt::img::TColor colormapViridis(double t)
{
    if (!std::isfinite(t)) t = 0;
    t = std::clamp(t, 0.0, 1.0);
    std::size_t k = 1;
    while (k + 1 < kViridis.size() && kViridis[k].t < t) k++;
    const Anchor& a = kViridis[k - 1];
    const Anchor& b = kViridis[k];
    const double w = (t - a.t) / (b.t - a.t);
    return {toByte(a.r + w * (b.r - a.r)), toByte(a.g + w * (b.g - a.g)),
            toByte(a.b + w * (b.b - a.b))};
}

mrpt::img::TColor colormapMap(double t)
{
    if (!std::isfinite(t)) t = 0;
    return colormapViridis(0.2 + 0.8 * std::clamp(t, 0.0, 1.0));
}

mrpt::img::TColor trajectoryColorOnDark(std::size_t i)
{
    static const std::array<mrpt::img::TColor, 6> palette = {{{255, 48, 48},
                                                              {255, 255, 255},
                                                              {255, 150, 0},
                                                              {255, 64, 255},
                                                              {0, 200, 255},
                                                              {255, 200, 200}}};
    return palette[i % palette.size()];
}

mrpt::img::TColor seriesColorOnLight(std::size_t i)
{
    static const std::array<mrpt::img::TColor, 8> palette = {{{31, 119, 180},
                                                              {214, 39, 40},
                                                              {44, 160, 44},
                                                              {255, 127, 14},
                                                              {148, 103, 189},
                                                              {0, 0, 0},
                                                              {140, 86, 75},
                                                              {227, 119, 194}}};
    return palette[i % palette.size()];
}

}  // namespace locus
