#include <locus/common/Statistics.h>
#include <locus/common/Trajectory.h>
#include <locus/odometry/MotionPrior.h>
#include <locus/registration/TangentOffset.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/poses/CPose3D.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace locus
{
namespace
{
/// IMU sample in the body frame: gyro rates rotated by the IMU's sensorPose, and the orientation
/// R_world_body = R_world_imu R_body_imu^T when the device reports one.
void addImu(const mrpt::obs::CObservationIMU& imu, double stamp, SensorPriors& sensors)
{
    using namespace mrpt::obs;
    if (!imu.has(IMU_WX) || !imu.has(IMU_WY) || !imu.has(IMU_WZ)) return;
    mrpt::poses::CPose3D imuPose;
    imu.getSensorPose(imuPose);
    const Eigen::Matrix3d Rbi = toIsometry(imuPose).linear();  // IMU in the body frame
    const Eigen::Vector3d w =
        Rbi * Eigen::Vector3d(imu.get(IMU_WX), imu.get(IMU_WY), imu.get(IMU_WZ));
    if (!imu.has(IMU_ORI_QUAT_W))
    {
        sensors.addImu(stamp, w, nullptr);
        return;
    }
    const Eigen::Quaterniond qwi(imu.get(IMU_ORI_QUAT_W), imu.get(IMU_ORI_QUAT_X),
                                 imu.get(IMU_ORI_QUAT_Y), imu.get(IMU_ORI_QUAT_Z));
    const Eigen::Quaterniond qwb(qwi.normalized().toRotationMatrix() * Rbi.transpose());
    sensors.addImu(stamp, w, &qwb);
}
}  // namespace

MotionPrior::MotionPrior(const SensorPriorParams& params, const std::string& motionModel)
    : params_(params),
      sensors_(params),
      useVelocity_(motionModel == "constant_velocity"),
      gravitySigma_(params.gravitySigma)
{
}

bool MotionPrior::add(const mrpt::obs::CObservation& obs, double stamp)
{
    if (const auto* imu = dynamic_cast<const mrpt::obs::CObservationIMU*>(&obs))
    {
        addImu(*imu, stamp, sensors_);
        return true;
    }
    if (const auto* rp = dynamic_cast<const mrpt::obs::CObservationRobotPose*>(&obs))
    {
        sensors_.addOdometry(stamp, toIsometry(rp->pose.mean));
        return true;
    }
    if (const auto* od = dynamic_cast<const mrpt::obs::CObservationOdometry*>(&obs))
    {
        sensors_.addOdometry(stamp, toIsometry(mrpt::poses::CPose3D(od->odometry)));
        return true;
    }
    return false;
}

MotionPrediction MotionPrior::predictConstantVelocity(double prevStamp, double stamp) const
{
    MotionPrediction out;
    const double dt = stamp - prevStamp;
    out.dt = dt;
    if (!(useVelocity_ && velocity_.valid())) return out;
    out.delta = velocity_.predict(dt);
    out.source = PriorSource::ConstantVelocity;
    if (params_.motionPrior)
    {
        // a dt^2 with a from the floor and the model's recent deviations (RMS)
        const double a2 = mean(accel2_), w2 = mean(angularAccel2_);
        const double fa = params_.accelerationSigma, fw = params_.angularAccelerationSigma;
        out.sigmaTranslation = dt * dt * std::sqrt(fa * fa + a2);
        out.sigmaRotation = dt * dt * std::sqrt(fw * fw + w2);
    }
    return out;
}

MotionPrediction MotionPrior::predict(double prevStamp, double stamp, double lead) const
{
    const double dt = std::abs(stamp - prevStamp);
    MotionPrediction out;
    out.dt = stamp - prevStamp;
    if (sensors_.odometryDelta(prevStamp, stamp, out.delta, lead))
    {
        out.source = PriorSource::Odometry;
        out.rawOdometryTranslation = out.delta.translation();
        out.delta.translation() *= scale_;
        if (params_.motionPrior)
        {
            out.sigmaTranslation = params_.odometrySigmaTranslation * dt;
            out.sigmaRotation = params_.odometrySigmaRotation * dt;
        }
        return out;
    }
    const MotionPrediction cv = predictConstantVelocity(prevStamp, stamp);
    Eigen::Matrix3d R;
    if (sensors_.imuRotation(prevStamp, stamp, R, lead))
    {
        out = cv;
        out.delta.linear() = R;
        out.source = PriorSource::Imu;
        // The translation keeps the model's sigma (none without a model: the IMU seeds only).
        if (params_.motionPrior) out.sigmaRotation = params_.imuSigmaRotation * dt;
        return out;
    }
    return cv;
}

void MotionPrior::recordMotion(const Eigen::Isometry3d& delta, double dt,
                               const std::optional<Eigen::Isometry3d>& velocityDelta)
{
    if (velocity_.valid() && dt > 0)
    {
        const Eigen::Isometry3d e = velocity_.predict(dt).inverse() * delta;
        const double dt2 = dt * dt;
        const double a = e.translation().norm() / dt2;
        const double w = Eigen::AngleAxisd(e.linear()).angle() / dt2;
        accel2_.push_back(a * a);
        angularAccel2_.push_back(w * w);
        while (int(accel2_.size()) > params_.deviationWindow) accel2_.pop_front();
        while (int(angularAccel2_.size()) > params_.deviationWindow) angularAccel2_.pop_front();
    }
    velocity_.update(velocityDelta ? *velocityDelta : delta, dt);
}

Eigen::Isometry3d MotionPrior::velocityStep(const MotionPrediction& used,
                                            const Eigen::Isometry3d& prevPose,
                                            const Eigen::Isometry3d& pose,
                                            const Eigen::Matrix<double, 6, 6>& covariance) const
{
    const Eigen::Isometry3d step = prevPose.inverse() * pose;
    if (!params_.trackingVelocity || !used.hasSigma() ||
        !(used.source == PriorSource::ConstantVelocity || used.source == PriorSource::Imu))
        return step;
    // Whitened by the prior sigmas, the posterior covariance has eigenvalues m_i = 1 / (1 + g_i),
    // g_i the lidar's information relative to the prior's: alpha_i = 1 - m_i is the lidar's share
    // of the MAP offset from the prediction, which is alpha_i z_l (z_l the lidar-only offset),
    // times min(1, g_i) where holdUnobserved scaled it. An alpha-beta tracker with the
    // Benedict-Bordner gain moves the velocity by beta_i z_l = alpha_i^2 / (2 - alpha_i) z_l.
    Eigen::Matrix<double, 6, 1> w;
    w << Eigen::Vector3d::Constant(used.sigmaTranslation),
        Eigen::Vector3d::Constant(used.sigmaRotation);
    const Eigen::Isometry3d predicted = prevPose * used.delta;
    const Eigen::Matrix<double, 6, 1> z = tangentOffset(pose, predicted);
    const Eigen::Matrix<double, 6, 6> M =
        w.cwiseInverse().asDiagonal() * covariance * w.cwiseInverse().asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(0.5 * (M + M.transpose()));
    if (es.info() != Eigen::Success || !z.allFinite()) return step;
    const Eigen::Matrix<double, 6, 1> zw = z.cwiseQuotient(w);
    Eigen::Matrix<double, 6, 1> vw = Eigen::Matrix<double, 6, 1>::Zero();
    for (int i = 0; i < 6; i++)
    {
        const double alpha = 1.0 - std::min(1.0, std::max(0.0, es.eigenvalues()(i)));
        if (!(alpha > 0)) continue;  // the prediction alone: nothing new about the velocity
        const double g = alpha < 1.0 ? alpha / (1.0 - alpha) : 1e300;
        const double applied = params_.holdUnobserved ? std::min(1.0, g) : 1.0;
        const Eigen::Matrix<double, 6, 1> u = es.eigenvectors().col(i);
        vw += alpha / ((2.0 - alpha) * applied) * u.dot(zw) * u;
    }
    return prevPose.inverse() * applyTangentOffset(predicted, w.cwiseProduct(vw));
}

void MotionPrior::recordOdometryStep(const MotionPrediction& used,
                                     const Eigen::Isometry3d& registered, double lidarShare)
{
    const double W = params_.odometryScaleWindow;
    if (!(W > 0) || used.source != PriorSource::Odometry) return;
    const double d = used.rawOdometryTranslation.norm();
    const double f = std::min(1.0, std::max(0.0, lidarShare));
    if (!(d > 1e-9) || !(f > 0)) return;  // standing still, or the prior alone: no information
    const double x = registered.translation().dot(used.rawOdometryTranslation) / d;
    if (!std::isfinite(x)) return;
    // Least squares of x = k d through the origin, weighted by f: a registration's error does not
    // shrink with the step, so short steps (turning on the spot, creeping) weigh little.
    scaleSteps_.push_back({f * d, f * d * x, f * d * d});
    scaleTravel_ += f * d;
    scaleDx_ += f * d * x;
    scaleDd_ += f * d * d;
    while (scaleSteps_.size() > 1 && scaleTravel_ - scaleSteps_.front()[0] >= W)
    {
        scaleTravel_ -= scaleSteps_.front()[0];
        scaleDx_ -= scaleSteps_.front()[1];
        scaleDd_ -= scaleSteps_.front()[2];
        scaleSteps_.pop_front();
    }
    // Until W m are in, the missing travel counts as steps of the window's mean length with k = 1.
    const double meanStep = scaleDd_ / scaleTravel_;
    const double missing = std::max(0.0, W - scaleTravel_) * meanStep;
    const double k = (scaleDx_ + missing) / (scaleDd_ + missing);
    scale_ = std::min(2.0, std::max(0.5, k));
}

std::optional<SweepMotion> MotionPrior::sweepMotion(double prevStamp, double stamp) const
{
    // The motion PREDICTED for this sweep, the same prior the registration starts from. De-skewing
    // with the lidar's own last estimate instead feeds pose errors back through the velocity (an
    // error e becomes e/dt of velocity) and oscillates.
    const MotionPrediction pred = predict(prevStamp, stamp);
    if (pred.source == PriorSource::None) return std::nullopt;
    const Eigen::Matrix<double, 6, 1> xi = logSE3(pred.delta) / (stamp - prevStamp);
    SweepMotion m;
    m.v = xi.head<3>();
    m.w = xi.tail<3>();
    sensors_.angularVelocity(stamp, m.w);  // the IMU rate, when fresh, is the best rate
    return m;
}

std::optional<GravityPrior> MotionPrior::gravityPrior(double stamp) const
{
    Eigen::Vector3d upBody;
    if (!(gravitySigma_ > 0) || !upWorld_ || !sensors_.upInBody(stamp, upBody)) return std::nullopt;
    return GravityPrior{*upWorld_, upBody, gravitySigma_};
}

void MotionPrior::anchorGravity(double stamp, const Eigen::Isometry3d& T_world_body)
{
    Eigen::Vector3d upBody;
    if (upWorld_ || !(gravitySigma_ > 0) || !sensors_.upInBody(stamp, upBody)) return;
    upWorld_ = (T_world_body.linear() * upBody).normalized();
}

}  // namespace locus
