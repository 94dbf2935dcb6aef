#pragma once
#include <locus/common/PointCloud.h>

#include <cstddef>

namespace locus
{
/// Parameters of RangeFilter (plain values; validated by the RangeFilter constructor).
struct RangeFilterParams
{
    double min_range = 0.3;    ///< [m] points closer to the sensor origin are dropped
    double max_range = 120.0;  ///< [m] points farther than this are dropped
};

/// Drops non-finite points (NaN/Inf in any coordinate) and points whose range from the sensor
/// origin is outside [min_range, max_range]. Must be applied in the SENSOR frame (before the
/// extrinsic transform into the body frame), since the range is measured from (0, 0, 0).
/// All channels of the cloud (intensity, time, normals) are compacted together.
class RangeFilter
{
   public:
    /// Throws locus::Error if min_range < 0, max_range <= min_range, or a value is not finite.
    explicit RangeFilter(const RangeFilterParams& params = {});

    /// Removes the rejected points from `cloud` in place (order of kept points preserved).
    /// Returns the number of points kept.
    std::size_t filter(PointCloud& cloud);

    const RangeFilterParams& params() const { return params_; }
    /// Counters of the last filter() call.
    std::size_t lastDropped() const { return droppedInvalid_ + droppedNear_ + droppedFar_; }
    std::size_t lastDroppedInvalid() const { return droppedInvalid_; }  ///< NaN/Inf
    std::size_t lastDroppedNear() const { return droppedNear_; }        ///< range < min_range
    std::size_t lastDroppedFar() const { return droppedFar_; }          ///< range > max_range

   private:
    RangeFilterParams params_;
    std::size_t droppedInvalid_ = 0, droppedNear_ = 0, droppedFar_ = 0;
};

}  // namespace locus
