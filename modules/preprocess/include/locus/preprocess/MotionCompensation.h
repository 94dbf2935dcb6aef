#pragma once
#include <locus/common/PointCloud.h>

#include <Eigen/Geometry>
#include <functional>
#include <vector>

namespace locus
{
/// Motion-distortion correction ("de-skewing"): a spinning lidar measures each point at its own
/// time within the sweep while the robot moves. Given the body motion T_stamp_t (body at time t
/// relative to the body at the scan stamp), every point p measured at time t is re-expressed in the
/// body frame at the stamp: p' = T_stamp_t * p. The motion is sampled at `bins` instants over the
/// time span of the scan and each point uses the nearest sample (no per-point exponentials).
class MotionCompensation
{
   public:
    explicit MotionCompensation(int bins = 256) : bins_(bins) {}
    /// Needs bodyCloud.hasTime(); returns false (cloud untouched) otherwise. Normals, if any, are
    /// rotated too.
    bool apply(PointCloud& bodyCloud, const std::function<Eigen::Isometry3d(double)>& T_stamp_t);

    /// Constant body twist over the sweep: T_stamp_t = Exp(t * [v; w]) (v m/s, w rad/s, body
    /// frame).
    static Eigen::Isometry3d constantTwist(const Eigen::Vector3d& v, const Eigen::Vector3d& w,
                                           double t);

   private:
    int bins_;
    std::vector<Eigen::Matrix3f> R_;
    std::vector<Eigen::Vector3f> t_;
};

}  // namespace locus
