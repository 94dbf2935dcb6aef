#pragma once
// "Diamond" pseudo-angle: a monotone, division-only stand-in for atan2 used to index the cave's
// radius tables (internal to the simulation module).
#include <Eigen/Core>
#include <cmath>

namespace locus::simulation::detail
{
/// Pseudo-angle of (y, z) in [0, 4): 0 along +y, 1 along +z, 2 along -y, 3 along -z.
inline double pseudoAngle(double y, double z)
{
    const double ay = std::abs(y), az = std::abs(z), sum = ay + az;
    if (sum <= 0) return 0;
    if (z >= 0) return y >= 0 ? z / sum : 1.0 + ay / sum;
    return y < 0 ? 2.0 + az / sum : 3.0 + y / sum;
}

/// Unit direction (y, z) whose pseudo-angle is pa (inverse of pseudoAngle).
inline Eigen::Vector2d pseudoAngleDirection(double pa)
{
    pa = std::fmod(pa, 4.0);
    if (pa < 0) pa += 4.0;
    const int q = static_cast<int>(pa);
    const double u = pa - q;
    Eigen::Vector2d d;
    switch (q)
    {
        case 0:
            d = {1 - u, u};
            break;
        case 1:
            d = {-u, 1 - u};
            break;
        case 2:
            d = {-(1 - u), -u};
            break;
        default:
            d = {u, -(1 - u)};
            break;
    }
    return d.normalized();
}

}  // namespace locus::simulation::detail
