#pragma once
#include <locus/common/PointCloud.h>
#include <locus/common/Trajectory.h>
#include <locus/maps/LocalMap.h>
#include <locus/odometry/KeyframeMap.h>
#include <locus/odometry/MotionPrior.h>
#include <locus/odometry/OdometryParams.h>
#include <locus/odometry/ScanMatcher.h>
#include <locus/odometry/ScanStats.h>
#include <locus/preprocess/CloudMerger.h>
#include <locus/preprocess/ScanAssembler.h>
#include <mrpt/obs/CObservation.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>

#include <chrono>
#include <mutex>
#include <string>
#include <vector>

namespace locus
{
/// The LOCUS 2.0 lidar odometry as a library class. Feed it MRPT observations one at a time, in
/// timestamp order (any thread; calls are serialised internally):
///  - point clouds (CObservationPointCloud, CObservationVelodyneScan, CObservation3DRangeScan,
///    CObservation2DRangeScan, CObservationRotatingScan) of one or several lidars, each with its
///    sensorPose: range filter, body frame, body filter, multi-lidar merge with health monitor,
///    de-skew, voxel grid, normals;
///  - CObservationRobotPose (6-DoF) / CObservationOdometry (2D): odometry prior;
///  - CObservationIMU: rotation prior and de-skew angular velocity.
/// Poses are T_world_body with the world frame = the body frame at the first scan.
///
/// The pipeline is a sequence of stages, each a class where its math lives: ScanAssembler
/// (preprocess, steps 1-5), MotionPrior (step 6), ScanMatcher (steps 7-8), KeyframeMap (step 9).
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

    /// The body pose at the last scan's stamp (de-skewed scans are registered at the middle of
    /// their sweep and brought back to the stamp along the sweep motion).
    StampedPose currentPose() const;
    /// Current pose with the covariance of the last scan-to-submap registration (MRPT order:
    /// x y z yaw pitch roll).
    mrpt::poses::CPose3DPDFGaussian currentPosePdf() const;
    ScanStats lastStats() const;
    std::size_t scansProcessed() const;
    std::size_t scansSkipped() const;

    LocalMap& localMap() { return map_.map(); }
    const OdometryParams& params() const { return params_; }
    /// The last registered scan in the body frame (with normals), at the middle of its sweep when
    /// it was de-skewed (Scan::referenceOffset).
    PointCloud lastScan() const;
    /// The same cloud in the body frame at the scan's stamp: the frame currentPose() places (what
    /// a keyframe of the whole-run map or of a simplemap holds).
    PointCloud lastScanAtStamp() const;

   private:
    using Clock = std::chrono::steady_clock;
    /// When the observation that completed the scan arrived (wall and thread CPU clocks).
    struct CallbackStart
    {
        Clock::time_point wall = Clock::now();
        double cpuMs = 0;
        long minorFaults = 0;
    };
    CallbackStart callbackStart() const;
    bool processCycleLocked(const CallbackStart& start);
    ScanStats registerScanLocked(const Scan& scan, const RegistrationSource& source,
                                 const CallbackStart& start);
    bool skipLocked(ScanStats st, const std::string& why);

    OdometryParams params_;
    mutable std::mutex mtx_;
    ScanAssembler assembler_;
    MotionPrior prior_;
    ScanMatcher matcher_;
    KeyframeMap map_;

    Scan scan_;  // buffers reused across scans
    bool havePrev_ = false;
    double prevScanStamp_ = 0;  ///< the last scan's stamp
    /// The last scan's reference time (stamp + Scan::referenceOffset) and the body pose then: the
    /// odometry's state (predictions, constant velocity, the map) lives at the reference times.
    double prevStamp_ = 0;
    Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();
    /// The body at the last scan's stamp relative to the body at its reference time.
    Eigen::Isometry3d T_ref_stamp_ = Eigen::Isometry3d::Identity();
    Eigen::Matrix<double, 6, 6> covariance_ = Eigen::Matrix<double, 6, 6>::Identity() * 1e-6;
    ScanStats stats_;
    std::size_t scanCounter_ = 0, processed_ = 0, skipped_ = 0;
};

}  // namespace locus
