#include <locus/common/Error.h>
#include <locus/simulation/CentreLine.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace locus::simulation
{
namespace
{
// 5-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr double kNodes[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                              0.9061798459386640};
constexpr double kWeights[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                0.2369268850561891, 0.2369268850561891};
}  // namespace

CentreLine::CentreLine(SmoothSteps heading, SmoothSteps pitch, double length, double origin)
    : heading_(std::move(heading)), pitch_(std::move(pitch)), length_(length), origin_(origin)
{
    if (!(length > 0) || origin < 0 || origin > length)
        throw Error("CentreLine: length " + std::to_string(length) + " and origin " +
                    std::to_string(origin) + " must satisfy 0 <= origin <= length, length > 0");
    const std::size_t n = static_cast<std::size_t>(std::ceil(length / kKnotStep)) + 1;
    knots_.resize(n);
    // Integrate outwards from the origin so that position(origin) is exactly zero.
    const std::size_t k0 = static_cast<std::size_t>(std::floor(origin / kKnotStep));
    knots_[k0] = -integrate(k0 * kKnotStep, origin);
    for (std::size_t k = k0 + 1; k < n; k++)
        knots_[k] = knots_[k - 1] + integrate((k - 1) * kKnotStep, k * kKnotStep);
    for (std::size_t k = k0; k-- > 0;)
        knots_[k] = knots_[k + 1] - integrate(k * kKnotStep, (k + 1) * kKnotStep);
}

Eigen::Vector3d CentreLine::tangentOf(double heading, double pitch)
{
    const double cg = std::cos(pitch);
    return {cg * std::cos(heading), cg * std::sin(heading), std::sin(pitch)};
}

Eigen::Vector3d CentreLine::tangent(double s) const
{
    return tangentOf(heading_.value(s), pitch_.value(s));
}

Eigen::Vector3d CentreLine::integrate(double s0, double s1) const
{
    if (s1 < s0) return -integrate(s1, s0);
    // Gauss-Legendre is exact to ~1e-13 where the profiles are analytic: split the interval at
    // the step boundaries, where they are only C2.
    Eigen::Vector3d total = Eigen::Vector3d::Zero();
    double a = s0;
    while (a < s1)
    {
        // Pieces of at most 0.25 m keep the error below 1e-12 m even on the steepest profile
        // steps (urban stair ramps: 1.2 m).
        const double b =
            std::min({s1, a + 0.25, heading_.nextBoundaryAfter(a), pitch_.nextBoundaryAfter(a)});
        const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (int i = 0; i < 5; i++) sum += kWeights[i] * tangent(mid + half * kNodes[i]);
        total += half * sum;
        a = b;
    }
    return total;
}

Eigen::Vector3d CentreLine::position(double s) const
{
    const double kf = std::floor(s / kKnotStep);
    const long kmax = static_cast<long>(knots_.size()) - 1;
    const long k = std::max(0L, std::min(kmax, static_cast<long>(kf)));
    return knots_[static_cast<std::size_t>(k)] + integrate(k * kKnotStep, s);
}

CentreLine::Point CentreLine::at(double s) const
{
    Point p;
    p.heading = heading_.eval(s);
    p.pitch = pitch_.eval(s);
    const double ct = std::cos(p.heading.v), st = std::sin(p.heading.v);
    const double cg = std::cos(p.pitch.v), sg = std::sin(p.pitch.v);
    p.tangent = {cg * ct, cg * st, sg};
    // dT/ds = dT/dtheta * theta' + dT/dgamma * gamma'
    p.curvature = Eigen::Vector3d(-cg * st, cg * ct, 0) * p.heading.d1 +
                  Eigen::Vector3d(-sg * ct, -sg * st, cg) * p.pitch.d1;
    p.position = position(s);
    return p;
}

}  // namespace locus::simulation
