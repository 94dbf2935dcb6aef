#include <locus/odometry/SensorPriors.h>

#include <algorithm>
#include <cmath>

namespace locus
{
namespace
{
Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s)
{
    const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = qa.slerp(s, qb).toRotationMatrix();
    T.translation() = (1 - s) * a.translation() + s * b.translation();
    return T;
}
}  // namespace

void SensorPriors::addOdometry(double t, const Eigen::Isometry3d& T)
{
    if (!odom_.empty() && !(t > odom_.back().t)) return;  // out of order / duplicate: ignored
    odom_.push_back({t, T});
    while (!odom_.empty() && odom_.front().t < t - p_.bufferSeconds) odom_.pop_front();
}

void SensorPriors::addImu(double t, const Eigen::Vector3d& w, const Eigen::Quaterniond* q)
{
    if (!imu_.empty() && !(t > imu_.back().t)) return;
    imu_.push_back({t, w, q != nullptr, q ? q->normalized() : Eigen::Quaterniond::Identity()});
    while (!imu_.empty() && imu_.front().t < t - p_.bufferSeconds) imu_.pop_front();
}

bool SensorPriors::odometryFresh(double t) const
{
    return p_.useOdometry && !odom_.empty() && t - odom_.back().t <= p_.freshness &&
           t >= odom_.front().t;
}

bool SensorPriors::imuFresh(double t) const
{
    return p_.useImu && !imu_.empty() && t - imu_.back().t <= p_.freshness && t >= imu_.front().t;
}

bool SensorPriors::odometryAt(double t, Eigen::Isometry3d& T, double lead) const
{
    if (odom_.size() < 2 || t < odom_.front().t) return false;
    if (t > odom_.back().t)
    {
        // Short extrapolation at constant velocity, over a baseline no shorter than the horizon.
        const auto& b = odom_.back();
        const double horizon = t - b.t;
        if (horizon > p_.maxExtrapolation + std::max(0.0, lead)) return false;
        std::size_t k = odom_.size() - 1;
        while (k > 0 && b.t - odom_[k - 1].t < horizon) k--;
        if (k == 0) return false;
        const auto& a = odom_[k - 1];
        const double s = (t - a.t) / (b.t - a.t);  // >= 1
        const Eigen::Isometry3d d = a.T.inverse() * b.T;
        const Eigen::AngleAxisd aa(d.linear());
        Eigen::Isometry3d ds = Eigen::Isometry3d::Identity();
        ds.linear() = Eigen::AngleAxisd(aa.angle() * s, aa.axis()).toRotationMatrix();
        ds.translation() = d.translation() * s;
        T = a.T * ds;
        return true;
    }
    const auto it = std::lower_bound(odom_.begin(), odom_.end(), t,
                                     [](const OdomSample& o, double v) { return o.t < v; });
    if (it == odom_.begin())
    {
        T = it->T;
        return true;
    }
    const auto& b = *it;
    const auto& a = *(it - 1);
    T = interpolate(a.T, b.T, (t - a.t) / (b.t - a.t));
    return true;
}

bool SensorPriors::odometryDelta(double t0, double t1, Eigen::Isometry3d& delta, double lead) const
{
    if (!odometryFresh(t1)) return false;
    Eigen::Isometry3d a, b;
    if (!odometryAt(t0, a) || !odometryAt(t1, b, lead)) return false;
    delta = a.inverse() * b;
    return true;
}

bool SensorPriors::integrateGyro(double t0, double t1, Eigen::Matrix3d& R, double lead) const
{
    // Piecewise-constant angular velocity (each sample holds until the next), body frame:
    // R(t + dt) = R(t) Exp(w dt).
    if (imu_.empty() || t0 < imu_.front().t ||
        t1 > imu_.back().t + p_.maxExtrapolation + std::max(0.0, lead))
        return false;
    R.setIdentity();
    const auto first = std::upper_bound(imu_.begin(), imu_.end(), t0,
                                        [](double v, const ImuSample& s) { return v < s.t; });
    double t = t0;
    auto it = first == imu_.begin() ? first : first - 1;
    for (; it != imu_.end() && t < t1; ++it)
    {
        const double tEnd = (it + 1 != imu_.end()) ? std::min(t1, (it + 1)->t) : t1;
        const double dt = tEnd - t;
        if (dt > 0)
        {
            const Eigen::Vector3d phi = it->w * dt;
            const double th = phi.norm();
            if (th > 1e-15) R = R * Eigen::AngleAxisd(th, phi / th).toRotationMatrix();
        }
        t = tEnd;
    }
    return true;
}

bool SensorPriors::angularVelocity(double t, Eigen::Vector3d& w) const
{
    if (!imuFresh(t)) return false;
    const auto it = std::lower_bound(imu_.begin(), imu_.end(), t,
                                     [](const ImuSample& s, double v) { return s.t < v; });
    if (it == imu_.end())
        w = imu_.back().w;
    else if (it == imu_.begin() || std::abs(it->t - t) < std::abs((it - 1)->t - t))
        w = it->w;
    else
        w = (it - 1)->w;
    return true;
}

bool SensorPriors::upInBody(double t, Eigen::Vector3d& up) const
{
    if (!imuFresh(t)) return false;
    const auto it = std::lower_bound(imu_.begin(), imu_.end(), t,
                                     [](const ImuSample& s, double v) { return s.t < v; });
    const ImuSample* s = nullptr;
    if (it == imu_.end())
        s = &imu_.back();
    else if (it == imu_.begin() || std::abs(it->t - t) < std::abs((it - 1)->t - t))
        s = &*it;
    else
        s = &*(it - 1);
    if (!s->hasQ) return false;
    up = s->q.conjugate() * Eigen::Vector3d::UnitZ();  // R_world_body^T z
    return true;
}

bool SensorPriors::imuRotation(double t0, double t1, Eigen::Matrix3d& R, double lead) const
{
    if (!imuFresh(t1)) return false;
    bool ok = false;
    if (imu_.back().hasQ && imu_.front().hasQ)
    {
        // orientation at the stamps, interpolated
        // Past the newest sample this holds its orientation: without the lead (a held
        // orientation is not an extrapolation of the turn; the gyro path below is).
        auto at = [&](double t, Eigen::Quaterniond& q)
        {
            if (t < imu_.front().t || t > imu_.back().t + p_.maxExtrapolation) return false;
            const auto it = std::lower_bound(imu_.begin(), imu_.end(), t,
                                             [](const ImuSample& s, double v) { return s.t < v; });
            if (it == imu_.end())
                q = imu_.back().q;
            else if (it == imu_.begin())
                q = it->q;
            else
                q = (it - 1)->q.slerp((t - (it - 1)->t) / (it->t - (it - 1)->t), it->q);
            return true;
        };
        Eigen::Quaterniond q0, q1;
        ok = at(t0, q0) && at(t1, q1);
        if (ok) R = (q0.conjugate() * q1).toRotationMatrix();
    }
    else
        ok = integrateGyro(t0, t1, R, lead);
    if (ok && p_.imuYawOnly)
    {
        const double yaw = std::atan2(R(1, 0), R(0, 0));
        R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    }
    return ok;
}

}  // namespace locus
