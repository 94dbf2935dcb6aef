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
/// then scan-to-submap GICP against the local map, each a maximum a posteriori estimate with the
/// predicted motion as a soft Gaussian prior (its sigmas from MotionPrediction), so directions the
/// geometry does not constrain (a tunnel axis) follow the prediction and the others the lidar.
/// The scan-to-submap result is validated against its prior (innovation test, priorInnovation):
/// an inconsistent odometry/IMU prior is replaced by the constant-velocity prediction (counted in
/// ScanStats::priorRejected); an inconsistent or failed result starts a recovery with a bounded
/// budget (yaw hypotheses scored by one association pass on a subset, only the best registered).
/// Optionally, translation directions the matched normals do not observe keep the prior's motion
/// (solution remapping, Zhang, Kaess & Singh, ICRA 2016). Each stage fills its ScanStats columns.
class ScanMatcher
{
   public:
    explicit ScanMatcher(const OdometryParams& params);

    /// Step 7: T_prev_cur, seeded with the prediction and with it as prior; the prediction if the
    /// stage is off or rejected.
    Eigen::Isometry3d scanToScan(const RegistrationSource& scan, double leafSize,
                                 const MotionPrediction& predicted, ScanStats& st);
    /// Step 8: T_world_body from `guess` against the map target, `predicted` its prior and
    /// `fallback` (the constant-velocity prediction) the prior that replaces a rejected sensor one.
    MapMatch scanToMap(const RegistrationSource& scan, double leafSize,
                       const std::shared_ptr<const RegistrationTarget>& map,
                       const Eigen::Isometry3d& prevPose, const Eigen::Isometry3d& guess,
                       const MotionPrediction& predicted, const MotionPrediction& fallback,
                       const std::optional<GravityPrior>& gravity, ScanStats& st);
    /// The scan (with its classic-GICP covariances, if computed) becomes the scan-to-scan target
    /// of the next one: `cloud` is swapped with the previous one's buffer (reused). `tree`, when
    /// built (Scan::tree), indexes `cloud`'s points and becomes the target's index unrebuilt.
    void keepAsPrevious(PointCloud& cloud, RegistrationSource& source, KdTree tree = KdTree());
    /// Registration in SE(2) for the next scans (OdometryParams::planar, decided per scan).
    void setPlanar(bool planar) { planar_ = planar; }
    /// The scan-to-scan target: the last scan given to keepAsPrevious (body frame, normals).
    const PointCloud& previousScan() const { return previousCloud_; }

   private:
    struct MapCall;  // one scan-to-submap registration's inputs
    /// The stage's registration settings with its gate scaled by the leaf size, planar or not.
    RegistrationParams gated(const StageParams& s, double leafSize,
                             const MotionPrediction& predicted) const;
    RegistrationResult alignToMap(const MapCall& call, const Eigen::Isometry3d& guess,
                                  const std::optional<PosePrior>& motion);
    /// Valid, within the step thresholds and consistent with the prior (fills the stats).
    bool acceptable(const MapCall& call, const RegistrationResult& r,
                    const std::optional<PosePrior>& motion, ScanStats& st) const;
    bool looksWrong(const RegistrationResult& r) const;
    /// `priorHeld`: the result in hand passed the innovation test (recovery was started by an
    /// extra trigger, the inlier ratio): the prior is not in doubt, and a recovered pose must
    /// pass the same test to replace it.
    void recover(const MapCall& call, const std::optional<PosePrior>& motion,
                 RegistrationResult& best, ScanStats& st, bool priorHeld);
    int remapDegenerate(const RegistrationResult& r, const Eigen::Isometry3d& priorPose,
                        MapMatch& out) const;

    OdometryParams params_;
    Registration registration_;
    PointCloud previousCloud_;
    CloudTarget previous_;
    NeighbourhoodCovarianceCache mapCovariances_;  // classic GICP only
    std::deque<double> recentInliers_;             // of accepted scan-to-submap results
    bool lastRecovered_ = false;  // the last scan-to-submap result came from recovery
    bool afterRecovery_ = false;  // this scan's prediction extrapolates a recovered step (veto)
    PointCloud subset_;           // recovery: the scan subset (reused)
    std::vector<std::pair<double, Eigen::Isometry3d>> scored_;  // recovery: (cost, hypothesis)
    bool planar_ = false;
};

}  // namespace locus
