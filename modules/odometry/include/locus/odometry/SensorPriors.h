#pragma once
#include <locus/common/EnumNames.h>

#include <Eigen/Geometry>
#include <deque>
#include <string>

namespace locus
{
/// Where the scan-to-scan prior of a scan came from (LOCUS 2.0 step 6, in priority order).
enum class PriorSource
{
    Odometry,          ///< wheel / visual / kinematic odometry (6-DoF or 2D)
    Imu,               ///< IMU orientation (rotation; translation from the motion model)
    ConstantVelocity,  ///< lidar-only motion model
    None,
};
inline constexpr auto kPriorSourceNames = makeEnumNames<PriorSource>(
    "prior source", {{PriorSource::Odometry, "odometry"},
                     {PriorSource::Imu, "imu"},
                     {PriorSource::ConstantVelocity, "constant_velocity"},
                     {PriorSource::None, "none"}});
inline const char* toString(PriorSource s)
{
    return kPriorSourceNames.name(s);
}

struct SensorPriorParams
{
    bool useOdometry = true;
    bool useImu = true;
    bool imuYawOnly = false;  ///< keep only the yaw of the IMU rotation (the original's yaw mode)
    double freshness = 0.4;  ///< s: a source is healthy while its last message is younger than this
    double maxExtrapolation = 0.05;  ///< s: how far past the newest sample a lookup may extrapolate
    double bufferSeconds = 10.0;     ///< history kept
    /// Scan-to-submap gravity prior from the IMU orientation's roll/pitch (rad; 0 = off): keeps
    /// roll and pitch referenced to gravity where the geometry leaves them weak.
    double gravitySigma = 0.0;

    /// Registration as a maximum a posteriori estimate (issue 14): the predicted motion is a soft
    /// Gaussian prior of both stages, with the sigmas below, whatever its source; weak directions
    /// then follow the prediction and well-constrained ones the lidar, with no switch.
    bool motionPrior = true;
    /// Directions the surfaces observe less than the prior does keep the prior's value
    /// (holdUnobservedDirections): a featureless tunnel's axis follows the prediction.
    bool holdUnobserved = true;
    /// Wheel/visual odometry: sigma of the predicted motion per second of prediction.
    double odometrySigmaTranslation = 0.1;  ///< m/s
    double odometrySigmaRotation = 0.2;     ///< rad/s (encoder yaw of differential drives drifts)
    /// IMU rotation (orientation or integrated gyro): sigma per second of prediction.
    double imuSigmaRotation = 0.02;  ///< rad/s
    /// Constant velocity: a velocity change of a over a step dt moves the pose by about a dt^2, so
    /// sigma = dt^2 sqrt(a_floor^2 + a_rms^2), a_rms being the RMS of the model's recent
    /// deviations (registered vs predicted step, over dt^2): the floor below plus the data's own.
    double accelerationSigma = 0.5;         ///< m/s^2 (floor)
    double angularAccelerationSigma = 0.5;  ///< rad/s^2 (floor)
    /// Steps of the constant-velocity deviation history (a_rms).
    int deviationWindow = 20;
    /// Odometry scale (issue 14; m of odometry travel, 0 = off): wheels that slip or whose radius
    /// is off report a distance a few % off. With W > 0 the odometry prediction is multiplied by
    ///   k = sum_i f_i d_i x_i / sum_i f_i d_i^2   (least squares of x = k d, weights f_i)
    /// over the last steps whose weighted odometry travel sum_i f_i d_i reaches W (until then the
    /// missing travel counts with k = 1): d_i the odometry's step length, x_i the registered step
    /// along the odometry's direction, f_i = 1 - var_post / var_prior along that direction, the
    /// share of the registered step the lidar determined (MAP posterior vs the prediction's
    /// sigma). A registration's error does not shrink with the step: short steps weigh little. A
    /// featureless stretch (f ~ 0) leaves k where it was; steps whose prior was rejected, recovered
    /// scans and rejected registrations do not count; k stays in [0.5, 2].
    double odometryScaleWindow = 0.0;
    /// Constant-velocity memory (issue 14). false: the model remembers the last registered step.
    /// true: an alpha-beta tracking filter whose gains follow the registration's own information
    /// (Benedict & Bordner 1962: beta = alpha^2 / (2 - alpha) for a position gain alpha). In the
    /// prior-whitened eigenbasis of the posterior covariance, alpha_i = 1 - var_post / var_prior is
    /// the share of the step the lidar determined; the velocity then moves by beta_i times the
    /// lidar-only innovation. Well-observed directions (alpha = 1) keep the last step exactly;
    /// directions the surfaces barely observe (a tunnel's axis) stop integrating the small
    /// per-scan pulls of the map into the velocity.
    bool trackingVelocity = false;
};

/// Buffers odometry and IMU messages and answers relative-motion queries between two scan stamps,
/// interpolated at the stamps. A failed lookup never skips a scan (the original's bug): the caller
/// falls back to the next source.
class SensorPriors
{
   public:
    explicit SensorPriors(const SensorPriorParams& p = {}) : p_(p) {}

    /// Odometry pose T_odom_body at time t (any fixed odometry frame).
    void addOdometry(double t, const Eigen::Isometry3d& T_odom_body);
    /// IMU sample in the BODY frame: angular velocity, and the orientation if the device gives one.
    void addImu(double t, const Eigen::Vector3d& gyroBody,
                const Eigen::Quaterniond* orientationBody);

    /// T_prev_cur from odometry between t0 and t1; false if either stamp cannot be looked up or the
    /// source is stale at t1. Past the newest sample it extrapolates (at most maxExtrapolation +
    /// lead) from two samples at least as far apart as the extrapolation horizon: two samples
    /// 0.19 ms apart extrapolated 33 ms ahead would multiply their jitter by 170. `lead`: how far
    /// t1 lies after the observation that asks (a de-skewed scan's reference, the middle of its
    /// sweep, is half a sweep after the sweep's stamp, and a stream ordered by stamps delivers
    /// the odometry of that half sweep after the scan: it is extrapolated, not refused).
    bool odometryDelta(double t0, double t1, Eigen::Isometry3d& delta, double lead = 0) const;
    /// Body rotation R_prev_cur from the IMU (orientation if present, else integrated gyro);
    /// `lead` as for odometryDelta, for the gyro only (its rate is held past the newest sample;
    /// an orientation held there would miss the turn).
    bool imuRotation(double t0, double t1, Eigen::Matrix3d& R, double lead = 0) const;
    /// Angular velocity (body frame) of the IMU sample nearest to t, if the IMU is fresh at t: the
    /// de-skew rate over a sweep (samples inside a sweep may arrive after its scan).
    bool angularVelocity(double t, Eigen::Vector3d& w) const;

    /// The IMU's gravity-aligned "up" (its world z) in the body frame at t, from the orientation
    /// sample nearest to t, if the IMU is fresh and reports an orientation: roll and pitch are
    /// referenced to gravity, so unlike yaw they do not drift.
    bool upInBody(double t, Eigen::Vector3d& up) const;

    bool odometryFresh(double t) const;
    bool imuFresh(double t) const;
    const SensorPriorParams& params() const { return p_; }

   private:
    struct OdomSample
    {
        double t;
        Eigen::Isometry3d T;
    };
    struct ImuSample
    {
        double t;
        Eigen::Vector3d w;
        bool hasQ;
        Eigen::Quaterniond q;
    };
    bool odometryAt(double t, Eigen::Isometry3d& T, double lead = 0) const;
    bool integrateGyro(double t0, double t1, Eigen::Matrix3d& R, double lead = 0) const;

    SensorPriorParams p_;
    std::deque<OdomSample> odom_;
    std::deque<ImuSample> imu_;
};

}  // namespace locus
