#pragma once
#include <locus/common/Trajectory.h>

#include <vector>

namespace locus
{
/// A ground-truth pose and the estimated pose matched to it by timestamp.
struct PosePair
{
    StampedPose gt;
    StampedPose est;
};
using PosePairs = std::vector<PosePair>;

/// Matches each estimated pose to the nearest ground-truth stamp within `maxDt` seconds. Each gt
/// pose is used at most once and the matching is monotonic in time (a later est pose never gets an
/// earlier gt pose than a previous match). Inputs need not be sorted (sorted copies are used).
/// Throws locus::Error if fewer than 2 pairs match; the message gives both pose counts and time
/// ranges so a clock mismatch (e.g. dataset time vs UNIX time) is visible.
PosePairs associate(const Trajectory& gt, const Trajectory& est, double maxDt = 0.02);

}  // namespace locus
