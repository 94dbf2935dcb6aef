#include <locus/common/Error.h>
#include <locus/simulation/RobotMotion.h>
#include <locus/simulation/World.h>

#include <algorithm>
#include <cmath>

namespace locus::simulation
{
namespace
{
constexpr double kDeg = M_PI / 180;

/// Range checks of every parameter but spinEvery (whose bound depends on the speed profile).
void checkMotionParams(const MotionParams& p)
{
    if (!(p.speed > 0.05 && p.speed <= 20))
        throw Error("motion speed " + std::to_string(p.speed) + ": must be in (0.05, 20] m/s");
    if (!(p.rampTime >= 0.5 && p.rampTime <= 60))
        throw Error("motion rampTime " + std::to_string(p.rampTime) + ": must be in [0.5, 60] s");
    if (!(p.standStill >= 0 && p.standStill <= 600))
        throw Error("motion standStill " + std::to_string(p.standStill) +
                    ": must be in [0, 600] s");
    if (!(p.maxTurnRateDeg >= 1 && p.maxTurnRateDeg <= 360))
        throw Error("motion maxTurnRateDeg " + std::to_string(p.maxTurnRateDeg) +
                    ": must be in [1, 360] deg/s");
    if (!(p.spinYawRateDeg >= 0 && p.spinYawRateDeg <= 720))
        throw Error("motion spinYawRateDeg " + std::to_string(p.spinYawRateDeg) +
                    ": must be in [0, 720] deg/s");
    if (!(p.spinRampTime >= 0.05 && p.spinRampTime <= 10))
        throw Error("motion spinRampTime " + std::to_string(p.spinRampTime) +
                    ": must be in [0.05, 10] s");
}
}  // namespace

double RobotMotion::rampDuration(double dv) const
{
    return std::max(0.5, params_.rampTime * std::abs(dv) / params_.speed);
}

std::vector<RobotMotion::Zone> RobotMotion::slowZones(double vCruise) const
{
    // Allowed speed along the path from the heading and pitch rates, on a 0.2 m grid.
    const double wMax = params_.maxTurnRateDeg * kDeg;
    std::vector<Zone> zones;
    constexpr double ds = 0.2;
    bool in = false;
    Zone z{0, 0, vCruise};
    for (double s = sStart_; s <= sEnd_; s += ds)
    {
        const double rate =
            std::max(std::abs(line_.heading().eval(s).d1), std::abs(line_.pitch().eval(s).d1));
        const double v = rate > 1e-9 ? std::min(vCruise, wMax / rate) : vCruise;
        if (v < 0.999 * vCruise)
        {
            if (!in) z = {s - 0.5, s, v};
            in = true;
            z.b = s + 0.5;
            z.v = std::min(z.v, v);
        }
        else if (in)
        {
            zones.push_back(z);
            in = false;
        }
    }
    if (in) zones.push_back(z);
    return zones;
}

double RobotMotion::peakSpeed() const
{
    // A run too short to reach the cruise speed peaks at the speed whose speed-up and slow-down
    // ramps together cover it.
    double vc = params_.speed;
    const double length = sEnd_ - sStart_;
    if (vc * rampDuration(vc) > length)
    {
        double lo = 0, hi = vc;
        for (int it = 0; it < 100; it++)
        {
            const double mid = 0.5 * (lo + hi);
            (mid * rampDuration(mid) > length ? hi : lo) = mid;
        }
        vc = lo;
    }
    return vc;
}

std::vector<RobotMotion::Zone> RobotMotion::mergedSlowZones(double vCruise) const
{
    // Slow zones in bends, merged when there is no room to speed up in between.
    std::vector<Zone> zones;
    for (const Zone& z : slowZones(vCruise))
    {
        if (!zones.empty())
        {
            Zone& last = zones.back();
            const double need = 0.5 * (last.v + vCruise) * rampDuration(vCruise - last.v) +
                                0.5 * (z.v + vCruise) * rampDuration(vCruise - z.v);
            if (z.a - last.b < need)
            {
                last.b = z.b;
                last.v = std::min(last.v, z.v);
                continue;
            }
        }
        zones.push_back(z);
    }
    return zones;
}

bool RobotMotion::calmForSpin(double s, double rampDist, const std::vector<Zone>& zones) const
{
    for (double u = s - rampDist - 2; u <= s + rampDist + 2; u += 0.25)
    {
        const double hRate = std::abs(line_.heading().eval(u).d1);
        if (hRate > 0.002 || std::abs(line_.pitch().value(u)) > 0.5 * kDeg ||
            std::abs(line_.pitch().eval(u).d1) > 0.002)
            return false;
    }
    for (const Zone& z : zones)
        if (s > z.a - rampDist - 2 && s < z.b + rampDist + 2) return false;
    return true;
}

void RobotMotion::placeSpins(const std::vector<Zone>& zones, double rampDist)
{
    // Spins where the path is straight and level, away from slow zones.
    const double every = params_.spinEvery;
    for (double s = sStart_ + every; s < sEnd_ - rampDist - 2; s += every)
        for (double shift = 0; shift <= 10; shift += 1)
            if (s + shift < sEnd_ - rampDist - 2 && calmForSpin(s + shift, rampDist, zones) &&
                (spins_.empty() || s + shift - spins_.back() > 2 * rampDist + 1))
            {
                spins_.push_back(s + shift);
                break;
            }
}

void RobotMotion::buildSpeedProfile(const std::vector<Zone>& zones, double vCruise, double rampDist)
{
    // Speed profile in time.
    const MotionParams& p = params_;
    double t = p.standStill, s = sStart_, v = 0;
    auto ramp = [&](double vTo)
    {
        const double T = rampDuration(vTo - v);
        if (vTo != v) speed_.addStep(t, T, vTo - v);
        s += 0.5 * (v + vTo) * T;
        t += T;
        v = vTo;
    };
    auto cruiseTo = [&](double sTarget)
    {
        if (sTarget > s && v > 0)
        {
            t += (sTarget - s) / v;
            s = sTarget;
        }
    };
    ramp(vCruise);
    std::size_t zi = 0, si = 0;
    double spinSign = 1;
    while (zi < zones.size() || si < spins_.size())
    {
        const bool zoneNext =
            si >= spins_.size() || (zi < zones.size() && zones[zi].a < spins_[si]);
        if (zoneNext)
        {
            const Zone& z = zones[zi++];
            if (z.a >= sEnd_) break;
            cruiseTo(z.a - 0.5 * (v + z.v) * rampDuration(z.v - v));
            ramp(z.v);
            cruiseTo(std::min(z.b, sEnd_ - 0.5 * v * rampDuration(v)));
            if (z.b < sEnd_ - rampDist) ramp(vCruise);
        }
        else
        {
            const double sp = spins_[si++];
            cruiseTo(sp - 0.5 * v * rampDuration(v));
            ramp(0);
            t = addSpin(t, spinSign);
            spinSign = -spinSign;
            ramp(vCruise);
        }
    }
    cruiseTo(sEnd_ - 0.5 * v * rampDuration(v));
    ramp(0);
    duration_ = t + p.standStill;
}

double RobotMotion::addSpin(double t, double sign)
{
    // Smooth yaw-rate step up, hold, step down: total angle 2 pi.
    const double rate = params_.spinYawRateDeg * kDeg, Tr = params_.spinRampTime;
    const double hold = 2 * M_PI / rate - Tr;
    yawRate_.addStep(t, Tr, sign * rate);
    yawRate_.addStep(t + Tr + std::max(0.0, hold), Tr, -sign * rate);
    return t + (2 * Tr + std::max(0.0, hold) + 0.2);
}

RobotMotion::RobotMotion(const World& world, const MotionParams& params)
    : params_(params),
      line_(world.centreLine()),
      sStart_(world.robotStart()),
      sEnd_(world.robotEnd())
{
    checkMotionParams(params_);
    const double vc = peakSpeed();
    const double rampDist = 0.5 * vc * rampDuration(vc);
    if (params_.spinYawRateDeg > 0 && !(params_.spinEvery >= 2 * rampDist + 1))
        throw Error("motion spinEvery " + std::to_string(params_.spinEvery) +
                    ": must be at least " + std::to_string(2 * rampDist + 1) +
                    " m (room to stop and restart)");
    const std::vector<Zone> zones = mergedSlowZones(vc);
    if (params_.spinYawRateDeg > 0) placeSpins(zones, rampDist);
    buildSpeedProfile(zones, vc, rampDist);
}

double RobotMotion::distance(double t) const
{
    return speed_.integral(std::clamp(t, 0.0, duration_));
}

BodyState RobotMotion::state(double t) const
{
    BodyState st;
    st.t = std::clamp(t, 0.0, duration_);
    const SmoothSteps::Value v = speed_.eval(st.t);
    st.s = sStart_ + speed_.integral(st.t);
    st.speed = v.v;
    const CentreLine::Point pt = line_.at(st.s);
    const SmoothSteps::Value yr = yawRate_.eval(st.t);
    const double yaw = pt.heading.v + yawRate_.integral(st.t);
    const double pitch = -pt.pitch.v;
    st.pose = Eigen::Translation3d(pt.position) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
              Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY());
    st.velocity = pt.tangent * v.v;
    st.acceleration = pt.curvature * (v.v * v.v) + pt.tangent * v.d1;
    // Body rates of R = Rz(yaw) Ry(pitch): w_body = (-yaw' sin(pitch), pitch', yaw' cos(pitch)).
    const double yawDot = pt.heading.d1 * v.v + yr.v;
    const double pitchDot = -pt.pitch.d1 * v.v;
    st.angularVelocity = {-yawDot * std::sin(pitch), pitchDot, yawDot * std::cos(pitch)};
    return st;
}

Eigen::Isometry3d RobotMotion::pose(double t) const
{
    return state(t).pose;
}

}  // namespace locus::simulation
