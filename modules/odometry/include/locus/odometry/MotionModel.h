#pragma once
#include <Eigen/Geometry>

namespace locus
{
/// Constant-velocity prediction of the body motion between scans: the last relative motion,
/// scaled on SE(3) (log/exp) by the ratio of the time steps, so uneven scan periods are handled.
class ConstantVelocityModel
{
   public:
    void reset() { valid_ = false; }
    /// Records the motion T_prev_cur that took dt seconds.
    void update(const Eigen::Isometry3d& delta, double dt);
    /// Predicted T_prev_cur for a step of dt seconds (identity before the first update).
    Eigen::Isometry3d predict(double dt) const;
    bool valid() const { return valid_; }
    /// Body twist per second [v; w] (translation first); zero before the first update.
    const Eigen::Matrix<double, 6, 1>& twist() const { return twist_; }

   private:
    Eigen::Matrix<double, 6, 1> twist_ = Eigen::Matrix<double, 6, 1>::Zero();  // per second
    bool valid_ = false;
};

/// SE(3) exponential / logarithm (translation first, then rotation vector).
/// Not MRPT 2.5.8's mrpt::poses::Lie::SE<3>::exp/log: those are the pseudo-exponential (translation
/// passed through, only the rotation exponentiated), which scales a motion differently whenever
/// the scan period changes. Measured with scripts/compare_revisions.sh (issue 13, main d96fb1b vs
/// these two functions as wrappers of SE<3>): TUM differs by up to 0.71 mm on balm_os0_indoor
/// (real, uneven stamps), 1.25 mm on the simulated Husky tunnel, 0.114 m / 0.49 deg on the
/// simulated Spot spins (the prediction also drives de-skew); of the five runs tried (1 thread)
/// identical only on the sample and udacity data_1 (constant 10 Hz).
Eigen::Matrix<double, 6, 1> logSE3(const Eigen::Isometry3d& T);
Eigen::Isometry3d expSE3(const Eigen::Matrix<double, 6, 1>& xi);

}  // namespace locus
