#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <locus/simulation/OdometrySimulator.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/poses/CPose3D.h>

#include <cmath>

namespace locus::simulation
{
OdometrySimulator::OdometrySimulator(std::string label6d, std::string label2d,
                                     const OdometryParams& params, std::uint64_t seed)
    : label6d_(std::move(label6d)),
      label2d_(std::move(label2d)),
      params_(params),
      rng_(Rng::stream(seed, label6d_))
{
    if (!(params.rateHz >= 1 && params.rateHz <= 1000))
        throw Error("odometry " + label6d_ + ": rate " + std::to_string(params.rateHz) +
                    " must be in [1, 1000] Hz");
    const double vals[] = {params.slipSigma,        params.lateralNoise, params.verticalNoise,
                           params.yawNoiseDistance, params.yawNoiseTurn, params.tiltNoise};
    for (double v : vals)
        if (!(v >= 0 && v < 1))
            throw Error("odometry " + label6d_ + ": noise parameters must be in [0, 1)");
    if (!(std::abs(params.slipBias) < 0.5))
        throw Error("odometry " + label6d_ + ": slipBias must be in (-0.5, 0.5)");
    if (!(params.slipTimeConstant > 0))
        throw Error("odometry " + label6d_ + ": slipTimeConstant must be > 0");
}

void OdometrySimulator::sample(const BodyState& st, mrpt::Clock::time_point stamp,
                               std::vector<mrpt::obs::CObservation::Ptr>& out)
{
    double vx = 0, vy = 0, wz = 0;
    if (first_)
    {
        first_ = false;
        lastTrue_ = st.pose;
        odom_ = st.pose;  // starts at the true start pose (the world origin)
        odom2d_ = mrpt::poses::CPose2D(odom_.translation().x(), odom_.translation().y(),
                                       std::atan2(odom_.linear()(1, 0), odom_.linear()(0, 0)));
    }
    else
    {
        const double dt = st.t - lastT_;
        const Eigen::Isometry3d delta = lastTrue_.inverse() * st.pose;
        lastTrue_ = st.pose;
        // Slowly varying slip: Ornstein-Uhlenbeck around the bias.
        const double a = std::exp(-dt / params_.slipTimeConstant);
        slip_ = a * slip_ + params_.slipSigma * std::sqrt(1 - a * a) * rng_.gaussian();
        const Eigen::Vector3d t = delta.translation();
        const double dist = t.norm();
        const Eigen::AngleAxisd rot(delta.linear());
        const double turn = std::abs(rot.angle());
        const double sd = std::sqrt(dist);
        Eigen::Vector3d tn = t * (1.0 + params_.slipBias + slip_);
        tn.y() += rng_.gaussian(params_.lateralNoise * sd);
        tn.z() += rng_.gaussian(params_.verticalNoise * sd);
        const double sYaw = std::sqrt(std::pow(params_.yawNoiseDistance, 2) * dist +
                                      std::pow(params_.yawNoiseTurn, 2) * turn);
        const double eYaw = rng_.gaussian(sYaw);
        const double ePitch = rng_.gaussian(params_.tiltNoise * sd);
        const double eRoll = rng_.gaussian(params_.tiltNoise * sd);
        Eigen::Isometry3d noisy = Eigen::Isometry3d::Identity();
        noisy.linear() = delta.linear() * (Eigen::AngleAxisd(eYaw, Eigen::Vector3d::UnitZ()) *
                                           Eigen::AngleAxisd(ePitch, Eigen::Vector3d::UnitY()) *
                                           Eigen::AngleAxisd(eRoll, Eigen::Vector3d::UnitX()))
                                              .toRotationMatrix();
        noisy.translation() = tn;
        odom_ = odom_ * noisy;
        const double sSlip = params_.slipSigma * dist;
        var_ += Eigen::Matrix<double, 6, 1>(sSlip * sSlip, std::pow(params_.lateralNoise, 2) * dist,
                                            std::pow(params_.verticalNoise, 2) * dist, sYaw * sYaw,
                                            std::pow(params_.tiltNoise, 2) * dist,
                                            std::pow(params_.tiltNoise, 2) * dist);
        // Planar increment of a 2-D odometry: forward / sideways distance and yaw change.
        const double dyaw = std::atan2(noisy.linear()(1, 0), noisy.linear()(0, 0));
        odom2d_ = odom2d_ + mrpt::poses::CPose2D(tn.x(), tn.y(), dyaw);
        if (dt > 0)
        {
            vx = tn.x() / dt;
            vy = tn.y() / dt;
            wz = dyaw / dt;
        }
    }
    lastT_ = st.t;

    auto rp = mrpt::obs::CObservationRobotPose::Create();
    rp->timestamp = stamp;
    rp->sensorLabel = label6d_;
    rp->pose.mean = toCPose3D(odom_);
    rp->pose.cov.setZero();
    for (int i = 0; i < 6; i++) rp->pose.cov(i, i) = var_[i] + 1e-9;
    out.push_back(rp);
    if (!label2d_.empty())
    {
        auto od = mrpt::obs::CObservationOdometry::Create();
        od->timestamp = stamp;
        od->sensorLabel = label2d_;
        od->odometry = odom2d_;
        od->hasEncodersInfo = false;
        od->hasVelocities = true;
        od->velocityLocal = mrpt::math::TTwist2D(vx, vy, wz);
        out.push_back(od);
    }
}

}  // namespace locus::simulation
