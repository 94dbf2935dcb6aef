#pragma once
#include <locus/common/PointCloud.h>
#include <locus/common/Trajectory.h>
#include <locus/maps/LocalMap.h>
#include <locus/odometry/MotionModel.h>
#include <locus/odometry/OdometryParams.h>
#include <locus/odometry/ScanStats.h>
#include <locus/odometry/SensorPriors.h>
#include <locus/preprocess/BodyFilter.h>
#include <locus/preprocess/CloudMerger.h>
#include <locus/preprocess/MotionCompensation.h>
#include <locus/preprocess/ObservationProcessor.h>
#include <locus/preprocess/RangeFilter.h>
#include <locus/registration/Registration.h>
#include <mrpt/obs/CObservation.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>

#include <chrono>
#include <deque>
#include <memory>
#include <mutex>
#include <string>

namespace locus
{
/// The LOCUS 2.0 lidar odometry as a library class. Feed it MRPT observations one at a time, in
/// timestamp order (any thread; calls are serialised internally):
///  - point clouds (CObservationPointCloud, CObservationVelodyneScan, CObservation3DRangeScan,
///    CObservation2DRangeScan) of one or several lidars, each with its sensorPose: range filter,
///    body frame, body filter, multi-lidar merge with health monitor, de-skew, voxel grid, normals;
///  - CObservationRobotPose (6-DoF) / CObservationOdometry (2D): odometry prior;
///  - CObservationIMU: rotation prior and de-skew angular velocity.
/// Poses are T_world_body with the world frame = the body frame at the first scan.
class LidarOdometry
{
   public:
    explicit LidarOdometry(const OdometryParams& params);
    ~LidarOdometry();

    /// Processes one observation. Returns true if it was a point cloud that produced a new pose
    /// (false: not a point cloud, or skipped: see lastStats().skipped). Never throws for bad scan
    /// data: such scans are skipped and counted.
    bool process(const mrpt::obs::CObservation::Ptr& obs);
    /// Same for an already extracted body-frame cloud (no normals needed) with its timestamp (s).
    bool processBodyCloud(const PointCloud& body, double stamp, const Eigen::Vector3f& viewpoint);
    /// End of stream: processes a multi-lidar cycle still waiting for its lidars. True if it made a
    /// pose.
    bool flush();
    /// Health events of the lidars (drop-outs and recoveries) so far.
    std::vector<LidarHealthEvent> lidarEvents() const;

    StampedPose currentPose() const;
    /// Current pose with the covariance of the last scan-to-submap registration (MRPT order:
    /// x y z yaw pitch roll).
    mrpt::poses::CPose3DPDFGaussian currentPosePdf() const;
    ScanStats lastStats() const;
    std::size_t scansProcessed() const;
    std::size_t scansSkipped() const;

    LocalMap& localMap() { return *map_; }
    const OdometryParams& params() const { return params_; }
    /// The last registered scan in the body frame (with normals).
    PointCloud lastScan() const;

   private:
    bool processScanLocked(double stamp, std::size_t rawPoints);
    bool processMergedLocked(MergedScan& merged, std::size_t rawPoints);
    bool skipLocked(double stamp, const std::string& why);
    Eigen::Isometry3d predictLocked(double stamp, PriorSource& src) const;
    bool plausibleStep(const Eigen::Isometry3d& d, const StageParams& s) const;
    RegistrationParams gated(const StageParams& s) const;
    int remapDegenerate(const RegistrationResult& r, const Eigen::Isometry3d& prior,
                        Eigen::Isometry3d& pose);
    std::shared_ptr<const RegistrationTarget> classicMapTarget(
        const std::shared_ptr<const RegistrationTarget>& snapshot);
    /// prior: the odometry-predicted pose (soft constraint of the stage's prior sigmas) or nullptr.
    RegistrationResult scanToMap(const Eigen::Isometry3d& guess,
                                 const Eigen::Isometry3d* prior = nullptr);
    /// The stage's registration params with the gate and, when `prior` is given and the stage
    /// has prior sigmas, the motion prior.
    RegistrationParams withPrior(const StageParams& s, const Eigen::Isometry3d* prior) const;
    bool looksWrong(const RegistrationResult& r) const;
    void recover(const Eigen::Isometry3d& prevPose, const Eigen::Isometry3d& predicted,
                 RegistrationResult& best, ScanStats& st);

    OdometryParams params_;
    mutable std::mutex mtx_;
    ObservationProcessor preprocessor_;
    RangeFilter rangeFilter_;
    BodyFilter bodyFilter_;
    CloudMerger merger_;
    MotionCompensation deskew_;
    SensorPriors priors_;
    PointCloud sensorPoints_, bodyPoints_;
    MergedScan merged_;
    std::size_t pendingRawPoints_ = 0;
    std::chrono::steady_clock::time_point callbackStart_;
    double callbackCpuStart_ = 0;
    Registration registration_;
    std::unique_ptr<LocalMap> map_;
    std::shared_ptr<const RegistrationTarget> mapTarget_;
    ConstantVelocityModel motion_;

    PointCloud scan_, prevScan_, worldScan_;
    CloudTarget prevTarget_;
    KdTree classicTree_;                     // classic GICP only
    std::vector<Eigen::Matrix3d> scanCovs_;  // classic GICP only: per-point covariances
    std::shared_ptr<const RegistrationTarget> classicMapBase_, classicMapTarget_;  // classic only
    bool havePrev_ = false;
    bool haveUpWorld_ = false;  ///< gravity prior: the IMU's "up" in the odometry world frame
    Eigen::Vector3d upWorld_ = Eigen::Vector3d::UnitZ();
    double prevStamp_ = 0;
    Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d lastKeyframe_ = Eigen::Isometry3d::Identity();
    Eigen::Matrix<double, 6, 6> covariance_ = Eigen::Matrix<double, 6, 6>::Identity() * 1e-6;
    std::deque<double> recentInliers_;
    ScanStats stats_;
    std::size_t scanCounter_ = 0, processed_ = 0, skipped_ = 0;
};

}  // namespace locus
