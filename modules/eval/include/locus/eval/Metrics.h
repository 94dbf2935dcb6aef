#pragma once
#include <locus/eval/Association.h>

#include <cstddef>
#include <vector>

namespace locus
{
/// Absolute pose error over all matched pairs (after alignment).
struct AbsoluteError
{
    std::size_t count = 0;
    // |t_gt - t_est| statistics, metres. std is the population standard deviation.
    double transRmse = 0, transMean = 0, transMedian = 0, transMax = 0, transStd = 0;
    // Angle of R_gt^T R_est, degrees.
    double rotMeanDeg = 0, rotMaxDeg = 0;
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
