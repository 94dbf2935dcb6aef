#pragma once
#include <locus/common/PointCloud.h>

namespace locus
{
/// Negative crop box in the body frame (LOCUS 2.0 step 3): drops the robot's own points. The box is
/// [min, max] in a frame rotated by `yaw` about the body z axis. Husky: x [-1.0, 0.6], y [-0.5,
/// 0.5], z [-1.6, 1.8]; Spot: x [-0.8, 0.8], y [-0.3, 0.3], z [-0.6, 0.5].
struct BodyFilterParams
{
    bool enabled = false;
    double minX = -1.0, minY = -0.5, minZ = -1.6;
    double maxX = 0.6, maxY = 0.5, maxZ = 1.8;
    double yaw = 0.0;  ///< rad
};

class BodyFilter
{
   public:
    /// Throws locus::Error if min > max on an axis.
    explicit BodyFilter(const BodyFilterParams& p = {});
    /// In place, order kept, every channel compacted. Returns the number of points removed.
    std::size_t filter(PointCloud& bodyCloud) const;
    const BodyFilterParams& params() const { return p_; }

   private:
    BodyFilterParams p_;
};

}  // namespace locus
