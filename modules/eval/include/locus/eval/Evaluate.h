#pragma once
#include <locus/common/Trajectory.h>
#include <locus/eval/Alignment.h>
#include <locus/eval/Association.h>
#include <locus/eval/Metrics.h>

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

namespace locus
{
struct EvalOptions
{
    Alignment alignment = Alignment::Origin;
    double maxDt = 0.02;                                    ///< association tolerance, seconds
    std::vector<double> segmentLengths = {1.0, 5.0, 10.0};  ///< relative-error lengths, metres
};

struct EvalResult
{
    // Inputs and association.
    std::size_t gtPoses = 0, estPoses = 0, matched = 0;
    double maxDt = 0;
    double gtPathLength = 0;  ///< metres travelled along the matched gt poses
    // Alignment.
    Alignment alignment = Alignment::Origin;
    Similarity3 alignTransform;
    bool alignDegenerate = false;
    // Errors.
    AbsoluteError ape;
    std::vector<SegmentError> relative;  ///< one per evaluated length, in the order given
    std::vector<double> skippedLengths;  ///< lengths longer than the path
    /// Matched pairs with the est poses aligned (kept for plots / per-pose reports).
    PosePairs aligned;
};

/// associate -> alignTrajectory -> computeAbsoluteError / computeRelativeError (on the aligned
/// poses: only sim3 alignment changes relative errors). Throws locus::Error on bad input.
EvalResult evaluate(const Trajectory& gt, const Trajectory& est, const EvalOptions& opt = {});

/// The result as a JSON object (no per-pose data). Non-finite numbers are written as null.
std::string toJson(const EvalResult& r);
/// A human-readable summary table.
void printTable(std::ostream& os, const EvalResult& r);

}  // namespace locus
