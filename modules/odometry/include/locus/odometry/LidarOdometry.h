#pragma once
#include <locus/common/PointCloud.h>
#include <locus/common/Trajectory.h>
#include <locus/maps/LocalMap.h>
#include <locus/odometry/MotionModel.h>
#include <locus/odometry/OdometryParams.h>
#include <locus/preprocess/ObservationProcessor.h>
#include <locus/registration/Registration.h>
#include <mrpt/obs/CObservation.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>

#include <deque>
#include <memory>
#include <mutex>
#include <string>

namespace locus
{
/// Per-scan record: the paper's timings (callback, scan-to-scan, scan-to-submap) and the filter,
/// registration and degeneracy figures. One row of the stats CSV.
struct ScanStats
{
    std::size_t index = 0;           ///< scan counter (0-based, every point-cloud observation)
    double stamp = 0;                ///< s
    std::size_t pointsIn = 0;        ///< raw points in the observation
    std::size_t pointsFiltered = 0;  ///< after range + adaptive voxel filter
    double leafSize = 0;             ///< m
    double msPreprocess = 0, msScanToScan = 0, msScanToMap = 0, msMapUpdate = 0, msTotal = 0;
    int s2sIterations = 0, s2mIterations = 0;
    double s2sCost = 0, s2mCost = 0;
    double s2mInlierRatio = 0;
    double conditionNumber = 0;  ///< translation-block condition number of the scan-to-map Hessian
    std::string prior = "none";  ///< prior source used: none | constant_velocity | ...
    bool keyframe = false;
    bool recovered = false;  ///< the multi-hypothesis recovery replaced the first result
    int hypotheses = 0;      ///< registrations tried by the recovery
    bool s2sRejected = false, s2mRejected = false;  ///< a stage result was over its thresholds
    bool skipped = false;
    std::string skipReason;
    std::size_t mapPoints = 0;
};

/// The LOCUS 2.0 lidar odometry as a library class. Feed it MRPT observations one at a time (any
/// thread; calls are serialised internally); point clouds drive the odometry, other observation
/// types are ignored here (sensor priors come in a later issue). Poses are T_world_body with the
/// world frame = the body frame at the first scan.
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
    bool plausibleStep(const Eigen::Isometry3d& d, const StageParams& s) const;
    RegistrationParams gated(const StageParams& s) const;
    RegistrationResult scanToMap(const Eigen::Isometry3d& guess);
    bool looksWrong(const RegistrationResult& r) const;
    void recover(const Eigen::Isometry3d& prevPose, const Eigen::Isometry3d& predicted,
                 RegistrationResult& best, ScanStats& st);

    OdometryParams params_;
    mutable std::mutex mtx_;
    ObservationProcessor preprocessor_;
    Registration registration_;
    std::unique_ptr<LocalMap> map_;
    std::shared_ptr<const RegistrationTarget> mapTarget_;
    ConstantVelocityModel motion_;

    PointCloud scan_, prevScan_, worldScan_;
    CloudTarget prevTarget_;
    bool havePrev_ = false;
    double prevStamp_ = 0;
    Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d lastKeyframe_ = Eigen::Isometry3d::Identity();
    Eigen::Matrix<double, 6, 6> covariance_ = Eigen::Matrix<double, 6, 6>::Identity() * 1e-6;
    std::deque<double> recentInliers_;
    ScanStats stats_;
    std::size_t scanCounter_ = 0, processed_ = 0, skipped_ = 0;
};

}  // namespace locus
