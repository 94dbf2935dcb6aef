#include <locus/common/Error.h>
#include <locus/simulation/ImuSimulator.h>

#include <Eigen/Geometry>
#include <cmath>

namespace locus::simulation
{
ImuSimulator::ImuSimulator(std::string label, const ImuParams& params, std::uint64_t seed)
    : label_(std::move(label)), params_(params), rng_(Rng::stream(seed, label_))
{
    const double vals[] = {params.gyroNoise,       params.gyroBias,  params.gyroBiasWalk,
                           params.accelNoise,      params.accelBias, params.accelBiasWalk,
                           params.orientationNoise};
    for (double v : vals)
        if (!(v >= 0 && v < 10))
            throw Error("imu " + label_ + ": noise parameters must be in [0, 10)");
    if (!(params.rateHz >= 1 && params.rateHz <= 10000))
        throw Error("imu " + label_ + ": rate " + std::to_string(params.rateHz) +
                    " must be in [1, 10000] Hz");
    for (int i = 0; i < 3; i++) bg_[i] = rng_.gaussian(params.gyroBias);
    for (int i = 0; i < 3; i++) ba_[i] = rng_.gaussian(params.accelBias);
}

mrpt::obs::CObservationIMU::Ptr ImuSimulator::sample(const BodyState& st,
                                                     mrpt::Clock::time_point stamp)
{
    const Eigen::Matrix3d R = st.pose.linear();
    if (lastT_ >= 0)
    {
        const double dt = st.t - lastT_;
        if (dt > 0)
        {
            for (int i = 0; i < 3; i++)
                bg_[i] += rng_.gaussian(params_.gyroBiasWalk * std::sqrt(dt));
            for (int i = 0; i < 3; i++)
                ba_[i] += rng_.gaussian(params_.accelBiasWalk * std::sqrt(dt));
            headingError_ += (R * bg_).z() * dt;  // an AHRS integrates the biased yaw rate
        }
    }
    lastT_ = st.t;

    Eigen::Vector3d gyro = st.angularVelocity + bg_;
    const Eigen::Vector3d specificForce =
        R.transpose() * (st.acceleration + Eigen::Vector3d(0, 0, params_.gravity));
    Eigen::Vector3d acc = specificForce + ba_;
    for (int i = 0; i < 3; i++) gyro[i] += rng_.gaussian(params_.gyroNoise);
    for (int i = 0; i < 3; i++) acc[i] += rng_.gaussian(params_.accelNoise);
    Eigen::Vector3d oriNoise;
    for (int i = 0; i < 3; i++) oriNoise[i] = rng_.gaussian(params_.orientationNoise);
    const Eigen::Matrix3d reported =
        Eigen::AngleAxisd(headingError_, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R *
        Eigen::AngleAxisd(oriNoise.norm(), oriNoise.norm() > 0
                                               ? Eigen::Vector3d(oriNoise.normalized())
                                               : Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    const Eigen::Quaterniond q(reported);

    using namespace mrpt::obs;
    auto obs = CObservationIMU::Create();
    obs->timestamp = stamp;
    obs->sensorLabel = label_;
    obs->set(IMU_WX, gyro.x());
    obs->set(IMU_WY, gyro.y());
    obs->set(IMU_WZ, gyro.z());
    obs->set(IMU_X_ACC, acc.x());
    obs->set(IMU_Y_ACC, acc.y());
    obs->set(IMU_Z_ACC, acc.z());
    obs->set(IMU_ORI_QUAT_X, q.x());
    obs->set(IMU_ORI_QUAT_Y, q.y());
    obs->set(IMU_ORI_QUAT_Z, q.z());
    obs->set(IMU_ORI_QUAT_W, q.w());
    // ZYX Euler angles of the same orientation.
    const double pitch = std::asin(std::clamp(-reported(2, 0), -1.0, 1.0));
    obs->set(IMU_YAW, std::atan2(reported(1, 0), reported(0, 0)));
    obs->set(IMU_PITCH, pitch);
    obs->set(IMU_ROLL, std::atan2(reported(2, 1), reported(2, 2)));
    return obs;
}

}  // namespace locus::simulation
