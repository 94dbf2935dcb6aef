#pragma once
#include <locus/odometry/MotionModel.h>
#include <locus/odometry/SensorPriors.h>
#include <locus/preprocess/ScanAssembler.h>
#include <locus/registration/Registration.h>

#include <Eigen/Geometry>
#include <array>
#include <deque>
#include <optional>
#include <string>

namespace mrpt::obs
{
class CObservation;
}

namespace locus
{
/// The motion T_prev_cur predicted between two scan stamps and where it came from.
struct MotionPrediction
{
    Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
    PriorSource source = PriorSource::None;
    double dt = 0;  ///< s: the time step predicted over
    /// 1-sigma of delta (isotropic, m and rad); 0 = unknown (the prediction only seeds).
    double sigmaTranslation = 0;
    double sigmaRotation = 0;
    /// Odometry source: the odometry's own translation over dt, before the scale estimate.
    Eigen::Vector3d rawOdometryTranslation = Eigen::Vector3d::Zero();
    bool hasSigma() const { return sigmaTranslation > 0 && sigmaRotation > 0; }
};

/// The motion prior of the pipeline (LOCUS 2.0 step 6): decodes the IMU and odometry
/// observations, buffers them (SensorPriors) and predicts the body motion between scans from
/// wheel/visual odometry > IMU rotation (+ constant-velocity translation) > constant velocity >
/// none. A failed lookup falls through to the next source; a scan is never skipped for it.
class MotionPrior
{
   public:
    /// motionModel: "constant_velocity" or "none".
    MotionPrior(const SensorPriorParams& params, const std::string& motionModel);

    /// Takes a CObservationIMU (needs the three gyro rates; its orientation, if any, too),
    /// CObservationRobotPose (6-DoF odometry) or CObservationOdometry (2D odometry) stamped
    /// `stamp` (s). Returns false for any other observation type.
    bool add(const mrpt::obs::CObservation& obs, double stamp);

    /// The prediction from the best source, with its sigmas (SensorPriorParams). `lead`: how far
    /// `stamp` lies after the stamp of the observation it is for (SensorPriors::odometryDelta).
    MotionPrediction predict(double prevStamp, double stamp, double lead = 0) const;
    /// The constant-velocity prediction alone (source None before the first recorded motion): the
    /// fallback when a sensor prior is rejected.
    MotionPrediction predictConstantVelocity(double prevStamp, double stamp) const;
    /// The constant twist over the sweep that ends at `stamp` for de-skewing: the predicted motion
    /// per second, with the IMU's angular rate when it is fresh. nullopt without a prediction.
    std::optional<SweepMotion> sweepMotion(double prevStamp, double stamp) const;
    /// Records the estimated motion of the last step and how far it was from what the model
    /// predicted (its sigma). The constant-velocity model remembers `velocityDelta` (default: the
    /// step itself; see velocityStep).
    void recordMotion(const Eigen::Isometry3d& delta, double dt,
                      const std::optional<Eigen::Isometry3d>& velocityDelta = std::nullopt);
    /// The step the constant-velocity model should remember after a registration from prevPose
    /// to pose with posterior covariance `covariance` (registration tangent [t, phi], world
    /// frame) under the prediction `used` (SensorPriorParams::trackingVelocity): the prediction
    /// plus, per prior-whitened posterior eigendirection, beta_i / (applied share) of the applied
    /// offset. Returns prevPose^-1 pose when off, for odometry predictions or without sigmas.
    Eigen::Isometry3d velocityStep(const MotionPrediction& used, const Eigen::Isometry3d& prevPose,
                                   const Eigen::Isometry3d& pose,
                                   const Eigen::Matrix<double, 6, 6>& covariance) const;
    /// The registered motion of a step whose prediction was `used`, and the share in [0, 1] of
    /// it the lidar determined along the odometry's direction: feeds the odometry scale estimate
    /// (SensorPriorParams::odometryScaleWindow; no-op when off or for other sources).
    void recordOdometryStep(const MotionPrediction& used, const Eigen::Isometry3d& registered,
                            double lidarShare);
    /// The odometry scale k applied to odometry predictions (1 until estimated or when off).
    double odometryScale() const { return scale_; }
    /// The scan-to-submap gravity prior at `stamp` (priors.gravity_sigma > 0): the IMU's "up" in
    /// the body frame against the same "up" in the odometry world frame, anchored at the first
    /// scan with an IMU orientation. nullopt when off, not anchored yet or the IMU is not fresh.
    std::optional<GravityPrior> gravityPrior(double stamp) const;
    /// Anchors the world "up" with the pose of the scan at `stamp`, once (no-op afterwards).
    void anchorGravity(double stamp, const Eigen::Isometry3d& T_world_body);

   private:
    SensorPriorParams params_;
    SensorPriors sensors_;
    ConstantVelocityModel velocity_;
    /// Recent constant-velocity deviations over dt^2 (m/s^2, rad/s^2), squared.
    std::deque<double> accel2_, angularAccel2_;
    bool useVelocity_;
    double gravitySigma_;
    std::optional<Eigen::Vector3d> upWorld_;  ///< the IMU's "up" in the odometry world frame
    /// Odometry scale window: (f d, f d x, f d^2) per step (see odometryScaleWindow), and sums.
    std::deque<std::array<double, 3>> scaleSteps_;
    double scaleTravel_ = 0, scaleDx_ = 0, scaleDd_ = 0, scale_ = 1.0;
};

}  // namespace locus
