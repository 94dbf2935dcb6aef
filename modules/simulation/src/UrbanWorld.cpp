#include <locus/common/Error.h>
#include <locus/simulation/Random.h>
#include <locus/simulation/UrbanWorld.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace locus::simulation
{
namespace detail
{
void validate(const WorldParams& p);
}

namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kCorridorWidth = 2.4, kCorridorHeight = 2.8;
constexpr double kRise = 0.17, kTread = 0.28, kLanding = 1.0, kPitchRamp = 1.2;
constexpr double kMargin = 0.5;     // minimum gap between non-consecutive modules
constexpr double kClearance = 1.3;  // obstacles keep this far from the path
constexpr double kEps = 1e-7;

/// int_0^1 f(S(u)) du by composite 5-point Gauss-Legendre (200 panels).
template <class F>
double integrateOverStep(F f)
{
    constexpr double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                             0.9061798459386640};
    constexpr double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                             0.2369268850561891, 0.2369268850561891};
    constexpr int n = 200;
    double sum = 0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < 5; j++) sum += w[j] * f(SmoothSteps::step((i + 0.5 + 0.5 * x[j]) / n));
    return 0.5 * sum / n;
}

/// A quarter turn over arc length w moves the path by alpha * w along the entry heading and
/// alpha * w sideways (the smooth step is symmetric).
double turnAlpha()
{
    static const double a = integrateOverStep([](double S) { return std::cos(0.5 * M_PI * S); });
    return a;
}

Eigen::Vector3d headingDir(int h)
{
    return {h == 0 ? 1.0 : 0.0, static_cast<double>(h), 0.0};
}

struct StairShape
{
    double gamma, hold, horizontal, rise, arc;
};
StairShape stairShape(int steps)
{
    StairShape st;
    st.gamma = std::atan2(kRise, kTread);
    const double js = integrateOverStep([&](double S) { return std::sin(st.gamma * S); });
    const double jc = integrateOverStep([&](double S) { return std::cos(st.gamma * S); });
    st.rise = steps * kRise;
    st.hold = (st.rise - 2 * kPitchRamp * js) / std::sin(st.gamma);
    st.horizontal = 2 * kLanding + 2 * kPitchRamp * jc + st.hold * std::cos(st.gamma);
    st.arc = 2 * kLanding + 2 * kPitchRamp + st.hold;
    return st;
}

Eigen::AlignedBox3d localBox(const Eigen::Vector3d& p0, const Eigen::Vector3d& dir, double a0,
                             double a1, double l0, double l1, double z0, double z1)
{
    const Eigen::Vector3d left(-dir.y(), dir.x(), 0);
    Eigen::AlignedBox3d b;
    for (double a : {a0, a1})
        for (double l : {l0, l1})
        {
            const Eigen::Vector3d c = p0 + a * dir + l * left;
            b.extend(Eigen::Vector3d(c.x(), c.y(), z0));
            b.extend(Eigen::Vector3d(c.x(), c.y(), z1));
        }
    return b;
}

bool contains(const Eigen::AlignedBox3d& b, const Eigen::Vector3d& p, double eps)
{
    return (p.array() >= b.min().array() - eps).all() && (p.array() <= b.max().array() + eps).all();
}

/// Entry of the ray into a solid box (origin outside), with the entry face normal.
bool rayBoxEntry(const Eigen::AlignedBox3d& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                 double& t, Eigen::Vector3d& n)
{
    double tNear = -kInf, tFar = kInf;
    int axis = -1;
    for (int i = 0; i < 3; i++)
    {
        if (std::abs(d[i]) < 1e-15)
        {
            if (o[i] < b.min()[i] || o[i] > b.max()[i]) return false;
            continue;
        }
        double ta = (b.min()[i] - o[i]) / d[i], tb = (b.max()[i] - o[i]) / d[i];
        if (ta > tb) std::swap(ta, tb);
        if (ta > tNear)
        {
            tNear = ta;
            axis = i;
        }
        tFar = std::min(tFar, tb);
        if (tNear > tFar) return false;
    }
    if (axis < 0 || tNear < 0) return false;
    t = tNear;
    n = Eigen::Vector3d::Zero();
    n[axis] = d[axis] > 0 ? -1.0 : 1.0;
    return true;
}

/// Builds the module chain and the path profiles.
class UrbanBuilder
{
   public:
    explicit UrbanBuilder(const WorldParams& p)
        : p_(p),
          rng_(Rng::stream(p.seed, "world/urban")),
          frng_(Rng::stream(p.seed, "world/urban/features"))
    {
        pos_ = Eigen::Vector3d(-p.padding, 0, 0);
    }

    void run()
    {
        const double needEnd = p_.padding + p_.length + p_.padding;
        Chain first = start();
        corridor(first, p_.padding + rng_.uniform(3, 8));
        commit(first);
        int attempts = 0;
        while (s_ < needEnd - 12 && attempts < 100000)
        {
            attempts++;
            std::array<int, 4> order = {0, 1, 2, 3};  // corner, straight room, turning room, stairs
            for (int i = 3; i > 0; i--)
                std::swap(order[i], order[static_cast<int>(rng_.uniform() * (i + 1))]);
            bool placed = false;
            for (int choice : order)
            {
                const int side = h_ != 0 ? -h_ : (rng_.uniform() < 0.5 ? 1 : -1);
                for (int sideTry = 0; sideTry < 2 && !placed; sideTry++)
                {
                    const int sd = sideTry == 0 ? side : -side;
                    if (sd != side && h_ != 0) break;  // from +-90 deg only turning back is allowed
                    if ((choice == 1 || choice == 3) && sideTry > 0) break;
                    Chain c = start();
                    if (choice == 0) corner(c, sd);
                    if (choice == 1) straightRoom(c);
                    if (choice == 2) turningRoom(c, sd);
                    if (choice == 3) stairs(c, rng_.uniform() < 0.5 ? 1 : -1);
                    corridor(c, rng_.uniform(6, 20));
                    if (fits(c))
                    {
                        commit(c);
                        placed = true;
                    }
                }
                if (placed) break;
            }
            if (!placed)
            {
                Chain c = start();
                corridor(c, 10);
                if (!fits(c))
                    throw Error("urban world: cannot extend the building (seed " +
                                std::to_string(p_.seed) + "); try another seed");
                commit(c);
            }
        }
        Chain last = start();
        corridor(last, std::max(needEnd - s_, 12.0));
        commit(last);
    }

    std::vector<UrbanWorld::Module> modules;
    SmoothSteps heading{0.0}, pitch{0.0};
    double totalLength() const { return s_; }

   private:
    struct Chain
    {
        std::vector<UrbanWorld::Module> mods;
        std::vector<std::array<double, 3>> headingSteps, pitchSteps;  // start, width, delta
        Eigen::Vector3d pos;
        double s;
        int h;
    };
    Chain start() const
    {
        Chain c;
        c.pos = pos_;
        c.s = s_;
        c.h = h_;
        return c;
    }
    double floorOf(const Chain& c) const { return c.pos.z() - p_.pathHeight; }

    void corridor(Chain& c, double len)
    {
        const Eigen::Vector3d dir = headingDir(c.h);
        const double f = floorOf(c);
        UrbanWorld::Module m;
        m.kind = UrbanWorld::ModuleKind::Corridor;
        m.box = localBox(c.pos, dir, 0, len, -kCorridorWidth / 2, kCorridorWidth / 2, f,
                         f + kCorridorHeight);
        // Wall cabinets: floor-standing boxes against a side wall.
        if (p_.featuresPer100m > 0)
        {
            const double meanGap = 100.0 / p_.featuresPer100m;
            for (double a = 0.5;;)
            {
                a += -meanGap * std::log(1.0 - frng_.uniform());
                const double half = frng_.uniform(0.2, 0.6);
                if (a + half > len - 0.5) break;
                const double side = frng_.sign(), depth = frng_.uniform(0.25, 0.45);
                const double l0 = side * kCorridorWidth / 2, l1 = l0 - side * depth;
                m.obstacles.push_back(localBox(c.pos, dir, a - half, a + half, std::min(l0, l1),
                                               std::max(l0, l1), f, f + frng_.uniform(0.5, 2.0)));
            }
        }
        m.s0 = c.s;
        c.s += len;
        m.s1 = c.s;
        c.pos += len * dir;
        c.mods.push_back(m);
    }

    void turn(Chain& c, int side, double a, double height, UrbanWorld::ModuleKind kind, int pillars,
              int crates)
    {
        const Eigen::Vector3d dir = headingDir(c.h), left(-dir.y(), dir.x(), 0);
        const double f = floorOf(c);
        const double w = a / turnAlpha();
        UrbanWorld::Module m;
        m.kind = kind;
        m.box = localBox(c.pos, dir, 0, 2 * a, -a, a, f, f + height);
        // The turning path, sampled in the module's (along, left) coordinates.
        std::vector<Eigen::Vector2d> path;
        Eigen::Vector2d q(0, 0);
        constexpr int n = 400;
        for (int i = 0; i < n; i++)
        {
            const double th = 0.5 * M_PI * SmoothSteps::step((i + 0.5) / n);
            q += (w / n) * Eigen::Vector2d(std::cos(th), side * std::sin(th));
            if (i % 10 == 0) path.push_back(q);
        }
        addObstacles(m, c.pos, dir, 2 * a, 2 * a, -a, height, f, path, pillars, crates);
        m.s0 = c.s;
        c.headingSteps.push_back({c.s, w, side * 0.5 * M_PI});
        c.s += w;
        m.s1 = c.s;
        c.pos += a * dir + side * a * left;
        c.h += side;
        c.mods.push_back(m);
    }

    void corner(Chain& c, int side)
    {
        turn(c, side, kCorridorWidth / 2, kCorridorHeight, UrbanWorld::ModuleKind::Corner, 0, 0);
    }
    void turningRoom(Chain& c, int side)
    {
        const double a = rng_.uniform(3, 6), height = rng_.uniform(3.4, 4.5);
        turn(c, side, a, height, UrbanWorld::ModuleKind::Room, static_cast<int>(rng_.uniform(0, 4)),
             static_cast<int>(rng_.uniform(0, 4)));
    }
    void straightRoom(Chain& c)
    {
        const Eigen::Vector3d dir = headingDir(c.h);
        const double len = rng_.uniform(6, 14), width = rng_.uniform(6, 12);
        const double height = rng_.uniform(3.4, 4.5), f = floorOf(c);
        UrbanWorld::Module m;
        m.kind = UrbanWorld::ModuleKind::Room;
        m.box = localBox(c.pos, dir, 0, len, -width / 2, width / 2, f, f + height);
        std::vector<Eigen::Vector2d> path;
        for (double a = 0; a <= len; a += 0.25) path.emplace_back(a, 0);
        addObstacles(m, c.pos, dir, len, width, -width / 2, height, f, path,
                     static_cast<int>(rng_.uniform(0, 4)), static_cast<int>(rng_.uniform(0, 4)));
        m.s0 = c.s;
        c.s += len;
        m.s1 = c.s;
        c.pos += len * dir;
        c.mods.push_back(m);
    }
    void stairs(Chain& c, int up)
    {
        const Eigen::Vector3d dir = headingDir(c.h);
        const int steps = 8 + static_cast<int>(rng_.uniform(0, 9));
        const StairShape st = stairShape(steps);
        const double f0 = floorOf(c), f1 = f0 + up * st.rise;
        UrbanWorld::Module m;
        m.kind = UrbanWorld::ModuleKind::Stairs;
        m.box = localBox(c.pos, dir, 0, st.horizontal, -kCorridorWidth / 2, kCorridorWidth / 2,
                         std::min(f0, f1), std::max(f0, f1) + kCorridorHeight);
        m.axis = std::abs(dir.x()) > 0.5 ? 0 : 1;
        m.dirSign = dir[m.axis] > 0 ? 1.0 : -1.0;
        m.floorBefore = f0;
        for (int k = 0; k < steps; k++) m.floorAfter.push_back(f0 + up * (k + 1) * kRise);
        m.s0 = c.s;
        c.pitchSteps.push_back({c.s + kLanding, kPitchRamp, up * st.gamma});
        c.pitchSteps.push_back({c.s + kLanding + kPitchRamp + st.hold, kPitchRamp, -up * st.gamma});
        c.s += st.arc;
        m.s1 = c.s;
        c.pos += st.horizontal * dir + Eigen::Vector3d(0, 0, up * st.rise);
        c.mods.push_back(m);
    }

    /// Pillars (floor to ceiling) and crates (against a wall) away from the sampled path.
    void addObstacles(UrbanWorld::Module& m, const Eigen::Vector3d& p0, const Eigen::Vector3d& dir,
                      double len, double width, double lat0, double height, double floor,
                      const std::vector<Eigen::Vector2d>& path, int pillars, int crates)
    {
        auto clear = [&](double a, double l, double radius)
        {
            for (const auto& q : path)
                if ((q - Eigen::Vector2d(a, l)).norm() < kClearance + radius) return false;
            return true;
        };
        for (int i = 0; i < pillars + crates; i++)
        {
            const bool pillar = i < pillars;
            for (int attempt = 0; attempt < 20; attempt++)
            {
                const double ha = frng_.uniform(0.2, pillar ? 0.35 : 0.7);
                const double hl = frng_.uniform(0.2, pillar ? 0.35 : 0.5);
                double a = frng_.uniform(0.6 + ha, len - 0.6 - ha);
                double l = frng_.uniform(lat0 + 0.6 + hl, lat0 + width - 0.6 - hl);
                if (!pillar)  // push the crate against the nearer side wall
                    l = (l - lat0 < width / 2) ? lat0 + hl : lat0 + width - hl;
                if (!(len > 2 * (0.6 + ha)) || !clear(a, l, std::hypot(ha, hl))) continue;
                m.obstacles.push_back(
                    localBox(p0, dir, a - ha, a + ha, l - hl, l + hl, floor,
                             floor + (pillar ? height : frng_.uniform(0.4, 1.2))));
                break;
            }
        }
    }

    /// A candidate chain may only touch its predecessor (and, through a corner, the module
    /// before the corner along an edge): everything else stays kMargin away.
    bool fits(const Chain& c) const
    {
        std::vector<const UrbanWorld::Module*> all;
        for (const auto& m : modules) all.push_back(&m);
        for (const auto& m : c.mods)
        {
            const std::size_t n = all.size();
            Eigen::AlignedBox3d grown = m.box;
            grown.min().array() -= kMargin;
            grown.max().array() += kMargin;
            for (std::size_t j = 0; j + 1 < n; j++)
            {
                const bool throughCorner =
                    j + 2 == n && all[n - 1]->kind == UrbanWorld::ModuleKind::Corner;
                if (throughCorner) continue;
                if (grown.intersects(all[j]->box)) return false;
            }
            all.push_back(&m);
        }
        return true;
    }

    void commit(const Chain& c)
    {
        for (const auto& st : c.headingSteps) heading.addStep(st[0], st[1], st[2]);
        for (const auto& st : c.pitchSteps) pitch.addStep(st[0], st[1], st[2]);
        modules.insert(modules.end(), c.mods.begin(), c.mods.end());
        pos_ = c.pos;
        s_ = c.s;
        h_ = c.h;
    }

    const WorldParams& p_;
    Rng rng_, frng_;
    Eigen::Vector3d pos_;
    double s_ = 0;
    int h_ = 0;
};
}  // namespace

UrbanWorld::UrbanWorld(CentreLine line, double robotEnd, double pathHeight,
                       std::vector<Module> modules)
    : World(std::move(line), robotEnd, pathHeight), modules_(std::move(modules))
{
}

std::unique_ptr<UrbanWorld> UrbanWorld::build(const WorldParams& params)
{
    detail::validate(params);
    UrbanBuilder b(params);
    b.run();
    CentreLine line(b.heading, b.pitch, b.totalLength(), params.padding);
    // Stair risers where the path has climbed (or descended) half a riser past each tread edge,
    // so the robot stays within half a riser of its nominal height above the steps.
    for (Module& m : b.modules)
    {
        if (m.kind != ModuleKind::Stairs) continue;
        const double z0 = line.position(m.s0).z();
        std::size_t k = 0;
        for (double s = m.s0; s <= m.s1 && k < m.floorAfter.size(); s += 0.002)
        {
            const Eigen::Vector3d p = line.position(s);
            if (std::abs(p.z() - z0) >= (k + 0.5) * kRise)
            {
                m.risers.push_back(p[m.axis]);
                k++;
            }
        }
        if (m.risers.size() != m.floorAfter.size())
            throw Error("urban world: stair construction failed (seed " +
                        std::to_string(params.seed) + ")");
    }
    return std::unique_ptr<UrbanWorld>(new UrbanWorld(
        std::move(line), params.padding + params.length, params.pathHeight, std::move(b.modules)));
}

double UrbanWorld::floorAt(std::size_t m, const Eigen::Vector3d& p) const
{
    const Module& mod = modules_[m];
    if (mod.kind != ModuleKind::Stairs) return mod.box.min().z();
    double f = mod.floorBefore;
    for (std::size_t k = 0; k < mod.risers.size(); k++)
        if (mod.dirSign * (p[mod.axis] - mod.risers[k]) >= 0) f = mod.floorAfter[k];
    return f;
}

bool UrbanWorld::freeIn(std::size_t m, const Eigen::Vector3d& p) const
{
    const Module& mod = modules_[m];
    if (!contains(mod.box, p, 0)) return false;
    if (p.z() <= floorAt(m, p)) return false;
    for (const auto& o : mod.obstacles)
        if (contains(o, p, 0)) return false;
    return true;
}

RayStart UrbanWorld::locate(const Eigen::Vector3d& p, double sHint) const
{
    RayStart out;
    out.point = p;
    auto it = std::upper_bound(modules_.begin(), modules_.end(), sHint,
                               [](double s, const Module& m) { return s < m.s0; });
    const long m0 = std::max(0L, static_cast<long>(it - modules_.begin()) - 1);
    for (long d : {0L, 1L, -1L, 2L, -2L, 3L, -3L})
    {
        const long m = m0 + d;
        if (m < 0 || m >= static_cast<long>(modules_.size())) continue;
        if (contains(modules_[static_cast<std::size_t>(m)].box, p, 0))
        {
            out.cell = static_cast<std::size_t>(m);
            out.inFreeSpace = freeIn(out.cell, p);
            return out;
        }
    }
    return out;
}

bool UrbanWorld::stairHit(const Module& m, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                          double t0, double t1, double& tHit, Eigen::Vector3d& normal) const
{
    // Travel coordinate w along the flight (risers at increasing w), floor H(j) on interval j.
    const double w0 = m.dirSign * o[m.axis], dw = m.dirSign * d[m.axis];
    const std::size_t n = m.risers.size();
    auto riserW = [&](std::size_t k) { return m.dirSign * m.risers[k]; };
    auto height = [&](long j)
    { return j < 0 ? m.floorBefore : m.floorAfter[static_cast<std::size_t>(j)]; };
    long j = -1;
    const double wStart = w0 + t0 * dw;
    while (j + 1 < static_cast<long>(n) && riserW(static_cast<std::size_t>(j + 1)) <= wStart) j++;
    double t = t0;
    for (std::size_t guard = 0; guard <= n + 1; guard++)
    {
        double tb = kInf;
        long jn = j;
        if (dw > 1e-15 && j + 1 < static_cast<long>(n))
        {
            tb = (riserW(static_cast<std::size_t>(j + 1)) - w0) / dw;
            jn = j + 1;
        }
        else if (dw < -1e-15 && j >= 0)
        {
            tb = (riserW(static_cast<std::size_t>(j)) - w0) / dw;
            jn = j - 1;
        }
        const double tEndInterval = std::min(tb, t1);
        if (d.z() < -1e-15)
        {
            const double tf = (height(j) - o.z()) / d.z();
            if (tf >= t - kEps && tf <= tEndInterval)
            {
                tHit = std::max(tf, t);
                normal = Eigen::Vector3d::UnitZ();
                return true;
            }
        }
        if (tb > t1) return false;
        if (o.z() + tb * d.z() < height(jn))
        {
            tHit = tb;
            normal = Eigen::Vector3d::Zero();
            normal[m.axis] = d[m.axis] > 0 ? -1.0 : 1.0;
            return true;
        }
        j = jn;
        t = tb;
    }
    return false;
}

bool UrbanWorld::castRay(const RayStart& from, const Eigen::Vector3d& dir, double maxRange,
                         RayHit& hit) const
{
    if (!from.inFreeSpace) return false;
    const Eigen::Vector3d& o = from.point;
    std::size_t m = from.cell;
    double t = 0;
    for (std::size_t guard = 0; guard < 4 * modules_.size() + 8; guard++)
    {
        const Module& mod = modules_[m];
        double tExit = kInf;
        int axis = 0;
        for (int i = 0; i < 3; i++)
        {
            double te = kInf;
            if (dir[i] > 1e-15) te = (mod.box.max()[i] - o[i]) / dir[i];
            if (dir[i] < -1e-15) te = (mod.box.min()[i] - o[i]) / dir[i];
            if (te < tExit)
            {
                tExit = te;
                axis = i;
            }
        }
        tExit = std::max(tExit, t);
        double best = std::min(tExit, maxRange);
        bool found = false;
        Eigen::Vector3d n;
        float refl = 0.5f;
        for (const auto& b : mod.obstacles)
        {
            double tb;
            Eigen::Vector3d nb;
            if (rayBoxEntry(b, o, dir, tb, nb) && tb >= t - kEps && tb <= best)
            {
                best = tb;
                n = nb;
                found = true;
                refl = 0.7f;
            }
        }
        if (mod.kind == ModuleKind::Stairs)
        {
            double ts;
            Eigen::Vector3d ns;
            if (stairHit(mod, o, dir, t, best, ts, ns) && ts <= best)
            {
                best = ts;
                n = ns;
                found = true;
                refl = 0.4f;
            }
        }
        if (found)
        {
            hit.range = best;
            hit.normal = n;
            hit.reflectivity = refl;
            return true;
        }
        if (tExit > maxRange) return false;
        const Eigen::Vector3d q = o + tExit * dir;
        bool moved = false;
        for (long nb : {static_cast<long>(m) + 1, static_cast<long>(m) - 1})
        {
            if (nb < 0 || nb >= static_cast<long>(modules_.size())) continue;
            const Module& other = modules_[static_cast<std::size_t>(nb)];
            if (!contains(other.box, q, kEps)) continue;
            // The exit face must open into the neighbour: just past q the ray is inside it.
            const Eigen::Vector3d ahead = q + 1e-6 * dir;
            if (!contains(other.box, ahead, 0)) continue;
            m = static_cast<std::size_t>(nb);
            t = tExit;
            moved = true;
            break;
        }
        if (moved) continue;
        hit.range = tExit;
        hit.normal = Eigen::Vector3d::Zero();
        hit.normal[axis] = dir[axis] > 0 ? -1.0 : 1.0;
        hit.reflectivity = axis == 2 ? (dir.z() < 0 ? 0.35f : 0.5f) : 0.55f;
        return true;
    }
    return false;
}

}  // namespace locus::simulation
