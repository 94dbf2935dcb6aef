#include <locus/common/Error.h>
#include <locus/simulation/TubeWorld.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "PseudoAngle.h"

namespace locus::simulation
{
namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Exit root of the circle y^2 + z^2 = r^2 for (y, z) = (oy, oz) + t (dy, dz), or +inf when the
/// ray is parallel to the axis or misses the circle.
double circleExit(double oy, double oz, double dy, double dz, double r)
{
    const double a = dy * dy + dz * dz;
    if (a < 1e-18) return kInf;
    const double b = oy * dy + oz * dz;
    const double c = oy * oy + oz * oz - r * r;
    const double disc = b * b - a * c;
    if (disc < 0) return kInf;
    return (-b + std::sqrt(disc)) / a;
}
}  // namespace

/// A ray expressed in a cell's coordinates: y along B, z along N relative to the tube axis (the
/// path polyline lifted by axisHeight), and the signed distances to the cell's two mitre planes,
/// all linear in t.
struct TubeWorld::LocalRay
{
    double oy, oz, dy, dz;  ///< (y, z) = (oy, oz) + t (dy, dz)
    double zPath;           ///< z of the ray origin relative to the path (not the axis)
    double ds0, ds1;        ///< distance past the start plane: ds0 + t ds1
    double de0, de1;        ///< distance before the end plane: de0 + t de1
};

TubeWorld::TubeWorld(CentreLine line, double robotEnd, double pathHeight, bool analytic)
    : World(std::move(line), robotEnd, pathHeight), analytic_(analytic)
{
}

void TubeWorld::buildCells(double cellLength)
{
    const double total = line_.length();
    const std::size_t n =
        std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(total / cellLength)));
    const double len = total / static_cast<double>(n);
    std::vector<Eigen::Vector3d> knots(n + 1);
    for (std::size_t k = 0; k <= n; k++) knots[k] = line_.position(static_cast<double>(k) * len);
    cells_.assign(n, Cell{});
    for (std::size_t k = 0; k < n; k++)
    {
        Cell& c = cells_[k];
        c.c0 = knots[k];
        c.c1 = knots[k + 1];
        c.len = (c.c1 - c.c0).norm();
        c.T = (c.c1 - c.c0) / c.len;
        c.s0 = static_cast<double>(k) * len;
        if (k == 0)
        {
            // Up-aligned first frame: B horizontal to the left, N up.
            c.B = Eigen::Vector3d::UnitZ().cross(c.T).normalized();
            c.N = c.T.cross(c.B);
        }
        else
        {
            // Minimal rotation from the previous segment (a rotation-minimising frame).
            const Cell& p = cells_[k - 1];
            const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(p.T, c.T);
            c.B = q * p.B;
            c.B = (c.B - c.B.dot(c.T) * c.T).normalized();
            c.N = c.T.cross(c.B);
        }
    }
    for (std::size_t k = 0; k < n; k++)
    {
        Cell& c = cells_[k];
        c.mStart = k == 0 ? c.T : (cells_[k - 1].T + c.T).normalized();
        c.mEnd = k + 1 == n ? c.T : (c.T + cells_[k + 1].T).normalized();
    }
}

void TubeWorld::assignFeatures()
{
    std::vector<std::vector<std::uint32_t>> perCell(cells_.size());
    const double cellLen = line_.length() / static_cast<double>(cells_.size());
    for (std::uint32_t i = 0; i < features_.size(); i++)
    {
        const Feature& f = features_[i];
        const double extent = f.halfSize.norm() + 0.01;
        // The feature is attached near the path: find its arc length by projecting on cells.
        double sBest = 0, dBest = kInf;
        for (std::size_t k = 0; k < cells_.size(); k++)
        {
            const Cell& c = cells_[k];
            const double u = std::clamp((f.centre - c.c0).dot(c.T), 0.0, c.len);
            const double d = (f.centre - (c.c0 + u * c.T)).norm();
            if (d < dBest)
            {
                dBest = d;
                sBest = c.s0 + u;
            }
        }
        const long k0 = static_cast<long>(std::floor((sBest - extent) / cellLen)) - 1;
        const long k1 = static_cast<long>(std::floor((sBest + extent) / cellLen)) + 1;
        for (long k = std::max(0L, k0);
             k <= std::min<long>(k1, static_cast<long>(cells_.size()) - 1); k++)
            perCell[static_cast<std::size_t>(k)].push_back(i);
    }
    cellFeatures_.clear();
    for (std::size_t k = 0; k < cells_.size(); k++)
    {
        cells_[k].featBegin = static_cast<std::uint32_t>(cellFeatures_.size());
        cellFeatures_.insert(cellFeatures_.end(), perCell[k].begin(), perCell[k].end());
        cells_[k].featEnd = static_cast<std::uint32_t>(cellFeatures_.size());
    }
}

bool TubeWorld::rayFeature(const Feature& f, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                           double& t, Eigen::Vector3d& n)
{
    const Eigen::Vector3d ob = f.axes.transpose() * (o - f.centre);
    const Eigen::Vector3d db = f.axes.transpose() * d;
    double tNear = -kInf, tFar = kInf;
    int axis = -1;
    for (int i = 0; i < 3; i++)
    {
        if (std::abs(db[i]) < 1e-15)
        {
            if (std::abs(ob[i]) > f.halfSize[i]) return false;
            continue;
        }
        double ta = (-f.halfSize[i] - ob[i]) / db[i], tb = (f.halfSize[i] - ob[i]) / db[i];
        if (ta > tb) std::swap(ta, tb);
        if (ta > tNear)
        {
            tNear = ta;
            axis = i;
        }
        tFar = std::min(tFar, tb);
        if (tNear > tFar) return false;
    }
    if (tNear < 0 || axis < 0) return false;  // origin inside the box, or box behind the ray
    t = tNear;
    n = f.axes.col(axis) * (db[axis] > 0 ? -1.0 : 1.0);
    return true;
}

double TubeWorld::caveResidual(std::size_t k, double y, double z, double lambda) const
{
    const double r = std::sqrt(y * y + z * z);
    const double col = detail::pseudoAngle(y, z) * (kBins / 4.0);
    const int i = std::min(kBins - 1, static_cast<int>(col));
    const double f = col - i;
    const float* r0 = &table_[k * (kBins + 1)];
    const float* r1 = r0 + (kBins + 1);
    const double a = r0[i] + f * (r0[i + 1] - r0[i]);
    const double b = r1[i] + f * (r1[i + 1] - r1[i]);
    return r - (a + lambda * (b - a));
}

Eigen::Vector2d TubeWorld::caveGradient(std::size_t k, double y, double z, double lambda) const
{
    // g = r - R(pa, lambda): grad r = (y, z) / r and grad pa = (-z, y) / (|y| + |z|)^2 (the
    // same in every quadrant of the diamond pseudo-angle); R is linear in pa within a bin.
    const double r = std::sqrt(y * y + z * z), S = std::abs(y) + std::abs(z);
    if (r < 1e-9) return {0, 0};
    const double col = detail::pseudoAngle(y, z) * (kBins / 4.0);
    const int i = std::min(kBins - 1, static_cast<int>(col));
    const float* r0 = &table_[k * (kBins + 1)];
    const float* r1 = r0 + (kBins + 1);
    const double dRdPa =
        (kBins / 4.0) * ((1 - lambda) * (r0[i + 1] - r0[i]) + lambda * (r1[i + 1] - r1[i]));
    const double q = dRdPa / (S * S);
    return {y / r + q * z, z / r - q * y};
}

bool TubeWorld::insideTunnelSection(const Cell& c, const Eigen::Vector3d& p) const
{
    const Eigen::Vector3d v = p - c.c0;
    const double y = v.dot(c.B), zp = v.dot(c.N), z = zp - axisHeight_;
    return zp > -pathHeight_ && y * y + z * z < shape_.radius * shape_.radius;
}

RayStart TubeWorld::locate(const Eigen::Vector3d& p, double sHint) const
{
    RayStart out;
    out.point = p;
    const double cellLen = line_.length() / static_cast<double>(cells_.size());
    long k = std::clamp(static_cast<long>(std::floor(sHint / cellLen)), 0L,
                        static_cast<long>(cells_.size()) - 1);
    for (int iter = 0; iter < 64; iter++)
    {
        const Cell& c = cells_[static_cast<std::size_t>(k)];
        if ((p - c.c0).dot(c.mStart) < 0 && k > 0)
        {
            k--;
            continue;
        }
        if ((p - c.c1).dot(c.mEnd) > 0 && k + 1 < static_cast<long>(cells_.size()))
        {
            k++;
            continue;
        }
        break;
    }
    const std::size_t ku = static_cast<std::size_t>(k);
    const Cell& c = cells_[ku];
    out.cell = ku;
    if ((p - c.c0).dot(c.mStart) < 0 || (p - c.c1).dot(c.mEnd) > 0) return out;  // past a cap
    if (analytic_)
    {
        if (!insideTunnelSection(c, p)) return out;
    }
    else
    {
        std::size_t kc = ku;
        out.cached = caveResidualAt(p, kc);
        if (!(out.cached < 0) || kc != ku) return out;
    }
    for (std::uint32_t j = c.featBegin; j < c.featEnd; j++)
    {
        const Feature& f = features_[cellFeatures_[j]];
        const Eigen::Vector3d b = f.axes.transpose() * (p - f.centre);
        if ((b.cwiseAbs() - f.halfSize).maxCoeff() < 0) return out;
    }
    out.inFreeSpace = true;
    return out;
}

bool TubeWorld::tunnelSectionHit(const Cell& c, const LocalRay& r, double t0, double t1,
                                 double& tHit, Eigen::Vector3d& normal, float& refl) const
{
    // Exit of the circular cylinder and entry into the floor plane, in closed form.
    const double tc = circleExit(r.oy, r.oz, r.dy, r.dz, shape_.radius);
    double tf = kInf;
    if (r.dz < -1e-15) tf = (-pathHeight_ - r.zPath) / r.dz;
    const double t = std::min(tc, tf);
    if (!(t <= t1)) return false;
    tHit = std::max(t, t0);
    if (tc <= tf)
    {
        const double y = r.oy + tHit * r.dy, z = r.oz + tHit * r.dz;
        normal = -(y * c.B + z * c.N) / shape_.radius;
        refl = 0.45f;
    }
    else
    {
        normal = c.N;
        refl = 0.30f;
    }
    return true;
}

double TubeWorld::caveResidualAt(const Eigen::Vector3d& p, std::size_t& k) const
{
    // Walk to the cell whose mitre planes enclose p; far outside the tube (beyond the radius of
    // curvature) adjacent wedges overlap or leave gaps: that is rock.
    int moved = 0;
    const std::size_t n = cells_.size();
    for (std::size_t guard = 0; guard <= n; guard++)
    {
        const Cell& c = cells_[k];
        const Eigen::Vector3d v = p - c.c0;
        const double ds = v.dot(c.mStart);
        if (ds < 0)
        {
            if (k == 0) return -ds;  // past the start cap
            if (moved > 0) return 1.0;
            moved = -1;
            k--;
            continue;
        }
        const double de = (c.c1 - p).dot(c.mEnd);
        if (de < 0)
        {
            if (k + 1 == n) return -de;  // past the end cap
            if (moved < 0) return 1.0;
            moved = +1;
            k++;
            continue;
        }
        return caveResidual(k, v.dot(c.B), v.dot(c.N) - axisHeight_, ds / std::max(1e-12, ds + de));
    }
    return 1.0;
}

bool TubeWorld::castCave(const RayStart& from, const Eigen::Vector3d& dir, double maxRange,
                         RayHit& hit) const
{
    // Sphere-tracing-like march of the residual g = r - R(s, phi) (negative in free space),
    // with steps of -g / 1.5 (at least 5 cm), lengthened up to 3x towards the secant estimate
    // of the root, then Illinois refinement of the first sign change. The step factor is not a
    // strict Lipschitz bound of the tabulated surface (whose worst slopes, at floor corners,
    // would make every step tiny) but the cave has no features thinner than ~0.5 m: the tests
    // check the casts against a 1 cm march of point membership.
    constexpr double kStepFactor = 1 / 1.5, kMinStep = 0.05, kSecant = 3.0;
    const Eigen::Vector3d& o = from.point;
    std::size_t k = from.cell;
    double t = 0, g = from.cached;  // the residual at the origin, from locate()
    double tp = 0, gp = g;
    double ta = 0, ga = g, tb = 0, gb = g;
    bool bracketed = g >= 0;
    while (!bracketed && t < maxRange)
    {
        double step = std::max(-g * kStepFactor, kMinStep);
        if (t > tp && g > gp)
            step = std::max(step, std::min(kSecant * step, 0.9 * (-g * (t - tp) / (g - gp))));
        const double tn = std::min(maxRange, t + step);
        const double gn = caveResidualAt(o + tn * dir, k);
        if (gn >= 0)
        {
            ta = t;
            ga = g;
            tb = tn;
            gb = gn;
            bracketed = true;
            break;
        }
        tp = t;
        gp = g;
        t = tn;
        g = gn;
    }
    if (!bracketed) return false;
    double tr = tb;
    if (ga < 0)
    {
        // Illinois (modified regula falsi) on [ta, tb], g(ta) < 0 <= g(tb).
        int side = 0;
        for (int it = 0; it < 60 && tb - ta > 1e-7; it++)
        {
            tr = (ta * gb - tb * ga) / (gb - ga);
            const double gt = caveResidualAt(o + tr * dir, k);
            if (gt >= 0)
            {
                tb = tr;
                gb = gt;
                if (side == +1) ga *= 0.5;
                side = +1;
            }
            else
            {
                ta = tr;
                ga = gt;
                if (side == -1) gb *= 0.5;
                side = -1;
            }
            if (std::abs(gt) < 1e-6) break;
        }
    }
    else
    {
        tr = ta;
    }
    hit.range = tr;
    hit.reflectivity = 0.35f;
    // Normal: minus the gradient of the residual across the section; the caps are planes.
    const Eigen::Vector3d p = o + tr * dir;
    caveResidualAt(p, k);
    const Cell& c = cells_[k];
    const Eigen::Vector3d v = p - c.c0;
    const double ds = v.dot(c.mStart), de = (c.c1 - p).dot(c.mEnd);
    if (k == 0 && ds < 1e-5)
    {
        hit.normal = c.mStart;
        return true;
    }
    if (k + 1 == cells_.size() && de < 1e-5)
    {
        hit.normal = -c.mEnd;
        return true;
    }
    const double y = v.dot(c.B), z = v.dot(c.N) - axisHeight_;
    const double lambda = std::clamp(ds / std::max(1e-12, ds + de), 0.0, 1.0);
    const Eigen::Vector2d g2 = caveGradient(k, y, z, lambda);
    const Eigen::Vector3d grad = g2.x() * c.B + g2.y() * c.N;
    const double gn = grad.norm();
    hit.normal = gn > 1e-12 ? Eigen::Vector3d(-grad / gn)
                            : Eigen::Vector3d(-(y * c.B + z * c.N).normalized());
    if (hit.normal.dot(dir) > 0) hit.normal = -hit.normal;
    return true;
}

bool TubeWorld::castRay(const RayStart& from, const Eigen::Vector3d& dir, double maxRange,
                        RayHit& hit) const
{
    if (!from.inFreeSpace) return false;
    if (!analytic_) return castCave(from, dir, maxRange, hit);
    const Eigen::Vector3d& o = from.point;
    std::size_t k = from.cell;
    double t = 0;
    double tFeat = kInf;
    Eigen::Vector3d nFeat = Eigen::Vector3d::UnitZ();
    float reflFeat = 0;
    for (std::size_t guard = 0; guard <= cells_.size(); guard++)
    {
        const Cell& c = cells_[k];
        // Where the ray leaves the cell through one of its mitre planes.
        double tExit = kInf;
        int next = 0;
        const double dEnd = dir.dot(c.mEnd), dStart = dir.dot(c.mStart);
        const Eigen::Vector3d v = o - c.c0;
        const double ds0 = v.dot(c.mStart), de0 = (c.c1 - o).dot(c.mEnd);
        if (dEnd > 1e-15)
        {
            tExit = de0 / dEnd;
            next = +1;
        }
        if (dStart < -1e-15)
        {
            const double ts = -ds0 / dStart;
            if (ts < tExit)
            {
                tExit = ts;
                next = -1;
            }
        }
        tExit = std::max(tExit, t);
        for (std::uint32_t j = c.featBegin; j < c.featEnd; j++)
        {
            double tf;
            Eigen::Vector3d nf;
            const Feature& f = features_[cellFeatures_[j]];
            if (rayFeature(f, o, dir, tf, nf) && tf < tFeat)
            {
                tFeat = tf;
                nFeat = nf;
                reflFeat = f.reflectivity;
            }
        }
        const double tLimit = std::min({tExit, maxRange, tFeat});
        LocalRay r;
        r.oy = v.dot(c.B);
        r.zPath = v.dot(c.N);
        r.oz = r.zPath - axisHeight_;
        r.dy = dir.dot(c.B);
        r.dz = dir.dot(c.N);
        r.ds0 = ds0;
        r.ds1 = dStart;
        r.de0 = de0;
        r.de1 = -dEnd;
        double tSec;
        Eigen::Vector3d nSec;
        float reflSec;
        if (tunnelSectionHit(c, r, t, tLimit, tSec, nSec, reflSec))
        {
            if (tSec > maxRange) return false;
            hit.range = tSec;
            hit.normal = nSec;
            hit.reflectivity = reflSec;
            return true;
        }
        if (tFeat <= std::min(tExit, maxRange))
        {
            hit.range = tFeat;
            hit.normal = nFeat;
            hit.reflectivity = reflFeat;
            return true;
        }
        if (tExit >= maxRange) return false;
        const bool cap = (next > 0 && k + 1 == cells_.size()) || (next < 0 && k == 0) || next == 0;
        if (cap)
        {
            hit.range = tExit;
            hit.normal = next > 0 ? Eigen::Vector3d(-c.mEnd) : Eigen::Vector3d(c.mStart);
            hit.reflectivity = 0.4f;
            return true;
        }
        k = next > 0 ? k + 1 : k - 1;
        t = tExit;
    }
    return false;
}

}  // namespace locus::simulation
