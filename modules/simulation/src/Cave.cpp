// The cave world: an irregular tube whose radius, cross-section and centre-line vary smoothly,
// with large vertical changes.
#include <locus/simulation/Random.h>
#include <locus/simulation/TubeWorld.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "PseudoAngle.h"

namespace locus::simulation
{
namespace detail
{
void validate(const WorldParams& p);
}

namespace
{
constexpr double kDeg = M_PI / 180;
constexpr double kTwoPi = 2 * M_PI;

/// The cave's cross-section: r(s, phi) in polar coordinates around the axis, phi measured from
/// the left (horizontal) towards up. A noisy circle (angular modes k = 2..11 with amplitudes and
/// phases drifting along s, plus along-s roughness) cut by a floor plane with small bumps.
class CaveProfile
{
   public:
    CaveProfile(Rng& rng, double total, double floorDepth) : floorDepth_(floorDepth)
    {
        double s = 0;
        while (true)
        {
            s += rng.uniform(5, 25);
            const double w = rng.uniform(8, 20);
            const double target = rng.uniform(2.4, 5.5);
            if (s + w > total) break;
            radius_.addStepTo(s, w, target);
            s += w;
        }
        for (int k = 2; k <= 11; k++)
        {
            Mode m;
            m.k = k;
            const bool coarse = k <= 6;
            m.amp = coarse ? 0.11 / std::pow(k, 0.8) : 0.012;
            m.ampFreq = kTwoPi / rng.uniform(15, 40);
            m.ampPhase = rng.uniform(0, kTwoPi);
            m.twist = rng.sign() * kTwoPi / (coarse ? rng.uniform(20, 60) : rng.uniform(2, 6));
            m.wobbleFreq = kTwoPi / rng.uniform(10, 30);
            m.wobbleAmp = coarse ? 0.8 : 0.0;
            m.phase0 = rng.uniform(0, kTwoPi);
            modes_.push_back(m);
        }
        for (auto& a : along_) a = {kTwoPi / rng.uniform(3, 12), rng.uniform(0, kTwoPi)};
        for (auto& b : bumps_) b = {kTwoPi / rng.uniform(1.5, 5), rng.uniform(0, kTwoPi)};
    }

    double operator()(double s, double phi) const
    {
        double rel = 1.0;
        for (const Mode& m : modes_)
        {
            const double amp = m.amp * (0.6 + 0.4 * std::sin(m.ampFreq * s + m.ampPhase));
            const double psi = m.phase0 + m.twist * s + m.wobbleAmp * std::sin(m.wobbleFreq * s);
            rel += amp * std::cos(m.k * phi + psi);
        }
        for (const auto& a : along_) rel += 0.03 * std::sin(a[0] * s + a[1]);
        const double rWall = radius_.value(s) * rel;
        const double down = -std::sin(phi);
        if (down < 1e-6) return rWall;
        const double depth =
            floorDepth_ +
            0.025 * std::sin(bumps_[0][0] * s + bumps_[0][1]) * std::cos(2 * phi + bumps_[1][1]) +
            0.015 * std::sin(bumps_[1][0] * s + bumps_[2][1]);
        return std::min(rWall, depth / down);
    }

   private:
    struct Mode
    {
        int k;
        double amp, ampFreq, ampPhase, twist, wobbleFreq, wobbleAmp, phase0;
    };
    double floorDepth_;
    SmoothSteps radius_{3.2};
    std::vector<Mode> modes_;
    std::array<std::array<double, 2>, 3> along_{}, bumps_{};
};
}  // namespace

std::unique_ptr<TubeWorld> TubeWorld::cave(const WorldParams& params)
{
    detail::validate(params);
    constexpr double kAxisHeight = 1.0, kCellLength = 1.0;
    const double total = params.length + 2 * params.padding;
    const double origin = params.padding;
    Rng rng = Rng::stream(params.seed, "world/cave");

    // Bends of 10..45 deg, curvature <= 0.07 m^-1; climbs and descents up to 15 deg held for
    // 10..50 m (vertical curvature <= 0.05 m^-1), so the mitred cells stay well-formed for radii
    // up to ~8 m.
    SmoothSteps heading(0.0), pitch(0.0);
    for (double s = origin + 10;;)
    {
        s += rng.uniform(0, 15);
        const double delta = rng.sign() * rng.uniform(10, 45) * kDeg;
        const double w = std::max(rng.uniform(15, 40), 2 * std::abs(delta) / 0.07);
        if (s + w > total) break;
        heading.addStep(s, w, delta);
        s += w;
    }
    for (double s = origin + 10;;)
    {
        s += rng.uniform(10, 50);
        const double target = rng.uniform() < 0.25 ? 0.0 : rng.uniform(-15, 15) * kDeg;
        const double w =
            std::max(rng.uniform(15, 30), 2 * std::abs(target - pitch.endValue()) / 0.05);
        if (s + w > total) break;
        pitch.addStepTo(s, w, target);
        s += w;
    }
    const CaveProfile profile(rng, total, kAxisHeight + params.pathHeight);

    CentreLine line(heading, pitch, total, origin);
    std::unique_ptr<TubeWorld> w(
        new TubeWorld(std::move(line), origin + params.length, params.pathHeight, false));
    w->axisHeight_ = kAxisHeight;
    w->buildCells(kCellLength);

    // Radius table: one row per knot, in the knot's cell frame; the profile is defined in the
    // up-aligned frame (B horizontal, N up) so that the floor stays at the bottom whatever the
    // rotation-minimising frame has accumulated.
    const std::size_t n = w->cells_.size();
    constexpr int K = kBins;
    w->table_.assign((n + 1) * (K + 1), 0.0f);
    std::vector<Eigen::Vector2d> dirs(K + 1);
    for (int j = 0; j <= K; j++) dirs[j] = detail::pseudoAngleDirection(4.0 * j / K);
    for (std::size_t k = 0; k <= n; k++)
    {
        const Cell& c = w->cells_[std::min(k, n - 1)];
        const double s = k == n ? total : c.s0;
        const Eigen::Vector3d bUp = Eigen::Vector3d::UnitZ().cross(c.T).normalized();
        const Eigen::Vector3d nUp = c.T.cross(bUp);
        float* row = &w->table_[k * (K + 1)];
        for (int j = 0; j < K; j++)
        {
            const Eigen::Vector3d v = dirs[j].x() * c.B + dirs[j].y() * c.N;
            row[j] = static_cast<float>(profile(s, std::atan2(v.dot(nUp), v.dot(bUp))));
        }
        row[K] = row[0];
    }
    // Per-cell shell bounds and slope bound of the residual g = r - R along a unit ray.
    for (std::size_t k = 0; k < n; k++)
    {
        Cell& c = w->cells_[k];
        const float* r0 = &w->table_[k * (K + 1)];
        const float* r1 = r0 + (K + 1);
        float lo = r0[0], hi = r0[0];
        double dPhi = 0, dS = 0;
        for (int j = 0; j < K; j++)
        {
            lo = std::min({lo, r0[j], r1[j]});
            hi = std::max({hi, r0[j], r1[j]});
            const double ang = std::acos(std::clamp(dirs[j].dot(dirs[j + 1]), -1.0, 1.0));
            dPhi = std::max(
                {dPhi, std::abs(r0[j + 1] - r0[j]) / ang, std::abs(r1[j + 1] - r1[j]) / ang});
            dS = std::max(dS, static_cast<double>(std::abs(r1[j] - r0[j])));
        }
        c.rMin = lo;
        c.rMax = hi;
        c.lip = static_cast<float>(1.25 * (1.0 + dPhi / lo + dS / c.len));
    }
    w->assignFeatures();
    return w;
}

}  // namespace locus::simulation
