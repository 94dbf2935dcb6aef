#pragma once
#include <locus/odometry/MotionPrior.h>
#include <locus/odometry/OdometryParams.h>
#include <locus/odometry/ScanStats.h>
#include <locus/registration/Registration.h>
#include <locus/registration/RegistrationTarget.h>

#include <Eigen/Geometry>
#include <deque>
#include <memory>
#include <optional>

namespace locus
{
/// Outcome of the scan-to-submap stage.
struct MapMatch
{
    /// The registration failed or its step was over the thresholds: the pose is the guess and the
    /// scan must not enter the map.
    bool rejected = false;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< T_world_body
    /// Covariance of an accepted pose in the registration tangent [t, phi], inflated along the
    /// translation directions taken from the prior; nullopt when there is no new one.
    std::optional<Eigen::Matrix<double, 6, 6>> covariance;
};

/// The registration stages of LOCUS 2.0 (steps 7-8): scan-to-scan GICP against the previous scan,
/// then scan-to-submap GICP against the local map, each gated and checked against its step
/// thresholds; a scan-to-submap result that looks like a wrong minimum is re-initialised from
/// several yaw hypotheses, and translation directions the matched normals do not observe keep the
/// prior's motion (solution remapping, Zhang, Kaess & Singh, ICRA 2016). Each stage fills its
/// columns of the scan's ScanStats.
class ScanMatcher
{
   public:
    explicit ScanMatcher(const OdometryParams& params);

    /// Step 7: T_prev_cur, seeded with the prediction; the prediction if the stage is off or
    /// rejected. Soft motion prior when the prediction comes from odometry (prior sigmas > 0).
    Eigen::Isometry3d scanToScan(const RegistrationSource& scan, double leafSize,
                                 const MotionPrediction& predicted, ScanStats& st);
    /// Step 8: T_world_body from `guess` against the map target.
    MapMatch scanToMap(const RegistrationSource& scan, double leafSize,
                       const std::shared_ptr<const RegistrationTarget>& map,
                       const Eigen::Isometry3d& prevPose, const Eigen::Isometry3d& guess,
                       const MotionPrediction& predicted,
                       const std::optional<GravityPrior>& gravity, ScanStats& st);
    /// The scan (with its classic-GICP covariances, if computed) becomes the scan-to-scan target
    /// of the next one: `cloud` is swapped with the previous one's buffer (reused).
    void keepAsPrevious(PointCloud& cloud, RegistrationSource& source);
    /// The scan-to-scan target: the last scan given to keepAsPrevious (body frame, normals).
    const PointCloud& previousScan() const { return previousCloud_; }

   private:
    struct MapCall;  // one scan-to-submap registration's inputs
    RegistrationResult alignToMap(const MapCall& call, const Eigen::Isometry3d& guess,
                                  bool withMotionPrior);
    bool looksWrong(const RegistrationResult& r) const;
    void recover(const MapCall& call, RegistrationResult& best, ScanStats& st);
    int remapDegenerate(const RegistrationResult& r, const Eigen::Isometry3d& priorPose,
                        MapMatch& out) const;

    OdometryParams params_;
    Registration registration_;
    PointCloud previousCloud_;
    CloudTarget previous_;
    NeighbourhoodCovarianceCache mapCovariances_;  // classic GICP only
    std::deque<double> recentInliers_;             // of accepted scan-to-submap results
};

}  // namespace locus
