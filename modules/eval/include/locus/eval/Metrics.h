#pragma once
#include <locus/eval/Association.h>

#include <cstddef>
#include <vector>

namespace locus
{
/// RMS and largest magnitude of one signed error component.
struct AxisError
{
    double rmse = 0, maxAbs = 0;
};

/// Absolute pose error over all matched pairs (after alignment).
struct AbsoluteError
{
    std::size_t count = 0;
    // |t_gt - t_est| statistics, metres. std is the population standard deviation.
    double transRmse = 0, transMean = 0, transMedian = 0, transMax = 0, transStd = 0;
    // Angle of R_gt^T R_est, degrees.
    double rotMeanDeg = 0, rotMaxDeg = 0;
    /// Where the error is: R_gt^T (t_est - t_gt) per axis of the reference's own body frame (x
    /// forward, y left, z up for a base_link): along-track drift, cross-track, height.
    AxisError bodyTrans[3];
    /// The rotation error R_gt^T R_est as a rotation vector in the same frame, degrees (for small
    /// errors: roll, pitch and yaw error; a pitch error integrates into height).
    AxisError bodyRotDeg[3];
    /// The pair with the largest translation error: its distance along the reference path (m)
    /// and that error in the reference's body frame.
    double maxAtDistance = 0;
    Eigen::Vector3d maxBody = Eigen::Vector3d::Zero();
};

/// Relative error for one segment length, as in the KITTI odometry benchmark (Geiger et al., CVPR
/// 2012): for every start i, j is the first pose whose distance travelled along gt from i is >= L,
/// and the error is E = (gt_i^-1 gt_j)^-1 (est_i^-1 est_j).
struct SegmentError
{
    double length = 0;         ///< L, metres
    std::size_t segments = 0;  ///< number of (i, j) segments used
    double transPercent = 0;   ///< mean of |t(E)| / L * 100
    double rotDegPerM = 0;     ///< mean of angle(R(E)) / L, degrees per metre
};

/// Rotation angle of R in [0, 180] degrees (well-conditioned for small angles).
double rotationAngleDeg(const Eigen::Matrix3d& R);

AbsoluteError computeAbsoluteError(const PosePairs& pairs);

/// Cumulative distance travelled along the gt positions of the pairs (first entry 0).
std::vector<double> gtPathDistances(const PosePairs& pairs);

/// Relative error for each length in `lengths`. Lengths longer than the gt path (no segment) are
/// left out of the result and appended to `skipped` if given. Throws locus::Error on a length <= 0.
std::vector<SegmentError> computeRelativeError(const PosePairs& pairs,
                                               const std::vector<double>& lengths,
                                               std::vector<double>* skipped = nullptr);

}  // namespace locus
