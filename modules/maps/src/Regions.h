#pragma once
// Deletion regions shared by the incremental k-d tree and the voxel hash map (private header).
// Each tells whether a bounding box [lo, hi] (float) is disjoint from the region (no point inside
// can be removed), covered by it (every point inside is removed), and whether one point is inside.
#include <locus/maps/SlidingWindow.h>

#include <algorithm>
#include <cmath>

namespace locus::detail
{
struct BoxRegion
{
    Eigen::AlignedBox3d b;
    bool disjoint(const float* lo, const float* hi) const
    {
        for (int a = 0; a < 3; a++)
            if (double(hi[a]) < b.min()[a] || double(lo[a]) > b.max()[a]) return true;
        return false;
    }
    bool covers(const float* lo, const float* hi) const
    {
        for (int a = 0; a < 3; a++)
            if (double(lo[a]) < b.min()[a] || double(hi[a]) > b.max()[a]) return false;
        return true;
    }
    bool contains(const float* p) const { return pointInBox(p[0], p[1], p[2], b); }
};

struct BallRegion
{
    Eigen::Vector3d c;
    double r2;
    bool disjoint(const float* lo, const float* hi) const
    {
        double d2 = 0;
        for (int a = 0; a < 3; a++)
        {
            const double g = std::max({double(lo[a]) - c[a], c[a] - double(hi[a]), 0.0});
            d2 += g * g;
        }
        return d2 > r2;
    }
    bool covers(const float* lo, const float* hi) const
    {
        double d2 = 0;
        for (int a = 0; a < 3; a++)
        {
            const double g =
                std::max(std::abs(double(lo[a]) - c[a]), std::abs(double(hi[a]) - c[a]));
            d2 += g * g;
        }
        return d2 <= r2;
    }
    bool contains(const float* p) const { return pointInBall(p[0], p[1], p[2], c, r2); }
};

/// Everything outside a kept box (the sliding window crop).
struct OutsideRegion
{
    BoxRegion keep;
    bool disjoint(const float* lo, const float* hi) const { return keep.covers(lo, hi); }
    bool covers(const float* lo, const float* hi) const { return keep.disjoint(lo, hi); }
    bool contains(const float* p) const { return !keep.contains(p); }
};

}  // namespace locus::detail
