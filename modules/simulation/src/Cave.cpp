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

/// The cave's cross-section around its ideal axis (kAxisHeight above the path, straight up), phi
/// measured from the left (horizontal) towards up: a noisy circle (angular modes k = 2..11 with
/// amplitudes and phases drifting along s, plus along-s roughness) cut by a floor plane with
/// small bumps.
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

    /// Noisy wall radius around the ideal axis.
    double wall(double s, double phi) const
    {
        double rel = 1.0;
        for (const Mode& m : modes_)
        {
            const double amp = m.amp * (0.6 + 0.4 * std::sin(m.ampFreq * s + m.ampPhase));
            const double psi = m.phase0 + m.twist * s + m.wobbleAmp * std::sin(m.wobbleFreq * s);
            rel += amp * std::cos(m.k * phi + psi);
        }
        for (const auto& a : along_) rel += 0.03 * std::sin(a[0] * s + a[1]);
        return radius_.value(s) * rel;
    }
    /// Depth of the floor plane below the ideal axis, with bumps of a couple of centimetres.
    double floor(double s, double phi) const
    {
        return floorDepth_ +
               0.012 * std::sin(bumps_[0][0] * s + bumps_[0][1]) *
                   std::cos(2 * phi + bumps_[1][1]) +
               0.008 * std::sin(bumps_[1][0] * s + bumps_[2][1]);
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

    // Radius table: one row per knot, in polar coordinates around the cells' axis (the path
    // polyline lifted along the rotation-minimising N, continuous across mitre planes). The
    // section itself is defined around the ideal axis, lifted straight up (up-aligned frame),
    // so that the floor stays under the robot whatever roll the rotation-minimising frame has
    // accumulated: each table entry is the distance from the cell axis to that surface.
    const std::size_t n = w->cells_.size();
    constexpr int K = kBins;
    w->table_.assign((n + 1) * (K + 1), 0.0f);
    std::vector<Eigen::Vector2d> dirs(K + 1);
    for (int j = 0; j <= K; j++) dirs[j] = detail::pseudoAngleDirection(4.0 * j / K);
    for (std::size_t k = 0; k <= n; k++)
    {
        const Cell& c = w->cells_[std::min(k, n - 1)];
        const double s = k == n ? total : c.s0;
        const Eigen::Vector3d knot = k == n ? c.c1 : c.c0;
        const Eigen::Vector3d bUp = Eigen::Vector3d::UnitZ().cross(c.T).normalized();
        const Eigen::Vector3d nUp = c.T.cross(bUp);
        const Eigen::Vector3d e = (knot + kAxisHeight * c.N) - (knot + kAxisHeight * nUp);
        float* row = &w->table_[k * (K + 1)];
        for (int j = 0; j < K; j++)
        {
            const Eigen::Vector3d v = dirs[j].x() * c.B + dirs[j].y() * c.N;
            const double phiV = std::atan2(v.dot(nUp), v.dot(bUp));
            // Wall: |e + t v| = R(angle of e + t v), by fixed-point iteration (|e| is small).
            double t = profile.wall(s, phiV);
            const double ev = e.dot(v), ee = e.squaredNorm();
            for (int it = 0; it < 6; it++)
            {
                const Eigen::Vector3d d = e + t * v;
                const double rho = profile.wall(s, std::atan2(d.dot(nUp), d.dot(bUp)));
                t = -ev + std::sqrt(std::max(0.0, ev * ev - ee + rho * rho));
            }
            const double vn = v.dot(nUp);
            if (vn < -1e-9) t = std::min(t, (-profile.floor(s, phiV) - e.dot(nUp)) / vn);
            row[j] = static_cast<float>(t);
        }
        row[K] = row[0];
    }
    w->assignFeatures();
    return w;
}

}  // namespace locus::simulation
